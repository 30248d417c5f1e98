//! Quaternions: the operations of Table 2.2 and the matrix operators (2.12), (2.14).

use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

use crate::math::{atan2, sin_cos, sinc, sqrt};

/// A quaternion `q = q0 + q1 i + q2 j + q3 k`, written `[q0, q̄]` in the thesis (Sec. 2.2.2).
///
/// Fields are stored scalar first, `w = q0`, then the vector part `q̄ = (x, y, z)`, which is also
/// the order of [`Quaternion::to_vector4`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
pub struct Quaternion {
    /// Scalar part `q0`.
    pub w: f64,
    /// First component of the vector part `q̄`.
    pub x: f64,
    /// Second component of the vector part `q̄`.
    pub y: f64,
    /// Third component of the vector part `q̄`.
    pub z: f64,
}

impl Quaternion {
    /// The null quaternion `0 = [0, 0̄]` (Sec. 2.2.3).
    pub const ZERO: Self = Self::new(0.0, 0.0, 0.0, 0.0);
    /// The identity `1 = [1, 0̄]`, the unit of the product (Sec. 2.2.2).
    pub const IDENTITY: Self = Self::new(1.0, 0.0, 0.0, 0.0);

    /// The quaternion `[w, (x, y, z)]`.
    #[inline]
    pub const fn new(w: f64, x: f64, y: f64, z: f64) -> Self {
        Self { w, x, y, z }
    }

    /// The vector quaternion `s = [0, s̄]` of the set `ℍᵛ` (Sec. 2.2.2, before (2.11)).
    ///
    /// ```
    /// # use dq::Quaternion;
    /// # use nalgebra::Vector3;
    /// let s = Quaternion::pure(Vector3::new(1.0, 2.0, 3.0));
    /// assert_eq!(s, Quaternion::new(0.0, 1.0, 2.0, 3.0));
    /// ```
    #[inline]
    pub fn pure(v: Vector3<f64>) -> Self {
        Self::new(0.0, v.x, v.y, v.z)
    }

    /// The rotation `q = [cos(θ/2), n̄ sin(θ/2)]` by `angle` about the unit `axis` (Sec. 2.2.2).
    ///
    /// ```
    /// # use dq::Quaternion;
    /// # use nalgebra::Vector3;
    /// let q = Quaternion::from_axis_angle(Vector3::z(), core::f64::consts::FRAC_PI_2);
    /// let v = q.to_reference(Quaternion::pure(Vector3::x())).vector();
    /// assert!((v - Vector3::y()).norm() < 1e-15);
    /// ```
    #[inline]
    pub fn from_axis_angle(axis: Vector3<f64>, angle: f64) -> Self {
        let (s, c) = sin_cos(0.5 * angle);
        Self::new(c, s * axis.x, s * axis.y, s * axis.z)
    }

    /// The vector part `q̄` as a 3-vector.
    #[inline]
    pub fn vector(&self) -> Vector3<f64> {
        Vector3::new(self.x, self.y, self.z)
    }

    /// The 4-vector `[q0, q1, q2, q3]`, scalar first (the layout the thesis's matrices assume).
    #[inline]
    pub fn to_vector4(&self) -> Vector4<f64> {
        Vector4::new(self.w, self.x, self.y, self.z)
    }

    /// The quaternion whose components, scalar first, are `v`; inverse of [`Self::to_vector4`].
    #[inline]
    pub fn from_vector4(v: &Vector4<f64>) -> Self {
        Self::new(v[0], v[1], v[2], v[3])
    }

    /// Conjugate `a* = (a0, −ā)` (Table 2.2).
    #[inline]
    pub fn conj(&self) -> Self {
        Self::new(self.w, -self.x, -self.y, -self.z)
    }

    /// Dot product `a · b = a0 b0 + ā · b̄`, the scalar part of Table 2.2's `(a·b, 0̄)`, which
    /// equals `½(a* b + b* a)`.
    #[inline]
    pub fn dot(&self, b: &Self) -> f64 {
        self.w * b.w + self.x * b.x + self.y * b.y + self.z * b.z
    }

    /// Cross product `a × b = (0, a0 b̄ + b0 ā + ā × b̄)` (Table 2.2), which equals
    /// `½(a b − b* a*)`.
    #[inline]
    pub fn cross(&self, b: &Self) -> Self {
        let (a_v, b_v) = (self.vector(), b.vector());
        let v = b_v * self.w + a_v * b.w + a_v.cross(&b_v);
        Self::new(0.0, v.x, v.y, v.z)
    }

    /// Squared norm `a · a` (Table 2.2).
    #[inline]
    pub fn norm_squared(&self) -> f64 {
        self.dot(self)
    }

    /// Norm `‖a‖ = √(a · a)` (Table 2.2).
    #[inline]
    pub fn norm(&self) -> f64 {
        sqrt(self.norm_squared())
    }

    /// `a / ‖a‖`, the nearest member of the unit set `ℍᵘ` (Sec. 2.2.2). A zero quaternion gives
    /// non-finite components.
    #[inline]
    pub fn normalize(&self) -> Self {
        *self * (1.0 / self.norm())
    }

    /// The operator `[s]×` of (2.12): `[s]× b = s × b̄` on the vector part, for `s ∈ ℍᵛ`.
    /// Only the vector part of `self` is used.
    pub fn cross_matrix(&self) -> Matrix4<f64> {
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(1, 1)
            .copy_from(&skew(&self.vector()));
        m
    }

    /// The left product operator `[[a]]_L` of (2.14): `a b = [[a]]_L b` (2.13).
    pub fn left_matrix(&self) -> Matrix4<f64> {
        let (w, x, y, z) = (self.w, self.x, self.y, self.z);
        Matrix4::new(
            w, -x, -y, -z, //
            x, w, -z, y, //
            y, z, w, -x, //
            z, -y, x, w,
        )
    }

    /// The right product operator `[[b]]_R` of (2.14): `a b = [[b]]_R a` (2.13).
    pub fn right_matrix(&self) -> Matrix4<f64> {
        let (w, x, y, z) = (self.w, self.x, self.y, self.z);
        Matrix4::new(
            w, -x, -y, -z, //
            x, w, z, -y, //
            y, -z, w, x, //
            z, y, -x, w,
        )
    }

    /// Change of frame of a vector quaternion, (2.11): for `self = q_{Y/X}`, maps `s^X` to
    /// `s^Y = q_{Y/X}* s^X q_{Y/X}`.
    #[inline]
    pub fn to_local(&self, s_x: Self) -> Self {
        self.conj() * s_x * *self
    }

    /// Inverse change of frame, (2.11): for `self = q_{Y/X}`, maps `s^Y` to
    /// `s^X = q_{Y/X} s^Y q_{Y/X}*`.
    #[inline]
    pub fn to_reference(&self, s_y: Self) -> Self {
        *self * s_y * self.conj()
    }

    /// Attitude kinematics (2.15): `q̇_{Y/X} = ½ q_{Y/X} ω^Y_{Y/X}`, with `w_y = ω^Y_{Y/X}`.
    #[inline]
    pub fn derivative_local(&self, w_y: Self) -> Self {
        *self * w_y * 0.5
    }

    /// Attitude kinematics (2.15): `q̇_{Y/X} = ½ ω^X_{Y/X} q_{Y/X}`, with `w_x = ω^X_{Y/X}`.
    #[inline]
    pub fn derivative_reference(&self, w_x: Self) -> Self {
        w_x * *self * 0.5
    }

    /// The rotation matrix `R` with `R s̄^Y = s̄^X` for `self = q_{Y/X}` unit, i.e. the matrix of
    /// [`Self::to_reference`] on vector quaternions (2.11).
    pub fn to_rotation_matrix(&self) -> Matrix3<f64> {
        let (w, x, y, z) = (self.w, self.x, self.y, self.z);
        Matrix3::new(
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        )
    }

    /// Exponential of a vector quaternion `v = [0, φ n̄]`: `exp(v) = [cos φ, n̄ sin φ]`, a unit
    /// quaternion (the rotation by `2φ` about `n̄`, Sec. 2.2.2). The scalar part of `self` is
    /// ignored.
    #[inline]
    pub fn exp(&self) -> Self {
        let v = self.vector();
        let phi = v.norm();
        let c = sin_cos(phi).1;
        let v = v * sinc(phi);
        Self::new(c, v.x, v.y, v.z)
    }

    /// Logarithm of a unit quaternion `q = [cos φ, n̄ sin φ]`: the vector quaternion
    /// `[0, φ n̄]` with `φ ∈ [0, π]`, so that `exp(log q) = q`. Inverse of [`Self::exp`].
    /// For `q = −1`, where every axis fits, the axis is x.
    #[inline]
    pub fn log(&self) -> Self {
        let v = self.vector();
        let sin_phi = v.norm();
        if sin_phi == 0.0 {
            let phi = if self.w < 0.0 {
                core::f64::consts::PI
            } else {
                0.0
            };
            return Self::new(0.0, phi, 0.0, 0.0);
        }
        let v = v * (atan2(sin_phi, self.w) / sin_phi);
        Self::new(0.0, v.x, v.y, v.z)
    }
}

/// The skew-symmetric matrix `[s̄]×` of (2.12): `[s̄]× b̄ = s̄ × b̄`.
#[inline]
pub fn skew(s: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -s.z, s.y, s.z, 0.0, -s.x, -s.y, s.x, 0.0)
}

/// Hamilton product `a b = (a0 b0 − ā·b̄, a0 b̄ + b0 ā + ā × b̄)` (Table 2.2).
impl Mul for Quaternion {
    type Output = Self;
    #[inline]
    fn mul(self, b: Self) -> Self {
        let a = self;
        Self::new(
            a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
        )
    }
}

/// Addition `a + b = (a0 + b0, ā + b̄)` (Table 2.2).
impl Add for Quaternion {
    type Output = Self;
    #[inline]
    fn add(self, b: Self) -> Self {
        Self::new(self.w + b.w, self.x + b.x, self.y + b.y, self.z + b.z)
    }
}

/// Subtraction, the addition of Table 2.2 with `−b`.
impl Sub for Quaternion {
    type Output = Self;
    #[inline]
    fn sub(self, b: Self) -> Self {
        Self::new(self.w - b.w, self.x - b.x, self.y - b.y, self.z - b.z)
    }
}

/// Negation `−a = (−a0, −ā)`; `q` and `−q` are the same rotation.
impl Neg for Quaternion {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.w, -self.x, -self.y, -self.z)
    }
}

/// Multiplication by a scalar `λ a = (λ a0, λ ā)` (Table 2.2).
impl Mul<f64> for Quaternion {
    type Output = Self;
    #[inline]
    fn mul(self, s: f64) -> Self {
        Self::new(self.w * s, self.x * s, self.y * s, self.z * s)
    }
}

/// Multiplication by a scalar `λ a` (Table 2.2), scalar on the left.
impl Mul<Quaternion> for f64 {
    type Output = Quaternion;
    #[inline]
    fn mul(self, q: Quaternion) -> Quaternion {
        q * self
    }
}

/// Division by a scalar, `a / λ = (1/λ) a` (Table 2.2).
impl Div<f64> for Quaternion {
    type Output = Self;
    #[inline]
    fn div(self, s: f64) -> Self {
        self * (1.0 / s)
    }
}

impl AddAssign for Quaternion {
    #[inline]
    fn add_assign(&mut self, b: Self) {
        *self = *self + b;
    }
}

impl SubAssign for Quaternion {
    #[inline]
    fn sub_assign(&mut self, b: Self) {
        *self = *self - b;
    }
}

impl MulAssign<f64> for Quaternion {
    #[inline]
    fn mul_assign(&mut self, s: f64) {
        *self = *self * s;
    }
}
