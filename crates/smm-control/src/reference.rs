//! Reference trajectories for pose tracking (thesis Secs. 3.4.2 and 5.4).
//!
//! A [`Reference`] gives, at time `t`, a [`ReferenceSample`]: the pose `q_{E/I}`, its dual
//! velocity `ω^I_{E/I}` and its dual acceleration `ω̇^I_{E/I}`, all in the inertial frame, in the
//! form of (3.83)–(3.84) and (5.8), (5.11):
//!
//! - pose `q_{E/I} = q + ε ½ r^I q` (3.84), (5.8);
//! - dual velocity `ω^I = ω + ε (v + r × ω)` (3.84), (5.11): the one with `q̇ = ½ ω^I q` (2.28),
//!   as `docs/design.md` fixes it (Table 2.5 and (2.27) print `ω + ε(v + ω × r)`, which does not
//!   satisfy (2.28));
//! - dual acceleration `ω̇^I`, the time derivative of `ω^I`:
//!   `d/dt (ω + ε(v + r × ω)) = ω̇ + ε (v̇ + v × ω + r × ω̇)`, since `ṙ = v`. (3.83)–(3.84)
//!   print `ω̇ + ε (v̇ − ω̇ × r − ω × v)` and (5.11) prints `ω̇ + ε (v̇ + r × ω̇ − ω × v)`; both
//!   equal the derivative term by term (`−ω̇ × r = r × ω̇`, `−ω × v = v × ω`), so the printed
//!   forms are right.
//!
//! Here `r`, `v`, `ω` are the position and velocity of the frame's origin and its angular
//! velocity, all in inertial axes. The references are [`ConstantPose`], the thesis's [`Circle`]
//! (5.7)–(5.11) and [`PointToPoint`] (a ScLERP screw path with a minimum-jerk time law).
//! Sampling never allocates. The body-axes versions of (3.85) are `q_b_i.to_local(ω^I)` and
//! `q_b_i.to_local(ω̇^I)`; note that (3.85) maps the inertial derivative `ω̇^I` into body axes,
//! which is not the time derivative of `q_b_i* ω^I q_b_i` when the body turns.

mod circle;
mod constant;
mod delayed;
mod point_to_point;

pub use circle::Circle;
pub use constant::ConstantPose;
pub use delayed::Delayed;
pub use point_to_point::{PointToPoint, minimum_jerk};

use dq::{DualQuaternion, Quaternion};
use nalgebra::Vector3;
use thiserror::Error;

/// How far from unit a pose or attitude given to a constructor, or sampled from a reference by
/// the tracker, may be (in `|‖q_r‖ − 1|` and `|q_r · q_d|`, the two constraints under (2.25))
/// before it is refused; within it, the input is projected onto the unit set. The same
/// tolerance as a state's base pose (`smm_dynamics::POSE_TOLERANCE`).
pub use smm_dynamics::POSE_TOLERANCE;

/// A reference trajectory for pose tracking (Sec. 3.4.2): what the "trajectory generator" of
/// (3.83)–(3.84) provides at every time step. Object-safe: controllers may hold a
/// `Box<dyn Reference>`.
pub trait Reference {
    /// The pose, dual velocity and dual acceleration at time `t` \[s\], in the forms of (3.84)
    /// and (5.11). Does not allocate.
    fn sample(&self, t: f64) -> ReferenceSample;
}

impl<R: Reference + ?Sized> Reference for &R {
    #[inline]
    fn sample(&self, t: f64) -> ReferenceSample {
        (**self).sample(t)
    }
}

impl<R: Reference + ?Sized> Reference for Box<R> {
    #[inline]
    fn sample(&self, t: f64) -> ReferenceSample {
        (**self).sample(t)
    }
}

/// One sample of a reference (3.84): pose, dual velocity and dual acceleration of the
/// reference frame E relative to the inertial frame I, in inertial axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSample {
    /// The pose `q_{E/I} = q + ε ½ r^I q` (3.84), (5.8), a unit dual quaternion.
    pub pose: DualQuaternion,
    /// The dual velocity `ω^I_{E/I} = ω + ε (v + r × ω)` (3.84), (5.11), with
    /// `q̇_{E/I} = ½ ω^I_{E/I} q_{E/I}` (2.28).
    pub velocity: DualQuaternion,
    /// The dual acceleration `ω̇^I_{E/I} = ω̇ + ε (v̇ + v × ω + r × ω̇)`, the time derivative of
    /// [`Self::velocity`]; (3.84) and (5.11) print equal forms (see the module's docs).
    pub acceleration: DualQuaternion,
}

impl ReferenceSample {
    /// The sample (3.84)/(5.11) built from the attitude `q = q_{E/I}`, the position `r^I`, the
    /// angular and linear velocities `ω^I`, `v^I` and their derivatives, all in inertial axes:
    /// `q + ε ½ r q`, `ω + ε (v + r × ω)`, `ω̇ + ε (v̇ + v × ω + r × ω̇)`.
    pub fn from_motion(
        attitude: Quaternion,
        position: Vector3<f64>,
        angular_velocity: Vector3<f64>,
        linear_velocity: Vector3<f64>,
        angular_acceleration: Vector3<f64>,
        linear_acceleration: Vector3<f64>,
    ) -> Self {
        let (r, w, v) = (position, angular_velocity, linear_velocity);
        let (w_dot, v_dot) = (angular_acceleration, linear_acceleration);
        Self {
            pose: DualQuaternion::from_rotation_translation_reference(attitude, r),
            velocity: DualQuaternion::pure(w, v + r.cross(&w)),
            acceleration: DualQuaternion::pure(w_dot, v_dot + v.cross(&w) + r.cross(&w_dot)),
        }
    }

    /// The position `r^I_{E/I} = 2 vec(q_d q_r*)` of the frame's origin (3.83).
    #[inline]
    pub fn position(&self) -> Vector3<f64> {
        self.pose.translation_reference()
    }

    /// The angular velocity `ω^I_{E/I}`: the real part of [`Self::velocity`].
    #[inline]
    pub fn angular_velocity(&self) -> Vector3<f64> {
        self.velocity.r.vector()
    }

    /// The velocity `v^I_{E/I}` of the frame's origin, from (3.84): dual part minus `r × ω`.
    #[inline]
    pub fn linear_velocity(&self) -> Vector3<f64> {
        self.velocity.d.vector() - self.position().cross(&self.angular_velocity())
    }

    /// The angular acceleration `ω̇^I_{E/I}`: the real part of [`Self::acceleration`].
    #[inline]
    pub fn angular_acceleration(&self) -> Vector3<f64> {
        self.acceleration.r.vector()
    }

    /// The acceleration `v̇^I_{E/I}` of the frame's origin, from (3.84): dual part minus
    /// `v × ω + r × ω̇`.
    #[inline]
    pub fn linear_acceleration(&self) -> Vector3<f64> {
        let (r, w) = (self.position(), self.angular_velocity());
        self.acceleration.d.vector()
            - self.linear_velocity().cross(&w)
            - r.cross(&self.angular_acceleration())
    }
}

/// Why a reference was refused.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ReferenceError {
    /// A parameter with a NaN or infinite entry.
    #[error("reference: {0} has a non-finite entry")]
    NonFinite(&'static str),
    /// A circle radius below zero.
    #[error("reference: the circle's radius must be non-negative, got {0}")]
    NegativeRadius(f64),
    /// A point-to-point duration that is not positive.
    #[error("reference: the duration must be positive, got {0}")]
    NonPositiveDuration(f64),
    /// A quaternion or dual quaternion farther than [`POSE_TOLERANCE`] from unit.
    #[error(
        "reference: {what} is not unit (deviation {deviation:e}, tolerance {POSE_TOLERANCE:e})"
    )]
    NotUnit {
        /// Which parameter.
        what: &'static str,
        /// The larger of `|‖q_r‖ − 1|` and `|q_r · q_d|`.
        deviation: f64,
    },
}

/// Checks that `q` is finite and within [`POSE_TOLERANCE`] of the unit set, and projects it.
pub(crate) fn unit_pose(
    q: &DualQuaternion,
    what: &'static str,
) -> Result<DualQuaternion, ReferenceError> {
    ReferenceSample {
        pose: *q,
        velocity: DualQuaternion::ZERO,
        acceleration: DualQuaternion::ZERO,
    }
    .check(what)?;
    Ok(q.normalize())
}

impl ReferenceSample {
    /// Refuses a sample with a NaN or infinite entry or a pose farther than [`POSE_TOLERANCE`]
    /// from the unit set, as the tracker does at every step; `what` names the reference in the
    /// error. A pose within the tolerance is used as it is. No allocation.
    pub fn check(&self, what: &'static str) -> Result<(), ReferenceError> {
        let finite = |q: &DualQuaternion| q.to_vec8().iter().all(|x| x.is_finite());
        if !(finite(&self.pose) && finite(&self.velocity) && finite(&self.acceleration)) {
            return Err(ReferenceError::NonFinite(what));
        }
        let deviation = smm_dynamics::unit_deviation(&self.pose);
        if deviation > POSE_TOLERANCE {
            return Err(ReferenceError::NotUnit { what, deviation });
        }
        Ok(())
    }
}

/// Checks that `q` is finite and within [`POSE_TOLERANCE`] of unit norm, and normalizes it.
pub(crate) fn unit_attitude(
    q: &Quaternion,
    what: &'static str,
) -> Result<Quaternion, ReferenceError> {
    let pose = unit_pose(&DualQuaternion::new(*q, Quaternion::ZERO), what)?;
    Ok(pose.r)
}

/// Checks that every entry of `v` is finite.
pub(crate) fn finite(v: &Vector3<f64>, what: &'static str) -> Result<(), ReferenceError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ReferenceError::NonFinite(what))
    }
}
