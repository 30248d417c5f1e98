//! [`Mismatched`]: a controller that runs on its own model while the plant integrates another
//! with the same topology (the thesis's "uncertainties in the physical properties"): the
//! controller sees the plant's state through its own body frames, and its base wrench reaches
//! the plant about the plant's base centre of mass.
//!
//! The plant's body frame P_i sits at its centre of mass, `c_i` (body axes) from the
//! controller's frame N_i, with the same axes
//! ([`smm_dynamics::Model::with_mass_properties`]). The controller's view of the plant's state
//! ([`to_controller`]) is then, by (2.25) and the velocity of a point of a rigid body,
//! `q_{N_1/I} = q_{P_1/I} (1 − ε ½ c_1)`, Γ unchanged and
//! `ω^{N_i} + ε v^{N_i} = ω + ε (v − ω × c_i)` for every body.

use dq::{DualQuaternion, Quaternion};
use nalgebra::Vector3;
use smm_dynamics::{Input, Model, State};

use crate::controller::Controller;
use crate::error::ControlError;
use crate::linearization::Linearization;
use crate::maneuver::Phase;
use crate::stabilization::JointStabilizer;
use crate::tracking::PoseTracker;

/// `inner` on `model`, driving a plant whose body frames sit `com_offset[i]` from the
/// controller's (zero: the same frames, e.g. a controller model file with other masses).
pub struct Mismatched {
    inner: Box<dyn Controller>,
    model: Model,
    com_offset: Vec<Vector3<f64>>,
    /// The plant's state in the controller's frames, at the last step.
    view: State,
}

impl Mismatched {
    /// `inner`, built on `model` (the controller's), with the plant's centres of mass at
    /// `com_offset` (one per body, body axes \[m\]). Refuses offsets of another length than
    /// the bodies.
    pub fn new(
        inner: Box<dyn Controller>,
        model: Model,
        com_offset: Vec<Vector3<f64>>,
    ) -> Result<Self, ControlError> {
        if com_offset.len() != model.n_bodies() {
            return Err(ControlError::Settings(format!(
                "{} centre-of-mass offsets given, the model has {} bodies",
                com_offset.len(),
                model.n_bodies()
            )));
        }
        Ok(Self {
            inner,
            view: State::new(&model),
            model,
            com_offset,
        })
    }

    /// The controller's model.
    pub fn model(&self) -> &Model {
        &self.model
    }
}

/// `pose` (of the frame P) composed with the translation `r` in P's axes: the pose of the
/// frame at `r` from P with P's axes, `pose (1 + ε ½ r)` (2.25); `pose` itself, bit for bit,
/// for a zero `r`.
pub fn translated(pose: &DualQuaternion, r: &Vector3<f64>) -> DualQuaternion {
    if *r == Vector3::zeros() {
        return *pose;
    }
    *pose * DualQuaternion::from_rotation_translation_local(Quaternion::IDENTITY, *r)
}

/// The dual velocity `ω + ε v` of a frame (in its axes) seen at the point `r` from its
/// origin, axes kept: `ω + ε (v + ω × r)`; `w` itself, bit for bit, for a zero `r`.
pub fn velocity_at(w: &DualQuaternion, r: &Vector3<f64>) -> DualQuaternion {
    if *r == Vector3::zeros() {
        return *w;
    }
    let (omega, v) = (w.r.vector(), w.d.vector());
    DualQuaternion::pure(omega, v + omega.cross(r))
}

/// `view` ← the plant's `state` in the controller's frames, whose origins sit `−com_offset[i]`
/// from the plant's (see the module's doc). No allocation.
pub fn to_controller(state: &State, com_offset: &[Vector3<f64>], view: &mut State) {
    view.x.copy_from(&state.x);
    view.set_q_base(&translated(&state.q_base(), &-com_offset[0]));
    for (i, c) in com_offset.iter().enumerate() {
        view.set_y(i, &velocity_at(&state.y(i), &-c));
    }
}

impl Controller for Mismatched {
    /// The inner controller's step on its model, at the plant's `state` seen in its frames
    /// ([`to_controller`]); `model` (the plant's) is not used.
    fn step(&mut self, _model: &Model, state: &State, t: f64) -> Result<(), ControlError> {
        to_controller(state, &self.com_offset, &mut self.view);
        self.inner.step(&self.model, &self.view, t)
    }

    /// The inner controller's command, then the base wrench of `input` (in a closed loop, the
    /// command's alone) moved by the transport theorem (2.30) from the controller's base frame
    /// to the plant's centre of mass, `f + ε (τ − c_1 × f)`; untouched for a zero `c_1`.
    fn apply(&self, input: &mut Input) {
        self.inner.apply(input);
        let c = &self.com_offset[0];
        if *c != Vector3::zeros() {
            input.base_wrench = input.base_wrench.transport_wrench(&-c);
        }
    }

    /// None: the inner controller's factorization is of its model, not of the plant's.
    fn linearization_mut(&mut self) -> Option<&mut Linearization> {
        None
    }

    /// None, as [`Self::linearization_mut`].
    fn linearization(&self) -> Option<&Linearization> {
        None
    }

    fn tracker(&self) -> Option<&PoseTracker> {
        self.inner.tracker()
    }

    /// The inner controller's, which sees the state in the controller model's frames.
    fn stabilizer(&self) -> Option<&JointStabilizer> {
        self.inner.stabilizer()
    }

    fn phase(&self) -> Option<Phase> {
        self.inner.phase()
    }
}
