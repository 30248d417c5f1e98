//! A point-to-point reference: the ScLERP screw path with a minimum-jerk time law.

use dq::DualQuaternion;

use super::{Reference, ReferenceError, ReferenceSample, unit_pose};

/// The minimum-jerk time law `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` and its first two derivatives with
/// respect to `τ`, `(s, ds/dτ, d²s/dτ²)`, for `τ` clamped to `[0, 1]`: `s` rises from 0 to 1
/// with zero first and second derivatives at both ends, and is constant outside.
#[inline]
pub fn minimum_jerk(tau: f64) -> (f64, f64, f64) {
    if tau <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if tau >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let t2 = tau * tau;
    let s = t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
    let ds = 30.0 * t2 * (1.0 + tau * (-2.0 + tau));
    let dds = 60.0 * tau * (1.0 + tau * (-3.0 + 2.0 * tau));
    (s, ds, dds)
}

/// A move from pose `q0` to pose `q1` over `duration` `T` along the screw of ScLERP,
/// `q(t) = q0 (q0* q1)^{s(t)} = q0 exp(s ξ)`, `ξ = log(q0* q1)`, with `s(t)` the
/// [`minimum_jerk`] law of `τ = t/T`: `q0` for `t ≤ 0`, `q1` (or `−q1`, the same pose, when
/// `q0* q1` has a negative real scalar part and the shorter way is taken, as
/// [`DualQuaternion::sclerp`] does) for `t ≥ T`.
///
/// Derivatives: `q̇ = q0 exp(sξ) ṡ ξ = ṡ q ξ`, and (2.28) `q̇ = ½ ω^I q` gives
/// `ω^I = 2 ṡ q ξ q* = 2 ṡ q0 exp(sξ) ξ exp(−sξ) q0* = ṡ Ξ` with the constant
/// `Ξ = 2 q0 ξ q0*`, because `ξ` commutes with `exp(sξ)` and `exp(sξ)* = exp(−sξ)` (`ξ* = −ξ`).
/// The screw axis is fixed in the inertial frame, so `ω̇^I = s̈ Ξ`: no `ṡ²` term.
/// Here `ṡ = s'(τ)/T`, `s̈ = s''(τ)/T²`; both vanish at `t = 0` and `t = T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointToPoint {
    q0: DualQuaternion,
    q1: DualQuaternion,
    duration: f64,
    /// `ξ = log(q0* q1)`, the shorter way.
    screw: DualQuaternion,
    /// `Ξ = 2 q0 ξ q0*`: `ω^I = ṡ Ξ`.
    screw_inertial: DualQuaternion,
}

impl PointToPoint {
    /// The move from `q0` (at `t ≤ 0`) to `q1` (at `t ≥ duration`) \[s\]. Both poses must be unit
    /// within [`POSE_TOLERANCE`](super::POSE_TOLERANCE) (they are projected onto the unit set);
    /// the duration must be positive and finite. A relative rotation of nearly 2π (`q0* q1`
    /// with real scalar part near 0) makes the screw ill-conditioned, as `log` is there.
    pub fn new(
        q0: DualQuaternion,
        q1: DualQuaternion,
        duration: f64,
    ) -> Result<Self, ReferenceError> {
        let q0 = unit_pose(&q0, "start pose")?;
        let q1 = unit_pose(&q1, "end pose")?;
        if !duration.is_finite() {
            return Err(ReferenceError::NonFinite("duration"));
        }
        if duration <= 0.0 {
            return Err(ReferenceError::NonPositiveDuration(duration));
        }
        let mut rel = q0.conj() * q1;
        if rel.r.w < 0.0 {
            rel = -rel;
        }
        let screw = rel.log();
        if !screw.to_vec8().iter().all(|x| x.is_finite()) {
            return Err(ReferenceError::NonFinite("screw log(q0* q1)"));
        }
        Ok(Self {
            q0,
            q1,
            duration,
            screw,
            screw_inertial: q0 * screw * q0.conj() * 2.0,
        })
    }

    /// The start pose `q0`.
    pub fn start(&self) -> DualQuaternion {
        self.q0
    }

    /// The end pose `q1`, as given (the path may end at `−q1`, see the type's docs).
    pub fn end(&self) -> DualQuaternion {
        self.q1
    }

    /// The duration `T` \[s\].
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The screw `ξ = log(q0* q1)` in q0's frame, taken the shorter way.
    pub fn screw(&self) -> DualQuaternion {
        self.screw
    }
}

impl Reference for PointToPoint {
    /// `q = q0 exp(s ξ)`, `ω^I = ṡ Ξ`, `ω̇^I = s̈ Ξ`, `Ξ = 2 q0 ξ q0*` (see the type's docs).
    fn sample(&self, t: f64) -> ReferenceSample {
        let inv_t = 1.0 / self.duration;
        let (s, ds, dds) = minimum_jerk(t * inv_t);
        ReferenceSample {
            pose: self.q0 * (self.screw * s).exp(),
            velocity: self.screw_inertial * (ds * inv_t),
            acceleration: self.screw_inertial * (dds * inv_t * inv_t),
        }
    }
}
