//! The circular reference of Sec. 5.4, (5.7)–(5.11), with the parameters of Table 5.12.

use crate::thesis;
use core::f64::consts::TAU;

use dq::Quaternion;
use nalgebra::Vector3;

use super::{Reference, ReferenceError, ReferenceSample, finite, unit_attitude};

/// A frame whose origin runs round a circle at a constant angular rate while its attitude stays
/// fixed: the end-effector reference of Sec. 5.4.
///
/// The thesis's circle (5.7) lies in the inertial XY plane, `r^I(t) = r̄_0 + r (cos ωt,
/// sin ωt, 0)`, with the constant attitude `q_{E/I} = [1, 0, 0, 0]`, so that `ω^I = ω̇^I = 0`
/// and, by (5.11), the dual velocity and acceleration are `ε v^I` and `ε v̇^I`. This type
/// generalizes the plane: `r^I(t) = c + ρ R(q_p) (cos ωt, sin ωt, 0)`, with `q_p` the attitude of
/// the circle's plane (its XY plane) and `ρ` the radius; at `t = 0` the origin is at
/// `c + ρ R(q_p) x̂`. A negative rate runs the circle clockwise about `R(q_p) ẑ`.
///
/// (5.10) prints `v̇_x = −rω² sin ωt`, `v̇_y = −rω² cos ωt`, with sine and cosine swapped: the
/// derivative of (5.9) is `(−rω² cos ωt, −rω² sin ωt, 0)`, which is what this type returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    center: Vector3<f64>,
    radius: f64,
    rate: f64,
    plane: Quaternion,
    attitude: Quaternion,
}

impl Circle {
    /// The circle of Sec. 5.4 with Table 5.12's parameters: center `r̄_0 = [0.5, 1, −0.08]` m,
    /// radius `r = 0.2` m, angular frequency `ω = 0.2` rad/s (period `2π/0.2 ≈ 31.4` s), in the
    /// inertial XY plane, counter-clockwise about Z, starting at `r̄_0 + (r, 0, 0)` at `t = 0`
    /// (5.7); attitude constant and equal to the inertial frame's, `q_{E/I} = 1` (5.8).
    ///
    /// Table 5.12 gives no phase and no direction beyond (5.7)'s `cos ωt`, `sin ωt`, and does
    /// not say whether `t` is the simulation time; this reads it as such.
    pub fn thesis() -> Self {
        Self {
            center: Vector3::from(thesis::CIRCLE_CENTER),
            radius: thesis::CIRCLE_RADIUS,
            rate: thesis::CIRCLE_RATE,
            plane: Quaternion::IDENTITY,
            attitude: Quaternion::IDENTITY,
        }
    }

    /// The thesis's circle with another centre `center` (inertial axes) \[m\]: Table 5.12's radius,
    /// rate, plane and attitude, as [`Self::thesis`]. Sec. 5.6's circle (Table 5.16) is
    /// `Circle::thesis_at(Vector3::new(2.0, 1.0, -0.08))`.
    pub fn thesis_at(center: Vector3<f64>) -> Result<Self, ReferenceError> {
        finite(&center, "circle center")?;
        Ok(Self {
            center,
            ..Self::thesis()
        })
    }

    /// The circle (5.7) generalized: center `center` (inertial axes) \[m\], radius `radius` \[m\],
    /// angular rate `rate` \[rad/s\], in the XY plane of a frame of attitude `plane` relative to
    /// I, with the constant attitude `attitude` of the reference frame (5.8). Both quaternions
    /// must be unit within [`POSE_TOLERANCE`](super::POSE_TOLERANCE); they are normalized.
    pub fn new(
        center: Vector3<f64>,
        radius: f64,
        rate: f64,
        plane: Quaternion,
        attitude: Quaternion,
    ) -> Result<Self, ReferenceError> {
        finite(&center, "circle center")?;
        if !radius.is_finite() {
            return Err(ReferenceError::NonFinite("circle radius"));
        }
        if radius < 0.0 {
            return Err(ReferenceError::NegativeRadius(radius));
        }
        if !rate.is_finite() {
            return Err(ReferenceError::NonFinite("circle rate"));
        }
        Ok(Self {
            center,
            radius,
            rate,
            plane: unit_attitude(&plane, "circle plane")?,
            attitude: unit_attitude(&attitude, "circle attitude")?,
        })
    }

    /// The plane attitude whose Z axis is along `normal` (any length but zero): the shortest
    /// rotation taking `ẑ` to `n̂` (about `x̂` by π for `n̂ = −ẑ`), for [`Self::new`]. None for a
    /// zero or non-finite `normal`.
    pub fn plane_normal_to(normal: Vector3<f64>) -> Option<Quaternion> {
        let n = normal
            .try_normalize(0.0)
            .filter(|n| n.iter().all(|x| x.is_finite()))?;
        let axis = Vector3::z().cross(&n);
        let angle = axis.norm().atan2(n.z);
        Some(match axis.try_normalize(1e-12) {
            Some(axis) => Quaternion::from_axis_angle(axis, angle),
            None if n.z < 0.0 => Quaternion::from_axis_angle(Vector3::x(), core::f64::consts::PI),
            None => Quaternion::IDENTITY,
        })
    }

    /// The center `r̄_0` \[m\], inertial axes (5.7).
    pub fn center(&self) -> Vector3<f64> {
        self.center
    }

    /// The radius `r` \[m\] (5.7).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The angular frequency `ω` \[rad/s\] (5.7).
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// The attitude of the circle's plane relative to I (its XY plane holds the circle).
    pub fn plane(&self) -> Quaternion {
        self.plane
    }

    /// The constant attitude `q_{E/I}` of the reference frame (5.8).
    pub fn attitude(&self) -> Quaternion {
        self.attitude
    }

    /// The unit normal `R(q_p) ẑ` of the circle's plane.
    pub fn normal(&self) -> Vector3<f64> {
        self.plane
            .to_reference(Quaternion::pure(Vector3::z()))
            .vector()
    }

    /// The period `2π/|ω|` \[s\]; infinite for a zero rate.
    pub fn period(&self) -> f64 {
        TAU / self.rate.abs()
    }
}

impl Reference for Circle {
    /// (5.7)–(5.11): position on the circle, `v` (5.9), `v̇` (the derivative of (5.9); see the
    /// type's docs on (5.10)), `ω = ω̇ = 0`, assembled as in (5.8) and (5.11).
    fn sample(&self, t: f64) -> ReferenceSample {
        let (w, rho) = (self.rate, self.radius);
        let (s, c) = (w * t).sin_cos();
        let in_plane = |v: Vector3<f64>| self.plane.to_reference(Quaternion::pure(v)).vector();
        let position = self.center + in_plane(Vector3::new(rho * c, rho * s, 0.0));
        let velocity = in_plane(Vector3::new(-rho * w * s, rho * w * c, 0.0));
        let acceleration = in_plane(Vector3::new(-rho * w * w * c, -rho * w * w * s, 0.0));
        ReferenceSample::from_motion(
            self.attitude,
            position,
            Vector3::zeros(),
            velocity,
            Vector3::zeros(),
            acceleration,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plane_normal_to_a_vector_turns_z_onto_it() {
        for n in [
            Vector3::new(0.0, 0.0, 2.0),
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.3, -0.4, 0.5),
        ] {
            let plane = Circle::plane_normal_to(n).unwrap();
            let circle =
                Circle::new(Vector3::zeros(), 0.2, 0.2, plane, Quaternion::IDENTITY).unwrap();
            assert!((circle.normal() - n.normalize()).norm() < 1e-15, "{n}");
        }
        assert_eq!(Circle::plane_normal_to(Vector3::zeros()), None);
        assert_eq!(
            Circle::plane_normal_to(Vector3::new(f64::NAN, 0.0, 1.0)),
            None
        );
    }
}
