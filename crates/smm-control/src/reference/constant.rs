//! A constant pose: the set-point reference.

use dq::DualQuaternion;
use smm_dynamics::{Model, State, Workspace, forward_kinematics};

use super::{Reference, ReferenceError, ReferenceSample, unit_pose};

/// A reference that stays at one pose `q_{E/I}`, with zero dual velocity and acceleration
/// ((3.84) with `ω = v = 0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantPose {
    pose: DualQuaternion,
}

impl ConstantPose {
    /// The constant reference at `pose` (2.25), which must be unit within
    /// [`POSE_TOLERANCE`](super::POSE_TOLERANCE); it is projected onto the unit set.
    pub fn new(pose: DualQuaternion) -> Result<Self, ReferenceError> {
        Ok(Self {
            pose: unit_pose(&pose, "constant pose")?,
        })
    }

    /// The reference that holds `body` where it is at `state` (its pose by
    /// [`forward_kinematics`], in a workspace of its own).
    pub fn holding(model: &Model, state: &State, body: usize) -> Result<Self, ReferenceError> {
        let mut ws = Workspace::new(model);
        forward_kinematics(model, &mut ws, state);
        Self::new(ws.body_pose(body))
    }

    /// The pose `q_{E/I}`.
    pub fn pose(&self) -> DualQuaternion {
        self.pose
    }
}

impl Reference for ConstantPose {
    /// The pose, with `ω^I = ω̇^I = 0` (3.84).
    fn sample(&self, _t: f64) -> ReferenceSample {
        ReferenceSample {
            pose: self.pose,
            velocity: DualQuaternion::ZERO,
            acceleration: DualQuaternion::ZERO,
        }
    }
}
