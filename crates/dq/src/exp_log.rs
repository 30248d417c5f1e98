//! Exponential and logarithm of unit dual quaternions, and screw-linear interpolation (ScLERP).
//!
//! These are the algebra's own maps, `exp(ξ) = Σ ξⁿ/n!` on vector dual quaternions `ξ`, not the
//! decoupled `½(θ n + ε p)` some libraries call `log`. For a constant dual velocity in the
//! reference frame, `q(t) = exp(½ ω^X t) q(0)` solves the kinematics (2.28); a pure translation
//! `1 + ε ½ r` is `exp(ε ½ r)`.

use crate::math::{sin_cos, sinc};
use crate::{DualQuaternion, Quaternion};

impl DualQuaternion {
    /// Exponential of a vector dual quaternion `ξ = ξ_r + ε ξ_d` (scalar parts ignored): the unit
    /// dual quaternion `exp(ξ_r) + ε D exp(ξ_r)[ξ_d]`, where, with `φ = |ξ_r|`, `n = ξ_r/φ`,
    /// `D exp(ξ_r)[u] = (u·n)(−sin φ + n cos φ) + (sin φ/φ)(u − (u·n) n)` is the derivative of
    /// the quaternion exponential (`ε² = 0` truncates the series after its first-order term).
    ///
    /// ```
    /// # use dq::DualQuaternion;
    /// # use nalgebra::Vector3;
    /// let xi = DualQuaternion::pure(Vector3::new(0.1, -0.2, 0.3), Vector3::new(1.0, 2.0, 3.0));
    /// let q = xi.exp();
    /// assert!((q.log() - xi).norm() < 1e-14);
    /// ```
    pub fn exp(&self) -> Self {
        let (v, u) = (self.r.vector(), self.d.vector());
        let phi = v.norm();
        let cos_phi = sin_cos(phi).1;
        let sinc_phi = sinc(phi);
        // (u·n) n and (u·n) sin φ, written with v = φ n so that φ = 0 needs no special case.
        let u_par = v * (v.dot(&u) / sq_or_one(phi));
        let u_n_sin = v.dot(&u) * sinc_phi;
        let d_vec = u_par * cos_phi + (u - u_par) * sinc_phi;
        Self::new(
            self.r.exp(),
            Quaternion::new(-u_n_sin, d_vec.x, d_vec.y, d_vec.z),
        )
    }

    /// Logarithm of a unit dual quaternion: the vector dual quaternion `ξ` with `exp(ξ) = self`
    /// and `|ξ_r| ∈ [0, π]`; the inverse of [`Self::exp`], from inverting its first-order term.
    /// Near `|ξ_r| = π` (a rotation by 2π−, the far side of the double cover) the dual part is
    /// ill-conditioned, as the map is.
    pub fn log(&self) -> Self {
        let xi_r = self.r.log();
        let v = xi_r.vector();
        let phi = v.norm();
        let (sin_phi, cos_phi) = sin_cos(phi);
        let d = self.d;
        let d_vec = d.vector();
        if phi == 0.0 {
            return Self::new(xi_r, Quaternion::pure(d_vec));
        }
        let n = v / phi;
        // (2.25)'s constraint makes −d0 = (ξ_d·n) sin φ and d̄·n = (ξ_d·n) cos φ: combine both.
        let u_n = -d.w * sin_phi + d_vec.dot(&n) * cos_phi;
        let u_perp = (d_vec - n * d_vec.dot(&n)) / sinc(phi);
        Self::new(xi_r, Quaternion::pure(n * u_n + u_perp))
    }

    /// `self^τ = exp(τ log self)` for a unit dual quaternion: the screw motion along the same
    /// axis, scaled in angle and pitch distance by `τ`.
    #[inline]
    pub fn powf(&self, tau: f64) -> Self {
        (self.log() * tau).exp()
    }

    /// Screw-linear interpolation `q(τ) = q0 (q0* q1)^τ` between the unit dual quaternions
    /// `self = q0` (τ = 0) and `q1` (τ = 1), along the shorter way: if `q0* q1` has a negative
    /// real scalar part, `−q1` (the same pose) is used, so τ = 1 gives `q1` or `−q1`.
    ///
    /// ```
    /// # use dq::{DualQuaternion, Quaternion};
    /// # use nalgebra::Vector3;
    /// let q0 = DualQuaternion::IDENTITY;
    /// let q1 = DualQuaternion::from_rotation_translation_reference(
    ///     Quaternion::from_axis_angle(Vector3::z(), 1.0), Vector3::new(1.0, 0.0, 0.0));
    /// let mid = q0.sclerp(&q1, 0.5);
    /// assert!(((mid * mid) - q1).norm() < 1e-14);
    /// ```
    pub fn sclerp(&self, q1: &Self, tau: f64) -> Self {
        let mut rel = self.conj() * *q1;
        if rel.r.w < 0.0 {
            rel = -rel;
        }
        *self * rel.powf(tau)
    }
}

/// `φ²`, or 1 where `φ = 0` (then the numerator it divides is 0 too).
#[inline]
fn sq_or_one(phi: f64) -> f64 {
    if phi == 0.0 { 1.0 } else { phi * phi }
}
