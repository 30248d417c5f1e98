//! One interface for the three controllers: [`Controller`], a step at a state and a time
//! followed by writing the command into the input, with what a closed loop reads back (the
//! linearization to reuse, the pose tracker's errors and QP report, the joint stabilizer's
//! Lyapunov function, the maneuver's phase).
//! The trackers own their references here ([`Tracking`], [`Maneuver`]).

use smm_dynamics::{Input, Model, State};

use crate::error::ControlError;
use crate::linearization::Linearization;
use crate::maneuver::{Phase, RelocateAndTrack};
use crate::reference::{ConstantPose, Reference};
use crate::settings::TrackerSettings;
use crate::stabilization::JointStabilizer;
use crate::tracking::PoseTracker;

/// A controller sampled by a closed loop ([`crate::ClosedLoop`]).
pub trait Controller: Send {
    /// The command at `state` and time `t` \[s\], kept until the next step. No allocation.
    fn step(&mut self, model: &Model, state: &State, t: f64) -> Result<(), ControlError>;

    /// Writes the last command into the actuation of `input` (other entries untouched).
    fn apply(&self, input: &mut Input);

    /// The linearization the last step factorized at its state, if the controller keeps one
    /// ([`Linearization::state_derivative`] then gives the state equation there without a new
    /// factorization).
    fn linearization_mut(&mut self) -> Option<&mut Linearization>;

    /// The linearization of the last step, if the controller keeps one.
    fn linearization(&self) -> Option<&Linearization>;

    /// The pose tracker, while it is the one in charge (its errors, CLF and QP report).
    fn tracker(&self) -> Option<&PoseTracker> {
        None
    }

    /// The joint stabilizer, while it is the one in charge (its Lyapunov function (3.75)).
    fn stabilizer(&self) -> Option<&JointStabilizer> {
        None
    }

    /// The relocate-and-track maneuver (Sec. 5.6), for the controller that runs one.
    fn maneuver(&self) -> Option<&RelocateAndTrack> {
        None
    }

    /// The maneuver's phase (Sec. 5.6), for the controllers that have one.
    fn phase(&self) -> Option<Phase> {
        self.maneuver().map(RelocateAndTrack::phase)
    }
}

impl Controller for JointStabilizer {
    /// (3.82); the stabilizer does not depend on time.
    fn step(&mut self, model: &Model, state: &State, _t: f64) -> Result<(), ControlError> {
        JointStabilizer::step(self, model, state).map(drop)
    }

    fn apply(&self, input: &mut Input) {
        JointStabilizer::apply(self, input);
    }

    fn linearization_mut(&mut self) -> Option<&mut Linearization> {
        Some(JointStabilizer::linearization_mut(self))
    }

    fn linearization(&self) -> Option<&Linearization> {
        Some(JointStabilizer::linearization(self))
    }

    fn stabilizer(&self) -> Option<&JointStabilizer> {
        Some(self)
    }
}

/// A reference a closed loop can own and move between threads.
pub type BoxedReference = Box<dyn Reference + Send>;

/// The pose tracker (3.106) with its two references.
pub struct Tracking {
    tracker: PoseTracker,
    base_reference: BoxedReference,
    end_effector_reference: BoxedReference,
}

impl Tracking {
    /// `tracker` following `base_reference` with the base and `end_effector_reference` with
    /// the end effector.
    pub fn new(
        tracker: PoseTracker,
        base_reference: BoxedReference,
        end_effector_reference: BoxedReference,
    ) -> Self {
        Self {
            tracker,
            base_reference,
            end_effector_reference,
        }
    }

    /// The tracker of `settings` on `model` with the base held where it is at `state`
    /// ([`ConstantPose::holding`], as Sec. 5.5 holds the cart) and the end effector following
    /// `end_effector_reference`.
    pub fn holding_base(
        model: &Model,
        state: &State,
        settings: &TrackerSettings,
        end_effector_reference: BoxedReference,
    ) -> Result<Self, ControlError> {
        Ok(Self::new(
            PoseTracker::from_settings(model, settings)?,
            Box::new(ConstantPose::holding(model, state, settings.base)?),
            end_effector_reference,
        ))
    }
}

impl Controller for Tracking {
    /// (3.106) at the references' samples at `t`.
    fn step(&mut self, model: &Model, state: &State, t: f64) -> Result<(), ControlError> {
        self.tracker
            .step(
                model,
                state,
                t,
                self.base_reference.as_ref(),
                self.end_effector_reference.as_ref(),
            )
            .map(drop)
    }

    fn apply(&self, input: &mut Input) {
        self.tracker.apply(input);
    }

    fn linearization_mut(&mut self) -> Option<&mut Linearization> {
        Some(self.tracker.linearization_mut())
    }

    fn linearization(&self) -> Option<&Linearization> {
        Some(self.tracker.linearization())
    }

    fn tracker(&self) -> Option<&PoseTracker> {
        Some(&self.tracker)
    }
}

/// Relocate-and-track (Sec. 5.6) with the end effector's reference of its tracking phase.
pub struct Maneuver {
    maneuver: RelocateAndTrack,
    end_effector_reference: BoxedReference,
}

impl Maneuver {
    /// `maneuver`, whose tracking phase follows `end_effector_reference`.
    pub fn new(maneuver: RelocateAndTrack, end_effector_reference: BoxedReference) -> Self {
        Self {
            maneuver,
            end_effector_reference,
        }
    }
}

impl Controller for Maneuver {
    /// (5.12)–(5.13), then (3.106).
    fn step(&mut self, model: &Model, state: &State, t: f64) -> Result<(), ControlError> {
        self.maneuver
            .step(model, state, t, self.end_effector_reference.as_ref())
            .map(drop)
    }

    fn apply(&self, input: &mut Input) {
        self.maneuver.apply(input);
    }

    /// None: the maneuver switches between two linearizations.
    fn linearization_mut(&mut self) -> Option<&mut Linearization> {
        None
    }

    /// None, as [`Self::linearization_mut`].
    fn linearization(&self) -> Option<&Linearization> {
        None
    }

    fn tracker(&self) -> Option<&PoseTracker> {
        (self.maneuver.phase() == Phase::Tracking).then(|| self.maneuver.tracker())
    }

    fn stabilizer(&self) -> Option<&JointStabilizer> {
        (self.maneuver.phase() != Phase::Tracking).then(|| self.maneuver.stabilizer())
    }

    fn maneuver(&self) -> Option<&RelocateAndTrack> {
        Some(&self.maneuver)
    }
}
