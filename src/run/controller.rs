//! The controller of a scenario, built from its [`Controller`] spec, behind one interface.

use smm_control::maneuver::{Phase, RelocateAndTrack};
use smm_control::settings::TrackerSettings;
use smm_control::{
    Circle, ConstantPose, ControlError, JointStabilizer, Linearization, PointToPoint, PoseTracker,
    Reference, ReferenceSample,
};
use smm_dynamics::{Input, Model, State, Workspace, forward_kinematics};

use crate::scenario::{Controller, ReferenceSpec};

/// A reference that starts `start` seconds late: `sample(t) = inner.sample(max(t − start, 0))`.
struct Delayed<R> {
    inner: R,
    start: f64,
}

impl<R: Reference> Reference for Delayed<R> {
    fn sample(&self, t: f64) -> ReferenceSample {
        self.inner.sample((t - self.start).max(0.0))
    }
}

/// The running controller.
pub(super) enum Active {
    Stabilizer(Box<JointStabilizer>),
    Tracker {
        tracker: Box<PoseTracker>,
        base_ref: Box<dyn Reference>,
        end_effector_ref: Box<dyn Reference>,
    },
    Maneuver {
        maneuver: Box<RelocateAndTrack>,
        end_effector_ref: Box<dyn Reference>,
    },
}

impl Active {
    /// Builds the controller of `spec` at the initial `state`.
    pub(super) fn new(model: &Model, state: &State, spec: &Controller) -> Result<Self, String> {
        let mut ws = Workspace::new(model);
        forward_kinematics(model, &mut ws, state);
        match spec {
            Controller::JointStabilization(settings) => {
                JointStabilizer::from_settings(model, settings)
                    .map(|s| Self::Stabilizer(Box::new(s)))
                    .map_err(|e| e.to_string())
            }
            Controller::Tracking(tracking) => Ok(Self::Tracker {
                tracker: Box::new(tracker(model, &tracking.tracker)?),
                base_ref: reference(
                    &tracking.base_reference,
                    ws.body_pose(tracking.tracker.base),
                )?,
                end_effector_ref: reference(
                    &tracking.end_effector_reference,
                    ws.body_pose(tracking.tracker.end_effector),
                )?,
            }),
            Controller::RelocateAndTrack {
                tracking,
                hold,
                center,
                settings,
            } => {
                let maneuver = RelocateAndTrack::new(
                    model,
                    state,
                    tracker(model, &tracking.tracker)?,
                    &tracking.tracker.actuators,
                    hold.as_slice(),
                    *center,
                    settings.clone(),
                )
                .map_err(|e| e.to_string())?;
                Ok(Self::Maneuver {
                    maneuver: Box::new(maneuver),
                    end_effector_ref: reference(
                        &tracking.end_effector_reference,
                        ws.body_pose(tracking.tracker.end_effector),
                    )?,
                })
            }
        }
    }

    /// One control step at `t`.
    pub(super) fn step(
        &mut self,
        model: &Model,
        state: &State,
        t: f64,
    ) -> Result<(), ControlError> {
        match self {
            Self::Stabilizer(s) => s.step(model, state).map(drop),
            Self::Tracker {
                tracker,
                base_ref,
                end_effector_ref,
            } => tracker
                .step(
                    model,
                    state,
                    t,
                    base_ref.as_ref(),
                    end_effector_ref.as_ref(),
                )
                .map(drop),
            Self::Maneuver {
                maneuver,
                end_effector_ref,
            } => maneuver
                .step(model, state, t, end_effector_ref.as_ref())
                .map(drop),
        }
    }

    /// Writes the last command into `input`.
    pub(super) fn apply(&self, input: &mut Input) {
        match self {
            Self::Stabilizer(s) => s.apply(input),
            Self::Tracker { tracker, .. } => tracker.apply(input),
            Self::Maneuver { maneuver, .. } => maneuver.apply(input),
        }
    }

    /// The linearization the last step factorized at its state, if the controller keeps one
    /// (the maneuver switches between two and is left out).
    pub(super) fn linearization_mut(&mut self) -> Option<&mut Linearization> {
        match self {
            Self::Stabilizer(s) => Some(s.linearization_mut()),
            Self::Tracker { tracker, .. } => Some(tracker.linearization_mut()),
            Self::Maneuver { .. } => None,
        }
    }

    /// The pose tracker, while it is the one in charge.
    pub(super) fn tracker(&self) -> Option<&PoseTracker> {
        match self {
            Self::Tracker { tracker, .. } => Some(tracker),
            Self::Maneuver { maneuver, .. } if maneuver.phase() == Phase::Tracking => {
                Some(maneuver.tracker())
            }
            _ => None,
        }
    }

    /// The maneuver's phase.
    pub(super) fn phase(&self) -> Option<&'static str> {
        match self {
            Self::Maneuver { maneuver, .. } => Some(match maneuver.phase() {
                Phase::Relocating => "Relocating",
                Phase::Settling => "Settling",
                Phase::Tracking => "Tracking",
            }),
            _ => None,
        }
    }
}

/// The pose tracker of `settings`.
fn tracker(model: &Model, settings: &TrackerSettings) -> Result<PoseTracker, String> {
    PoseTracker::from_settings(model, settings).map_err(|e| e.to_string())
}

/// The reference of `spec` for a body whose pose at t = 0 is `start`.
fn reference(
    spec: &ReferenceSpec,
    start: dq::DualQuaternion,
) -> Result<Box<dyn Reference>, String> {
    let error = |e: smm_control::ReferenceError| e.to_string();
    Ok(match spec {
        ReferenceSpec::Hold => Box::new(ConstantPose::new(start).map_err(error)?),
        ReferenceSpec::Constant { pose } => Box::new(ConstantPose::new(*pose).map_err(error)?),
        ReferenceSpec::Circle { center } => Box::new(Circle::thesis_at(*center).map_err(error)?),
        ReferenceSpec::PointToPoint {
            pose,
            start: delay,
            duration,
        } => Box::new(Delayed {
            inner: PointToPoint::new(start, *pose, *duration).map_err(error)?,
            start: *delay,
        }),
    })
}
