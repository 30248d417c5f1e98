//! `pydq.Kinematics`: the forward kinematics of one model at one state, computed once by
//! `update(x)` and read any number of times (every body's pose, a frame's pose, a frame's
//! Jacobian) without computing them again — Pinocchio's `forwardKinematics(model, data, q)`
//! followed by reads of `data`. `update` returns nothing and allocates nothing for its results.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use smm_dynamics::{State, Workspace, forward_kinematics, frame_pose};

use crate::arrays::{finite_output, out1};
use crate::model::{PyModel, body_poses_out, frame_jacobian_out};
use crate::smm_err;

/// The forward kinematics (2.40), (2.44) of a `Model` at the state of the last `update(x)`.
#[pyclass(name = "Kinematics", module = "pydq")]
pub struct PyKinematics {
    model: Py<PyModel>,
    ws: Workspace,
    /// The state of the last update; `None` before the first.
    state: Option<State>,
}

impl PyKinematics {
    /// The state of the last update, refused (`SmmError`) before the first.
    fn state(&self) -> PyResult<&State> {
        self.state
            .as_ref()
            .ok_or_else(|| smm_err("Kinematics: no state yet; call update(x) first"))
    }
}

#[pymethods]
impl PyKinematics {
    /// The kinematics of `model`, empty until the first `update(x)`; `x` given, updated at it.
    #[new]
    #[pyo3(signature = (model, x = None))]
    fn new(model: Bound<'_, PyModel>, x: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let ws = Workspace::new(model.get().model());
        let mut kinematics = Self {
            model: model.unbind(),
            ws,
            state: None,
        };
        if let Some(x) = x {
            kinematics.update(x)?;
        }
        Ok(kinematics)
    }

    /// Every body's and joint frame's pose at the state `x` (as `Model.body_poses`, which
    /// refuses the same states), kept for the reads below; returns nothing.
    fn update(&mut self, x: &Bound<'_, PyAny>) -> PyResult<()> {
        let model = self.model.get();
        let state = model.posed_state(x)?;
        forward_kinematics(model.model(), &mut self.ws, &state);
        self.state = Some(state);
        Ok(())
    }

    /// The model.
    #[getter]
    fn model(&self, py: Python<'_>) -> Py<PyModel> {
        self.model.clone_ref(py)
    }

    /// The state of the last update (a copy), `None` before the first.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.state.as_ref().map(|s| out1(py, s.x.as_slice()))
    }

    /// Every body's pose `q_{o_i/I}`, N × 8, as `Model.body_poses(x)`.
    fn body_poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.state()?;
        body_poses_out(py, self.model.get().model(), &self.ws)
    }

    /// The inertial pose (8) of `frame`: a body (index or name) or one of the model file's
    /// named frames (`Model.frames`), `q_{e/I} = q_{o_b/I} q_{e/o_b}`.
    fn pose<'py>(
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.state()?;
        let (body, offset) = self.model.get().frame_arg(frame)?;
        let pose = frame_pose(&self.ws, body, &offset).to_vec8();
        finite_output(pose.as_slice(), "pose")?;
        Ok(out1(py, pose.as_slice()))
    }

    /// The Jacobian of `frame` (a body or a named frame), 8 × D, as `Model.jacobian(x, frame)`.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let state = self.state()?;
        let model = self.model.get();
        let (body, offset) = model.frame_arg(frame)?;
        let jac = frame_jacobian_out(model.model(), &self.ws, state.gamma(), body, &offset)?;
        Ok(crate::arrays::out_matrix(py, &jac))
    }

    /// Pickled as its model and the state of its last update: computed again when unpickled.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let cls = py.get_type::<Self>();
        let args = (self.model.clone_ref(py), self.x(py));
        PyTuple::new(py, [cls.into_any(), args.into_pyobject(py)?.into_any()])
    }

    fn __repr__(&self) -> String {
        let name = &self.model.get().file.name;
        match self.state {
            Some(_) => format!("Kinematics({name:?}, updated)"),
            None => format!("Kinematics({name:?}, no state yet)"),
        }
    }
}

/// Adds the class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyKinematics>()
}
