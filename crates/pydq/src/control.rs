//! The controllers, one step at a time: `pydq.Reference` (the pose references of
//! `smm-control`, or any Python callable) and `pydq.PoseTracker` (base / end-effector pose
//! tracking with pseudoinverse, SDA or CLF-QP allocation, Sec. 3.4 and Ch. 4), so a user closes
//! the loop in their own script: `u = tracker.step(x, t)`, `tau, base_wrench = tracker.input()`,
//! `model.dynamics(x, tau, base_wrench=base_wrench)`.
//!
//! What a scenario file refuses is refused here too (`SmmError`): the same body tracked twice,
//! no actuated input, an actuator named twice, non-positive or non-finite gains and allocator
//! settings, more than 12 inputs for the pseudoinverse or SDA; at a step, a non-finite state or
//! time, a base pose off the unit set, a reference sample that is non-finite or whose pose is
//! farther than `smm_dynamics::POSE_TOLERANCE` from the unit set, and a command that is not
//! finite, which is never returned.

use smm_control::thesis;
use std::sync::{Mutex, MutexGuard};

use dq::DualQuaternion;
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use smm_control::settings::{AllocationSettings, QpSettings, TrackerSettings};
use smm_control::{
    Actuator, Circle, ClfCbfQp, ConstantPose, PointToPoint, PoseTracker, Reference,
    ReferenceSample, SvdMethod, TrackingGains,
};
use smm_dynamics::{Input, Workspace, forward_kinematics, frame_pose};

use crate::algebra::{PyDualQuaternion, dual_quaternion_arg, vector3_arg};
use crate::arrays::{finite, out1};
use crate::model::PyModel;
use crate::smm_err;

/// A reference already sampled at the instant of a step.
struct Sampled(ReferenceSample);

impl Reference for Sampled {
    fn sample(&self, _t: f64) -> ReferenceSample {
        self.0
    }
}

/// A pose reference `t ↦ (pose q_{E/I}, dual velocity ω^I_{E/I}, dual acceleration)` (3.84),
/// with the constructor and arguments that built it (what it pickles as).
#[pyclass(name = "Reference", module = "pydq", frozen)]
pub struct PyReference {
    reference: Box<dyn Reference + Send + Sync>,
    /// The name of the static constructor and its arguments: vectors, then scalars.
    recipe: (&'static str, Vec<Vec<f64>>, Vec<f64>),
}

impl PyReference {
    /// The constant reference `pose`.
    fn constant_pose(pose: DualQuaternion) -> PyResult<Self> {
        Ok(Self {
            reference: Box::new(ConstantPose::new(pose).map_err(smm_err)?),
            recipe: (
                "constant",
                vec![pose.to_vec8().iter().copied().collect()],
                Vec::new(),
            ),
        })
    }
}

#[pymethods]
impl PyReference {
    /// A constant pose (a unit dual quaternion).
    #[staticmethod]
    fn constant(pose: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::constant_pose(dual_quaternion_arg(pose, "pose")?)
    }

    /// The thesis's circle of Table 5.12 ((5.7)–(5.11): radius 0.2 m at 0.2 rad/s), centered at
    /// `center` [m] if given.
    #[staticmethod]
    #[pyo3(signature = (center = None))]
    fn circle(center: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let (c, args) = match center {
            Some(c) => {
                let c = vector3_arg(c, "center")?;
                let circle = Circle::thesis_at(c).map_err(smm_err)?;
                (circle, vec![c.iter().copied().collect()])
            }
            None => (Circle::thesis(), Vec::new()),
        };
        Ok(Self {
            reference: Box::new(c),
            recipe: ("circle", args, Vec::new()),
        })
    }

    /// A rest-to-rest screw motion from `start` to `end` in `duration` seconds.
    #[staticmethod]
    fn point_to_point(
        start: &Bound<'_, PyAny>,
        end: &Bound<'_, PyAny>,
        duration: f64,
    ) -> PyResult<Self> {
        let (q0, q1) = (
            dual_quaternion_arg(start, "start")?,
            dual_quaternion_arg(end, "end")?,
        );
        Ok(Self {
            reference: Box::new(PointToPoint::new(q0, q1, duration).map_err(smm_err)?),
            recipe: (
                "point_to_point",
                vec![
                    q0.to_vec8().iter().copied().collect(),
                    q1.to_vec8().iter().copied().collect(),
                ],
                vec![duration],
            ),
        })
    }

    /// Pickles as the constructor call that built it: `pydq._restore.reference(name, args)`.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("pydq._restore")?.getattr("reference")?;
        let (name, vectors, scalars) = &self.recipe;
        let mut args = Vec::with_capacity(vectors.len() + scalars.len());
        for v in vectors {
            args.push(PyTuple::new(py, v)?.into_any());
        }
        for &x in scalars {
            args.push(x.into_pyobject(py)?.into_any());
        }
        let call = (name.to_string(), PyTuple::new(py, args)?);
        PyTuple::new(py, [restore, call.into_pyobject(py)?.into_any()])
    }

    /// `(pose, velocity, acceleration)` at `t` [s], as `DualQuaternion`s.
    fn sample<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyTuple>> {
        let s = self.reference.sample(finite(t, "t")?);
        s.check("the reference's sample").map_err(smm_err)?;
        PyTuple::new(
            py,
            [
                PyDualQuaternion(s.pose),
                PyDualQuaternion(s.velocity),
                PyDualQuaternion(s.acceleration),
            ],
        )
    }
}

/// What a tracked body follows.
enum RefSpec {
    /// Its pose at the first step.
    Hold,
    /// A `pydq.Reference`, a pose (constant), or a callable `t -> (pose, velocity, acceleration)`.
    Object(Py<PyAny>),
}

fn ref_spec(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<RefSpec> {
    let Some(obj) = obj else {
        return Ok(RefSpec::Hold);
    };
    if obj.cast::<PyReference>().is_ok() || obj.is_callable() {
        return Ok(RefSpec::Object(obj.clone().unbind()));
    }
    let constant = PyReference::constant_pose(dual_quaternion_arg(obj, name)?)?;
    Ok(RefSpec::Object(Py::new(obj.py(), constant)?.into_any()))
}

fn sample_ref(obj: &Bound<'_, PyAny>, t: f64, name: &str) -> PyResult<ReferenceSample> {
    if let Ok(r) = obj.cast::<PyReference>() {
        return Ok(r.get().reference.sample(t));
    }
    let out = obj.call1((t,))?;
    let parts: Vec<Bound<'_, PyAny>> = out.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{name}: the callable must return (pose, velocity, acceleration)"
        ))
    })?;
    if parts.len() != 3 {
        return Err(PyValueError::new_err(format!(
            "{name}: the callable returned {} items, expected (pose, velocity, acceleration)",
            parts.len()
        )));
    }
    Ok(ReferenceSample {
        pose: dual_quaternion_arg(&parts[0], &format!("{name} pose"))?,
        velocity: dual_quaternion_arg(&parts[1], &format!("{name} velocity"))?,
        acceleration: dual_quaternion_arg(&parts[2], &format!("{name} acceleration"))?,
    })
}

struct TrackerState {
    tracker: PoseTracker,
    refs: [RefSpec; 2],
    held: [Option<DualQuaternion>; 2],
    input: Input,
}

/// Base / end-effector pose tracking (3.86)–(3.92) by feedback linearization, the input
/// allocated by the pseudoinverse (`"pinv"`), SDA (`"sda"`, (4.27)–(4.30)) or the CLF-QP
/// (`"qp"`, without barriers; `PoseTracker.from_settings` builds it with barriers).
#[pyclass(name = "PoseTracker", module = "pydq", frozen)]
pub struct PyPoseTracker {
    model: Py<PyModel>,
    inner: Mutex<TrackerState>,
}

impl PyPoseTracker {
    fn inner(&self) -> MutexGuard<'_, TrackerState> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// `tracker` on `model` with its references (None: hold the body's pose at the first step).
    fn with_tracker(
        model: Py<PyModel>,
        tracker: PoseTracker,
        base_reference: Option<&Bound<'_, PyAny>>,
        end_effector_reference: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let refs = [
            ref_spec(base_reference, "base_reference")?,
            ref_spec(end_effector_reference, "end_effector_reference")?,
        ];
        let input = Input::zero(model.get().model());
        Ok(Self {
            model,
            inner: Mutex::new(TrackerState {
                tracker,
                refs,
                held: [None, None],
                input,
            }),
        })
    }
}

/// The thesis's tracker settings (Sec. 5.5 on `models/ur10e_rail.toml`, Tables 5.13 and 5.15)
/// as a dict for `PoseTracker.from_settings`.
#[pyfunction]
fn tracker_settings(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let json = serde_json::to_string(&TrackerSettings::default())
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (json,))
}

#[pymethods]
impl PyPoseTracker {
    /// `end_effector`: a body (index or name) or a named frame of the model (`Model.frames`, a
    /// tool centre point), tracked as that frame. `actuated`: the joint coordinates driven
    /// (default every one that no coupling drives, as `from_settings`), each an index into Γ or
    /// a joint's name (all its coordinates), as a
    /// scenario tracker's `{ joint = … }` actuators; `base_actuated`: components of
    /// the base wrench `[f_x, f_y, f_z, τ_x, τ_y, τ_z]` driven (default none). References: a
    /// `pydq.Reference`, a constant pose, a callable `t -> (pose, velocity, acceleration)`, or
    /// None to hold the body's pose at the first step. Gains `(k, p)` of (3.92); defaults Table
    /// 5.13's. `alpha0`, `k_sigma`: SDA (Table 5.14); `p_delta`: the QP's weight of the CLF
    /// relaxation (Table 5.15); `reuse_active_set`: the QP first tries the previous step's
    /// active set, Clarabel running only when it changes (as the allocation key of the same name).
    /// The QP built here has no barrier: give barriers through `PoseTracker.from_settings`.
    #[new]
    #[pyo3(signature = (
        model, base, end_effector, base_reference = None, end_effector_reference = None,
        allocator = "pinv", actuated = None, base_actuated = None,
        base_gains = thesis::BASE_GAINS,
        end_effector_gains = thesis::END_EFFECTOR_GAINS,
        alpha0 = thesis::SDA_ALPHA0, k_sigma = thesis::SDA_K_SIGMA,
        p_delta = thesis::P_DELTA, reuse_active_set = true
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: Py<PyModel>,
        base: &Bound<'_, PyAny>,
        end_effector: &Bound<'_, PyAny>,
        base_reference: Option<&Bound<'_, PyAny>>,
        end_effector_reference: Option<&Bound<'_, PyAny>>,
        allocator: &str,
        actuated: Option<Vec<Bound<'_, PyAny>>>,
        base_actuated: Option<Vec<i64>>,
        base_gains: (f64, f64),
        end_effector_gains: (f64, f64),
        alpha0: f64,
        k_sigma: f64,
        p_delta: f64,
        reuse_active_set: bool,
    ) -> PyResult<Self> {
        let m = model.get();
        let dynamics = m.model();
        let coordinates = match actuated {
            None => dynamics.free_coordinates().collect(),
            Some(list) => coordinates(dynamics, &list)?,
        };
        let mut actuators: Vec<_> = coordinates.into_iter().map(Actuator::Joint).collect();
        actuators.extend(
            indices(base_actuated.unwrap_or_default(), "base_actuated", 6)?
                .into_iter()
                .map(Actuator::Base),
        );
        // The keyword arguments of every allocator are checked, whichever is chosen: a bad
        // value is a mistake even where it is not used.
        SvdMethod::Sda { alpha0, k_sigma }
            .check()
            .map_err(smm_err)?;
        ClfCbfQp::new(actuators.len(), p_delta, Vec::new()).map_err(smm_err)?;
        let allocation = match allocator {
            "pinv" => AllocationSettings::Pseudoinverse,
            "sda" => AllocationSettings::Sda { alpha0, k_sigma },
            "qp" => AllocationSettings::Qp(QpSettings {
                p_delta,
                barriers: Vec::new(),
                torque_bounds: None,
                reuse_active_set,
            }),
            other => {
                return Err(PyValueError::new_err(format!(
                    "allocator: expected \"pinv\", \"sda\" or \"qp\", got {other:?}"
                )));
            }
        };
        let (end_effector, end_effector_offset) = m.frame_arg(end_effector)?;
        let settings = TrackerSettings {
            base: m.body_arg(base)?,
            end_effector,
            end_effector_offset,
            actuators,
            base_gains: TrackingGains::new(base_gains.0, base_gains.1),
            end_effector_gains: TrackingGains::new(end_effector_gains.0, end_effector_gains.1),
            allocation,
        };
        let tracker = PoseTracker::from_settings(dynamics, &settings).map_err(smm_err)?;
        Self::with_tracker(model, tracker, base_reference, end_effector_reference)
    }

    /// The tracker of `settings`, a dict of `smm_control::settings::TrackerSettings` with
    /// names, as a scenario's `[control.tracker]` (`docs/scenarios.md`): bodies by index or
    /// name, `end_effector` also a named frame of the model (`Model.frames`); actuators as
    /// `{"joint": k}` (a coordinate of Γ, a joint's name for all its coordinates, or `"all"`)
    /// or `{"base": k}` (0–5, `"fx"` … `"tz"`, or `"all"`), every free joint if absent; the
    /// allocation with its barriers, whose `index` may be a one-coordinate joint's name and
    /// `bodies` names (a `sampled_exponential` condition needs its `period` here: no control
    /// rate is known); `pydq.tracker_settings()` gives the thesis's. Validated as a scenario's.
    /// References as for the constructor.
    #[staticmethod]
    #[pyo3(signature = (model, settings, base_reference = None, end_effector_reference = None))]
    fn from_settings(
        model: Py<PyModel>,
        settings: &Bound<'_, PyAny>,
        base_reference: Option<&Bound<'_, PyAny>>,
        end_effector_reference: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let py = settings.py();
        let strict = pyo3::types::PyDict::new(py);
        strict.set_item("allow_nan", false)?;
        let json: String = py
            .import("json")?
            .call_method("dumps", (settings,), Some(&strict))
            .map_err(|e| smm_err(format!("settings: every number must be finite ({e})")))?
            .extract()?;
        let value: serde_json::Value = serde_json::from_str(&json)
            .map_err(|e| PyValueError::new_err(format!("settings: {e}")))?;
        let settings = smm::named_settings::tracker_settings(&model.get().file, value, None)
            .map_err(|e| PyValueError::new_err(format!("settings: {e}")))?;
        let tracker =
            PoseTracker::from_settings(model.get().model(), &settings).map_err(smm_err)?;
        Self::with_tracker(model, tracker, base_reference, end_effector_reference)
    }

    /// One control step at state `x` and time `t` [s]: the command `u`, one entry per actuator
    /// (joint coordinates first, then base wrench components).
    fn step<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = self.model.get();
        let model = m.model();
        let state = m.posed_state(x)?;
        let t = finite(t, "t")?;
        // Python references are sampled without the tracker's lock held: a callable may read
        // the tracker (its errors, V) and would otherwise lock it again.
        let objects: [Option<Py<PyAny>>; 2] = {
            let s = self.inner();
            [0, 1].map(|k| match &s.refs[k] {
                RefSpec::Object(obj) => Some(obj.clone_ref(py)),
                RefSpec::Hold => None,
            })
        };
        let mut sampled = [None, None];
        for (k, obj) in objects.iter().enumerate() {
            if let Some(obj) = obj {
                sampled[k] = Some(sample_ref(obj.bind(py), t, ["base", "end_effector"][k])?);
            }
        }
        let mut guard = self.inner();
        let s = &mut *guard;
        let bodies = [s.tracker.base(), s.tracker.end_effector()];
        let offsets = [DualQuaternion::IDENTITY, s.tracker.end_effector_offset()];
        let mut samples = Vec::with_capacity(2);
        for k in 0..2 {
            samples.push(match sampled[k] {
                Some(sample) => sample,
                None => {
                    let pose = match s.held[k] {
                        Some(p) => p,
                        None => {
                            let mut ws = Workspace::new(model);
                            forward_kinematics(model, &mut ws, &state);
                            let p = frame_pose(&ws, bodies[k], &offsets[k]);
                            s.held[k] = Some(p);
                            p
                        }
                    };
                    ConstantPose::new(pose).map_err(smm_err)?.sample(t)
                }
            });
        }
        let command = s
            .tracker
            .step(model, &state, t, &Sampled(samples[0]), &Sampled(samples[1]))
            .map_err(smm_err)?;
        let u = out1(py, command.u.as_slice());
        s.input = Input::zero(model);
        s.tracker.apply(&mut s.input);
        Ok(u)
    }

    /// The last command as the dynamics' input: `(tau (D,), base_wrench (8,))`, for
    /// `model.dynamics(x, tau, base_wrench=base_wrench)`.
    fn input<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let s = self.inner();
        PyTuple::new(
            py,
            [
                out1(py, s.input.joint_actuation.as_slice()),
                out1(py, s.input.base_wrench.to_vec8().as_slice()),
            ],
        )
    }

    /// `|r_{X/R}|` [m] of `[base, end effector]` at the last step.
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let e = self.inner().tracker.errors().map(|e| e.position());
        out1(py, &e)
    }

    /// The rotation angle of `q_{X/R}` [rad] of `[base, end effector]` at the last step.
    #[getter]
    fn attitude_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let e = self.inner().tracker.errors().map(|e| e.attitude());
        out1(py, &e)
    }

    /// The CLF V (3.92) at the last step.
    #[getter]
    fn lyapunov(&self) -> f64 {
        self.inner().tracker.lyapunov()
    }

    /// What produced the last QP answer (`"Reused"`, `"Polished"`, …, as the log's
    /// `qp.source`); None without the QP or before the first step.
    #[getter]
    fn qp_source(&self) -> Option<String> {
        let s = self.inner();
        s.tracker.command().qp.map(|r| format!("{:?}", r.source))
    }
}

/// The coordinates of Γ named by `list`: an index each, or a joint's name for all its
/// coordinates.
fn coordinates(model: &smm_dynamics::Model, list: &[Bound<'_, PyAny>]) -> PyResult<Vec<usize>> {
    let d = model.dof() as i64;
    let mut out = Vec::with_capacity(list.len());
    for item in list {
        if let Ok(name) = item.extract::<String>() {
            let joint = model
                .joints()
                .iter()
                .find(|j| j.name == name)
                .ok_or_else(|| {
                    let names: Vec<&str> = model.joints().iter().map(|j| j.name.as_str()).collect();
                    PyValueError::new_err(format!(
                        "actuated: no joint named {name:?} (joints: {})",
                        names.join(", ")
                    ))
                })?;
            out.extend(joint.gamma_offset..joint.gamma_offset + joint.dof());
        } else {
            let k: i64 = item.extract().map_err(|_| {
                PyTypeError::new_err("actuated: expected coordinate indices or joint names")
            })?;
            out.extend(indices(vec![k], "actuated", d)?);
        }
    }
    Ok(out)
}

fn indices(v: Vec<i64>, name: &str, n: i64) -> PyResult<Vec<usize>> {
    v.into_iter()
        .map(|k| {
            if (0..n).contains(&k) {
                Ok(k as usize)
            } else {
                Err(PyValueError::new_err(format!(
                    "{name}: index {k} out of range 0..{n}"
                )))
            }
        })
        .collect()
}

/// Adds the classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyReference>()?;
    m.add_class::<PyPoseTracker>()?;
    m.add_function(wrap_pyfunction!(tracker_settings, m)?)?;
    Ok(())
}
