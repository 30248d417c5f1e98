//! `pydq.Model`: a model file (`docs/models.md`) with its dynamics, kinematics and diagnostics
//! on states `x = [q_{o_1/I} (8), Γ (D), 𝒴 (8N)]` (2.97).
//!
//! States and inputs with a NaN or infinite entry are refused (`SmmError`), and so is a result
//! that overflows. Whatever reads the bodies' inertial poses (`body_poses`, `dual_momentum`,
//! `center_of_mass`, and the tracker) also refuses a base pose farther than
//! `smm_dynamics::POSE_TOLERANCE` from the unit set; `dynamics` and `joint_accelerations` do
//! not, since an integrator's intermediate stages leave it.
//!
//! Generalized coordinates (`mass_matrix`, `nonlinear_effects`, `generalized_forces`,
//! `momentum_matrix`; Pinocchio's free-flyer layout): the velocity `ν = [v_b, ω_b, Γ̇]`
//! (6 + D), the base's centre-of-mass velocity and angular velocity in base axes, then `Γ̇`; the
//! generalized force `[f_b, τ_b, Q_Γ]`, the base wrench about its CoM in base axes, then per
//! joint the force conjugate to its rates: τ_z for R, f_z for P, `M(Γ)ᵀ τ` for S (2.51),
//! `[τ_z, f_z]` for C (the order of Γ), f for U.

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
    Input, Model, State, Workspace, forward_dynamics, forward_kinematics, frame_jacobian,
    generalized_forces, generalized_jacobian, inverse_dynamics, joint_reactions, manipulability,
    mass_matrix, momentum_matrix, nonlinear_effects, state_derivative, state_from_joints,
};

use crate::algebra::dual_quaternion_arg;
use crate::arrays::{any_vector, finite_output, matrix, out1, out2, vector};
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
        let len = model.state_len();
        let v = any_vector(x, "x", len)?;
        // `from_vec` refuses a non-finite entry; the checked read then says which one.
        State::from_vec(model, v)
            .map_err(|e| vector(x, "x", len).err().unwrap_or_else(|| smm_err(e)))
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

    /// A frame from an int or a body name (the body's own frame), or the name of one of the
    /// model file's named frames (`Model.frames`): its body and its pose in it `q_{e/o_b}`. A
    /// model without frames refuses a name as [`Self::body_arg`] does.
    pub fn frame_arg(&self, frame: &Bound<'_, PyAny>) -> PyResult<(usize, DualQuaternion)> {
        let model = self.model();
        if let Ok(name) = frame.extract::<String>()
            && model.body_index(&name).is_none()
            && !self.file.frames.is_empty()
        {
            return self
                .file
                .frame(&name)
                .map(|f| (f.body, f.pose))
                .ok_or_else(|| {
                    let bodies: Vec<&str> =
                        model.bodies().iter().map(|b| b.name.as_str()).collect();
                    let frames: Vec<&str> =
                        self.file.frames.iter().map(|f| f.name.as_str()).collect();
                    PyValueError::new_err(format!(
                        "body: no body or frame named {name:?} (bodies: {}; frames: {})",
                        bodies.join(", "),
                        if frames.is_empty() {
                            "none".to_owned()
                        } else {
                            frames.join(", ")
                        }
                    ))
                });
        }
        Ok((self.body_arg(frame)?, DualQuaternion::IDENTITY))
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

    /// The model of `__reduce__`'s state: a model TOML's or a URDF's text, and where it was
    /// read from (where its mounts and meshes are looked up).
    #[staticmethod]
    fn _from_source(text: &str, origin: &str) -> PyResult<Self> {
        model_from_source(text, origin).map(Self::new)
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

    /// The joint couplings the dynamics enforce (a URDF mounted with `mimic = "coupled"`):
    /// `(follower, leader, multiplier, offset)` per coupling, `Γ_follower = multiplier
    /// Γ_leader + offset`; the state constructors set each follower from its leader.
    #[getter]
    fn couplings(&self) -> Vec<(String, String, f64, f64)> {
        let model = &self.file.model;
        let name = |j: usize| model.joints()[j].name.clone();
        model
            .couplings()
            .iter()
            .map(|c| (name(c.follower), name(c.leader), c.multiplier, c.offset))
            .collect()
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
    /// body's velocity from (5.6). A coupled joint (`couplings`) takes its Γ and Γ̇ from its
    /// leader's.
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
        let mut reactions = vec![0.0; model.n_reactions()];
        joint_reactions(model, &ws, &mut reactions).map_err(smm_err)?;
        finite_output(x_dot.as_slice(), "dynamics (x_dot)")?;
        finite_output(&reactions, "dynamics (reactions)")?;
        PyTuple::new(py, [out1(py, x_dot.as_slice()), out1(py, &reactions)])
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

    /// Inverse dynamics (RNEA): the joint actuation `tau` (D, the layout `dynamics` takes:
    /// Table 2.11, joint axes) and the base actuation wrench `base_wrench` (8, `f + ε τ` about
    /// its CoM, base axes) under which the state `x` has the joint accelerations `gamma_ddot`
    /// (D) and the base dual acceleration `base_acceleration` (8, `ω̇ + ε v̇` in base axes,
    /// default zero), with the body wrenches `wrenches` (N × 8, default zero). With
    /// `reactions=True` also the joint reactions 𝒯 (R) of that motion. Returns
    /// `(tau, base_wrench)` or `(tau, base_wrench, reactions)`.
    #[pyo3(signature = (x, gamma_ddot, base_acceleration = None, wrenches = None, reactions = false))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        gamma_ddot: &Bound<'py, PyAny>,
        base_acceleration: Option<&Bound<'py, PyAny>>,
        wrenches: Option<&Bound<'py, PyAny>>,
        reactions: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let model = self.model();
        let state = self.state(x)?;
        let gamma_ddot = vector(gamma_ddot, "gamma_ddot", model.dof())?;
        let base_acceleration = match base_acceleration {
            Some(a) => dual_quaternion_arg(a, "base_acceleration")?,
            None => DualQuaternion::ZERO,
        };
        let input = self.input(None, wrenches, None)?;
        let mut tau = vec![0.0; model.dof()];
        let mut ws = self.ws();
        let base = inverse_dynamics(
            model,
            &mut ws,
            &state,
            &base_acceleration,
            &gamma_ddot,
            &input.body_wrenches,
            &mut tau,
        )
        .map_err(smm_err)?
        .to_vec8();
        finite_output(&tau, "inverse_dynamics (tau)")?;
        finite_output(base.as_slice(), "inverse_dynamics (base_wrench)")?;
        let mut out = vec![out1(py, &tau), out1(py, base.as_slice())];
        if reactions {
            let mut t = vec![0.0; model.n_reactions()];
            joint_reactions(model, &ws, &mut t).map_err(smm_err)?;
            finite_output(&t, "inverse_dynamics (reactions)")?;
            out.push(out1(py, &t));
        }
        PyTuple::new(py, out)
    }

    /// The joint-space mass matrix `M` (CRBA), (6 + D) × (6 + D), symmetric positive definite,
    /// in the generalized coordinates of the module docs: the kinetic energy is `½ νᵀ M ν`, and
    /// `M ν̇ + nonlinear_effects(x, w) = generalized_forces(x, tau, base_wrench)`.
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let model = self.model();
        let state = self.state(x)?;
        let n = 6 + model.dof();
        let mut m = DMatrix::zeros(n, n);
        mass_matrix(model, &mut self.ws(), &state, &mut m).map_err(smm_err)?;
        finite_output(m.as_slice(), "mass_matrix")?;
        Ok(crate::arrays::out_matrix(py, &m))
    }

    /// The nonlinear effects `c` (6 + D): the generalized forces that hold the generalized
    /// acceleration at zero — velocity products less the generalized forces of the body
    /// wrenches `wrenches` (N × 8, default zero).
    #[pyo3(signature = (x, wrenches = None))]
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        wrenches: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let model = self.model();
        let state = self.state(x)?;
        let input = self.input(None, wrenches, None)?;
        let mut c = DVector::zeros(6 + model.dof());
        nonlinear_effects(model, &mut self.ws(), &state, &input.body_wrenches, &mut c)
            .map_err(smm_err)?;
        finite_output(c.as_slice(), "nonlinear_effects")?;
        Ok(out1(py, c.as_slice()))
    }

    /// The generalized forces (6 + D) of the joint actuation `tau` (D, as `dynamics` takes it)
    /// and the base wrench `base_wrench` (8), both default zero.
    #[pyo3(signature = (x, tau = None, base_wrench = None))]
    fn generalized_forces<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        tau: Option<&Bound<'py, PyAny>>,
        base_wrench: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let model = self.model();
        let state = self.state(x)?;
        let input = self.input(tau, None, base_wrench)?;
        let mut q = DVector::zeros(6 + model.dof());
        generalized_forces(model, &state, &input, &mut q).map_err(smm_err)?;
        finite_output(q.as_slice(), "generalized_forces")?;
        Ok(out1(py, q.as_slice()))
    }

    /// The momentum matrix `A`, 6 × (6 + D): the system's linear momentum and its angular
    /// momentum about the system's centre of mass, inertial axes, are `A ν` (Pinocchio's
    /// centroidal momentum map).
    fn momentum_matrix<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let model = self.model();
        let state = self.posed_state(x)?;
        let mut a = DMatrix::zeros(6, 6 + model.dof());
        momentum_matrix(model, &mut self.ws(), &state, &mut a).map_err(smm_err)?;
        finite_output(a.as_slice(), "momentum_matrix")?;
        Ok(crate::arrays::out_matrix(py, &a))
    }

    /// The generalized Jacobian (Umetani–Yoshida) of `body` (index or name, default the last
    /// body), 6 × D: the body's dual velocity `[ω; v]` (its own axes, `v` of its CoM) is
    /// `J* Γ̇` when the system's momentum is zero — the base moving as the momentum requires.
    #[pyo3(signature = (x, body = None))]
    fn generalized_jacobian<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        body: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let model = self.model();
        let state = self.posed_state(x)?;
        let b = match body {
            Some(b) => self.body_arg(b)?,
            None => model.n_bodies() - 1,
        };
        let mut jac = DMatrix::zeros(6, model.dof());
        generalized_jacobian(model, &mut self.ws(), &state, b, &mut jac).map_err(smm_err)?;
        finite_output(jac.as_slice(), "generalized_jacobian")?;
        Ok(crate::arrays::out_matrix(py, &jac))
    }

    /// Every body's pose `q_{o_i/I}`, N × 8.
    fn body_poses<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (_, ws) = self.kinematics(x)?;
        body_poses_out(py, self.model(), &ws)
    }

    /// The body Jacobian (2.54) of `body` (index or name), 8 × D: `ω^{o_b}_{o_b/o_1} = J Γ̇`;
    /// for a named frame of the model file (`Model.frames`, e.g. a tool centre point), the
    /// frame's Jacobian, each column moved to the frame by (2.27): `ω^e_{e/o_1} = J Γ̇`.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        body: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let jac = self.jacobian_matrix(x, body)?;
        Ok(crate::arrays::out_matrix(py, &jac))
    }

    /// The manipulability index (5.4) `√det(J̃ J̃ᵀ)` of `body` (default the last body) or of a
    /// named frame, from its `jacobian`.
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

    /// Pickled as its file's text: rebuilt without reading a file.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("pydq._restore")?.getattr("model")?;
        let state = (self.file.source.as_str(), self.file.origin.as_str());
        PyTuple::new(py, [restore, state.into_pyobject(py)?.into_any()])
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
        let (b, offset) = self.frame_arg(body)?;
        let mut ws = self.ws();
        forward_kinematics(model, &mut ws, &state);
        frame_jacobian_out(model, &ws, state.gamma(), b, &offset)
    }
}

/// Every body's pose `q_{o_i/I}` from the forward kinematics in `ws`, N × 8.
pub(crate) fn body_poses_out<'py>(
    py: Python<'py>,
    model: &Model,
    ws: &Workspace,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = model.n_bodies();
    let mut v = Vec::with_capacity(8 * n);
    for i in 0..n {
        v.extend_from_slice(ws.body_pose(i).to_vec8().as_slice());
    }
    finite_output(&v, "body_poses")?;
    Ok(out2(py, n, 8, v))
}

/// The Jacobian (8 × D) of the frame at `offset` on `body` from the forward kinematics in `ws`
/// at coordinates `gamma` ([`frame_jacobian`]).
pub(crate) fn frame_jacobian_out(
    model: &Model,
    ws: &Workspace,
    gamma: &[f64],
    body: usize,
    offset: &DualQuaternion,
) -> PyResult<DMatrix<f64>> {
    let mut jac = DMatrix::zeros(8, model.dof());
    frame_jacobian(model, ws, gamma, body, offset, &mut jac);
    finite_output(jac.as_slice(), "jacobian")?;
    Ok(jac)
}

/// Adds the class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()
}

/// The model file of `text` read from `origin`: a URDF or a model TOML
/// (`smm::model_file::parse_model_at`), meshes looked up through `SMM_PACKAGE_PATH`.
pub fn model_from_source(text: &str, origin: &str) -> PyResult<smm::model_file::ModelFile> {
    let packages = smm::model_file::PackagePath::from_env();
    smm::model_file::parse_model_at(text, std::path::Path::new(origin), &packages).map_err(smm_err)
}
