//! `pydq.Model`: a model file (`docs/models.md`) with its dynamics, kinematics and diagnostics
//! on states `x = [q_{o_1/I} (8), Γ (D), 𝒴 (8N)]` (2.97).
//!
//! States and inputs with a NaN or infinite entry are refused (`SmmError`), and so is a result
//! that overflows. Whatever reads the bodies' inertial poses (`body_poses`, `dual_momentum`,
//! `center_of_mass`, and the tracker) also refuses a base pose farther than
//! `smm_dynamics::POSE_TOLERANCE` from the unit set; `dynamics` and `joint_accelerations` do
//! not, since an integrator's intermediate stages leave it.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use dq::{DualQuaternion, Vector8};
use nalgebra::{DMatrix, DVector};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use smm::model_file::{ModelFile, load_model, parse_model};
use smm_dynamics::diagnostics::{center_of_mass, dual_momentum, kinetic_energy};
use smm_dynamics::{
    Input, Model, State, Workspace, body_jacobian, forward_dynamics, forward_kinematics,
    manipulability, state_derivative, state_from_joints,
};

use crate::algebra::dual_quaternion_arg;
use crate::arrays::{finite_output, matrix, out1, out2, vector};
use crate::smm_err;

/// A multibody model: bodies joined by R, P, S, C and U joints below a free-floating base.
#[pyclass(name = "Model", module = "pydq", frozen)]
pub struct PyModel {
    pub(crate) file: ModelFile,
    ws: Mutex<Workspace>,
}

impl PyModel {
    /// The model of `file`.
    pub fn new(file: ModelFile) -> Self {
        let ws = Mutex::new(Workspace::new(&file.model));
        Self { file, ws }
    }

    /// The dynamics model.
    pub fn model(&self) -> &Model {
        &self.file.model
    }

    fn ws(&self) -> MutexGuard<'_, Workspace> {
        // A panic cannot leave a workspace half-valid: every call recomputes what it reads.
        self.ws.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The state `x`, checked against the model's state length, with finite entries.
    pub fn state(&self, x: &Bound<'_, PyAny>) -> PyResult<State> {
        let model = self.model();
        let v = vector(x, "x", model.state_len())?;
        State::from_slice(model, &v).map_err(smm_err)
    }

    /// The state `x` as [`Self::state`], its base pose also unit within
    /// `smm_dynamics::POSE_TOLERANCE` ([`State::check_base_pose`]).
    pub fn posed_state(&self, x: &Bound<'_, PyAny>) -> PyResult<State> {
        let state = self.state(x)?;
        state.check_base_pose().map_err(smm_err)?;
        Ok(state)
    }

    /// The state `x` ([`Self::posed_state`]) and the workspace with its forward kinematics
    /// (every body's pose).
    fn kinematics(&self, x: &Bound<'_, PyAny>) -> PyResult<(State, MutexGuard<'_, Workspace>)> {
        let state = self.posed_state(x)?;
        let mut ws = self.ws();
        forward_kinematics(self.model(), &mut ws, &state);
        Ok((state, ws))
    }

    /// A body index from an int or a body name.
    pub fn body_arg(&self, body: &Bound<'_, PyAny>) -> PyResult<usize> {
        let model = self.model();
        if let Ok(name) = body.extract::<String>() {
            return model.body_index(&name).ok_or_else(|| {
                let names: Vec<&str> = model.bodies().iter().map(|b| b.name.as_str()).collect();
                PyValueError::new_err(format!(
                    "body: no body named {name:?} (bodies: {})",
                    names.join(", ")
                ))
            });
        }
        let i: i64 = body.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err("body: expected an int or a name")
        })?;
        let n = model.n_bodies() as i64;
        if !(0..n).contains(&i) {
            return Err(PyValueError::new_err(format!(
                "body: index {i} out of range 0..{n}"
            )));
        }
        Ok(i as usize)
    }

    /// The input of `tau` (D), `wrenches` (N × 8, body axes about each CoM) and `base_wrench` (8).
    fn input(
        &self,
        tau: Option<&Bound<'_, PyAny>>,
        wrenches: Option<&Bound<'_, PyAny>>,
        base_wrench: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Input> {
        let model = self.model();
        let mut input = Input::zero(model);
        if let Some(tau) = tau {
            input.joint_actuation = DVector::from_vec(vector(tau, "tau", model.dof())?);
        }
        if let Some(w) = wrenches {
            let n = model.n_bodies();
            let v = matrix(w, "wrenches", n, 8)?;
            for (i, chunk) in v.chunks_exact(8).enumerate() {
                input.body_wrenches[i] =
                    DualQuaternion::from_vec8(&Vector8::from_column_slice(chunk));
            }
        }
        if let Some(b) = base_wrench {
            input.base_wrench = dual_quaternion_arg(b, "base_wrench")?;
        }
        Ok(input)
    }
}

#[pymethods]
impl PyModel {
    /// Reads a model file: a model TOML or a URDF (`docs/models.md`).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        load_model(&path).map(Self::new).map_err(smm_err)
    }

    /// Parses a model from TOML text; `origin` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Self> {
        parse_model(text, origin).map(Self::new).map_err(smm_err)
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        &self.file.name
    }

    /// The model's description.
    #[getter]
    fn description(&self) -> &str {
        &self.file.description
    }

    /// N, the number of bodies (the base is body 0).
    #[getter]
    fn n_bodies(&self) -> usize {
        self.model().n_bodies()
    }

    /// J = N − 1, the number of joints.
    #[getter]
    fn n_joints(&self) -> usize {
        self.model().n_joints()
    }

    /// D, the joint degrees of freedom.
    #[getter]
    fn dof(&self) -> usize {
        self.model().dof()
    }

    /// R = Σ (6 − d_i), the number of reaction (constraint) components.
    #[getter]
    fn n_constraints(&self) -> usize {
        self.model().n_reactions()
    }

    /// The length of a state, 8 + D + 8N.
    #[getter]
    fn state_len(&self) -> usize {
        self.model().state_len()
    }

    /// Total mass [kg].
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model().total_mass()
    }

    /// Every joint's type letter (R, P, S, C or U), joint order.
    #[getter]
    fn joint_types(&self) -> Vec<&'static str> {
        self.model()
            .joints()
            .iter()
            .map(|j| j.kind.letter())
            .collect()
    }

    /// The bodies' names, body order.
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.model()
            .bodies()
            .iter()
            .map(|b| b.name.clone())
            .collect()
    }

    /// The joints' names, joint order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model()
            .joints()
            .iter()
            .map(|j| j.name.clone())
            .collect()
    }

    /// The named frames fixed to bodies (a URDF's links; none for a model TOML): one
    /// `(name, body index, pose q_{f/o_b} as an 8-array)` per frame.
    #[getter]
    fn frames<'py>(&self, py: Python<'py>) -> Vec<(String, usize, Bound<'py, PyArray1<f64>>)> {
        self.file
            .frames
            .iter()
            .map(|f| {
                (
                    f.name.clone(),
                    f.body,
                    out1(py, f.pose.to_vec8().as_slice()),
                )
            })
            .collect()
    }

    /// Each joint's limits, joint order: `[lower, upper, velocity, effort]`, SI, `None` where
    /// the file gives none.
    #[getter]
    fn joint_limits(&self) -> Vec<[Option<f64>; 4]> {
        self.file
            .joint_limits
            .iter()
            .map(|l| [l.lower, l.upper, l.velocity, l.effort])
            .collect()
    }

    /// What the reader noticed but accepted (a URDF's mimic joints, missing meshes).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.file.warnings.clone()
    }

    /// The model file's reference Γ, if it has one.
    #[getter]
    fn reference_gamma<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.file
            .reference_gamma
            .as_ref()
            .map(|g| out1(py, g.as_slice()))
    }

    /// The state (2.97) with joints at `gamma`, joint rates `gamma_dot` (default zero), the base
    /// at `base_pose` (default the identity; unit within `smm_dynamics::POSE_TOLERANCE`, then
    /// normalized, as a scenario's) moving at `base_velocity` (base axes, default zero), every
    /// body's velocity from (5.6).
    #[pyo3(signature = (gamma, gamma_dot = None, base_pose = None, base_velocity = None))]
    fn initial_state<'py>(
        &self,
        py: Python<'py>,
        gamma: &Bound<'py, PyAny>,
        gamma_dot: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
        base_velocity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let model = self.model();
        let d = model.dof();
        let gamma = vector(gamma, "gamma", d)?;
        let rates = match gamma_dot {
            Some(g) => vector(g, "gamma_dot", d)?,
            None => vec![0.0; d],
        };
        let mut pose = State::new(model);
        if let Some(p) = base_pose {
            pose.set_q_base(&dual_quaternion_arg(p, "base_pose")?);
            pose.check_base_pose().map_err(smm_err)?;
            pose.normalize_base();
        }
        let w_base = match base_velocity {
            Some(w) => dual_quaternion_arg(w, "base_velocity")?,
            None => DualQuaternion::ZERO,
        };
        let state = state_from_joints(model, &pose.q_base(), &w_base, &gamma, &rates);
        finite_output(state.x.as_slice(), "initial_state")?;
        Ok(out1(py, state.x.as_slice()))
    }

    /// `ẋ = f(x, u, w)` (2.96) and the joint reactions 𝒯 (R) for joint actuation `tau` (D),
    /// body wrenches `wrenches` (N × 8, each body's axes about its CoM) and a base actuation
    /// wrench `base_wrench` (8); all default to zero.
    #[pyo3(signature = (x, tau = None, wrenches = None, base_wrench = None))]
    fn dynamics<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        tau: Option<&Bound<'py, PyAny>>,
        wrenches: Option<&Bound<'py, PyAny>>,
        base_wrench: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let model = self.model();
        let state = self.state(x)?;
        let input = self.input(tau, wrenches, base_wrench)?;
        let mut x_dot = DVector::zeros(model.state_len());
        let mut ws = self.ws();
        state_derivative(model, &mut ws, &state, &input, &mut x_dot).map_err(smm_err)?;
        finite_output(x_dot.as_slice(), "dynamics (x_dot)")?;
        finite_output(ws.reactions().as_slice(), "dynamics (reactions)")?;
        PyTuple::new(
            py,
            [
                out1(py, x_dot.as_slice()),
                out1(py, ws.reactions().as_slice()),
            ],
        )
    }

    /// The base's dual acceleration `ω̇^{o_1}` (8) and `Γ̈` (D) for joint actuation `tau`
    /// (default zero) and optional wrenches as in `dynamics`.
    #[pyo3(signature = (x, tau = None, wrenches = None, base_wrench = None))]
    fn joint_accelerations<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        tau: Option<&Bound<'py, PyAny>>,
        wrenches: Option<&Bound<'py, PyAny>>,
        base_wrench: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let model = self.model();
        let state = self.state(x)?;
        let input = self.input(tau, wrenches, base_wrench)?;
        let mut ws = self.ws();
        forward_dynamics(model, &mut ws, &state, &input).map_err(smm_err)?;
        let base = ws.y_dot(0).to_vec8();
        finite_output(base.as_slice(), "joint_accelerations (base)")?;
        finite_output(
            ws.gamma_ddot().as_slice(),
            "joint_accelerations (gamma_ddot)",
        )?;
        PyTuple::new(
            py,
            [
                out1(py, base.as_slice()),
                out1(py, ws.gamma_ddot().as_slice()),
            ],
        )
    }

    /// Every body's pose `q_{o_i/I}`, N × 8.
    fn body_poses<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let model = self.model();
        let (_, ws) = self.kinematics(x)?;
        let n = model.n_bodies();
        let v: Vec<f64> = (0..n)
            .flat_map(|i| {
                ws.body_pose(i)
                    .to_vec8()
                    .iter()
                    .copied()
                    .collect::<Vec<_>>()
            })
            .collect();
        finite_output(&v, "body_poses")?;
        Ok(out2(py, n, 8, v))
    }

    /// The body Jacobian (2.54) of `body` (index or name), 8 × D: `ω^{o_b}_{o_b/o_1} = J Γ̇`.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        body: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let jac = self.jacobian_matrix(x, body)?;
        Ok(crate::arrays::out_matrix(py, &jac))
    }

    /// The manipulability index (5.4) `√det(J̃ J̃ᵀ)` of `body` (default the last body).
    #[pyo3(signature = (x, body = None))]
    fn manipulability(
        &self,
        x: &Bound<'_, PyAny>,
        body: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let jac = match body {
            Some(b) => self.jacobian_matrix(x, b)?,
            None => {
                let last = (self.model().n_bodies() - 1).into_pyobject(x.py())?;
                self.jacobian_matrix(x, last.as_any())?
            }
        };
        let w = manipulability(&jac);
        finite_output(&[w], "manipulability")?;
        Ok(w)
    }

    /// Kinetic energy (2.72) [J].
    fn kinetic_energy(&self, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        let state = self.state(x)?;
        let e = kinetic_energy(self.model(), &state);
        finite_output(&[e], "kinetic_energy")?;
        Ok(e)
    }

    /// Dual momentum about the inertial origin, inertial axes (2.71), 8: linear momentum
    /// [N s] in the real part, angular momentum [N m s] in the dual part.
    fn dual_momentum<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let model = self.model();
        let (state, ws) = self.kinematics(x)?;
        let h = dual_momentum(model, &ws, &state).to_vec8();
        finite_output(h.as_slice(), "dual_momentum")?;
        Ok(out1(py, h.as_slice()))
    }

    /// The system's center of mass, inertial coordinates [m].
    fn center_of_mass<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let model = self.model();
        let (_, ws) = self.kinematics(x)?;
        let c = center_of_mass(model, &ws);
        finite_output(c.as_slice(), "center_of_mass")?;
        Ok(out1(py, c.as_slice()))
    }

    fn __repr__(&self) -> String {
        let m = self.model();
        format!(
            "Model({:?}, n_bodies={}, dof={}, n_constraints={})",
            self.file.name,
            m.n_bodies(),
            m.dof(),
            m.n_reactions()
        )
    }
}

impl PyModel {
    fn jacobian_matrix(
        &self,
        x: &Bound<'_, PyAny>,
        body: &Bound<'_, PyAny>,
    ) -> PyResult<DMatrix<f64>> {
        let model = self.model();
        let state = self.state(x)?;
        let b = self.body_arg(body)?;
        let mut ws = self.ws();
        forward_kinematics(model, &mut ws, &state);
        let mut jac = DMatrix::zeros(8, model.dof());
        body_jacobian(model, &ws, state.gamma(), b, &mut jac);
        finite_output(jac.as_slice(), "jacobian")?;
        Ok(jac)
    }
}

/// Adds the class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()
}
