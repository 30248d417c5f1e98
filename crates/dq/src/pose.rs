//! Unit dual quaternions as poses, and dual vectors between frames: (2.25)–(2.28), (2.46), (3.83).

use nalgebra::Vector3;

use crate::{DualQuaternion, Quaternion};

impl DualQuaternion {
    /// The pose (2.25) `q_{Y/X} = q + ε ½ q r^Y` from the attitude `q = q_{Y/X}` and the position
    /// `r^Y_{Y/X}` of Y's origin relative to X's origin, in Y coordinates.
    ///
    /// ```
    /// # use dq::{DualQuaternion, Quaternion};
    /// # use nalgebra::Vector3;
    /// let q = Quaternion::from_axis_angle(Vector3::z(), 0.3);
    /// let r_y = Vector3::new(1.0, -2.0, 0.5);
    /// let pose = DualQuaternion::from_rotation_translation_local(q, r_y);
    /// assert!((pose.translation_local() - r_y).norm() < 1e-15);
    /// ```
    #[inline]
    pub fn from_rotation_translation_local(q: Quaternion, r_y: Vector3<f64>) -> Self {
        Self::new(q, q * Quaternion::pure(r_y) * 0.5)
    }

    /// The pose (3.83) `q_{Y/X} = q + ε ½ r^X q` from the attitude `q = q_{Y/X}` and the position
    /// `r^X_{Y/X}` of Y's origin relative to X's origin, in X coordinates. The same pose as
    /// (2.25) when `r^X = q r^Y q*`.
    #[inline]
    pub fn from_rotation_translation_reference(q: Quaternion, r_x: Vector3<f64>) -> Self {
        Self::new(q, Quaternion::pure(r_x) * q * 0.5)
    }

    /// The attitude `q_{Y/X}`: the real part of the pose.
    #[inline]
    pub fn rotation(&self) -> Quaternion {
        self.r
    }

    /// Position recovery (2.46): `r^Y_{Y/X} = 2 q_{Y/X}* q_{Y/X,d}`, in Y coordinates.
    #[inline]
    pub fn translation_local(&self) -> Vector3<f64> {
        (self.r.conj() * self.d * 2.0).vector()
    }

    /// Position recovery in the form of (3.83): `r^X_{Y/X} = 2 q_{Y/X,d} q_{Y/X}*`, in X
    /// coordinates.
    #[inline]
    pub fn translation_reference(&self) -> Vector3<f64> {
        (self.d * self.r.conj() * 2.0).vector()
    }

    /// Change of frame of a dual vector (2.27), also the wrench frame change (2.32): for the
    /// pose `self = q_{Y/X}`, maps `a^X` to `a^Y = q_{Y/X}* a^X q_{Y/X}`. On a wrench about X's
    /// origin this yields the wrench about Y's origin, in Y coordinates.
    #[inline]
    pub fn to_local(&self, a_x: Self) -> Self {
        self.conj() * a_x * *self
    }

    /// Inverse change of frame of a dual vector (2.27): for `self = q_{Y/X}`, maps `a^Y` to
    /// `a^X = q_{Y/X} a^Y q_{Y/X}*`.
    #[inline]
    pub fn to_reference(&self, a_y: Self) -> Self {
        *self * a_y * self.conj()
    }

    /// Pose kinematics (2.28): `q̇_{Y/X} = ½ q_{Y/X} ω^Y_{Y/X}`, with the dual velocity in Y
    /// coordinates `ω^Y = ω^Y + ε v^Y`, `v^Y` the velocity of Y's origin (`docs/design.md`).
    #[inline]
    pub fn derivative_local(&self, w_y: Self) -> Self {
        *self * w_y * 0.5
    }

    /// Pose kinematics (2.28): `q̇_{Y/X} = ½ ω^X_{Y/X} q_{Y/X}`, with the dual velocity in X
    /// coordinates `ω^X = ω^X + ε (v^X + r^X × ω^X)` as (3.83) writes it.
    #[inline]
    pub fn derivative_reference(&self, w_x: Self) -> Self {
        w_x * *self * 0.5
    }

    /// The point `p^X = R p^Y + r^X_{Y/X}` for the pose `self = q_{Y/X}` and a point `p^Y`
    /// given in Y coordinates: the rotation (2.11) written with cross products,
    /// `p + 2w (q̄ × p) + 2 q̄ × (q̄ × p)`, plus the position `2 vec(q_d q_r*)` of (3.83).
    #[inline]
    pub fn transform_point(&self, p_y: &Vector3<f64>) -> Vector3<f64> {
        let (r, d) = (self.r, self.d);
        let (px, py, pz) = (p_y.x, p_y.y, p_y.z);
        // t = 2 q̄ × p
        let tx = 2.0 * (r.y * pz - r.z * py);
        let ty = 2.0 * (r.z * px - r.x * pz);
        let tz = 2.0 * (r.x * py - r.y * px);
        // 2 vec(q_d q_r*) = 2 (w d̄ − d0 q̄ − d̄ × q̄)
        let sx = 2.0 * (r.w * d.x - d.w * r.x - (d.y * r.z - d.z * r.y));
        let sy = 2.0 * (r.w * d.y - d.w * r.y - (d.z * r.x - d.x * r.z));
        let sz = 2.0 * (r.w * d.z - d.w * r.z - (d.x * r.y - d.y * r.x));
        Vector3::new(
            px + r.w * tx + (r.y * tz - r.z * ty) + sx,
            py + r.w * ty + (r.z * tx - r.x * tz) + sy,
            pz + r.w * tz + (r.x * ty - r.y * tx) + sz,
        )
    }

    /// Projection onto the unit set (the two constraints under (2.25)): division by the dual
    /// norm `|q_r| + ε (q_r·q_d)/|q_r|`, which gives `q_r·q_r = 1` and `q_r·q_d = 0` and leaves
    /// a unit dual quaternion unchanged. A zero real part gives non-finite components.
    #[inline]
    pub fn normalize(&self) -> Self {
        let inv = 1.0 / self.r.norm();
        let r = self.r * inv;
        let d = self.d * inv;
        Self::new(r, d - r * r.dot(&d))
    }
}
