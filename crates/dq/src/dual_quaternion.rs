//! Dual quaternions: the operations of Table 2.4 and the matrix operators (2.18), (2.20).

use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use nalgebra::{Matrix4, Vector3};

use crate::math::sqrt;
use crate::{Matrix8, Quaternion, Vector6, Vector8};

/// A dual quaternion `q = q_r + ε q_d` with `ε² = 0`, `ε ≠ 0` (2.17), real part `q_r` and dual
/// part `q_d` (Sec. 2.2.3).
///
/// As an 8-vector ([`Self::to_vec8`]) it is `[r0, r1, r2, r3, d0, d1, d2, d3]`: real part first,
/// scalar first, the layout the thesis's 8×8 operators assume.
///
/// Poses compose by the product (2.26), `q_{Z/X} = q_{Y/X} q_{Z/Y}`, and a unit dual
/// quaternion's inverse is its conjugate:
///
/// ```
/// use core::f64::consts::FRAC_PI_2;
/// use dq::{DualQuaternion, Quaternion};
/// use nalgebra::Vector3;
///
/// // Y is turned 90° about X's z axis and sits 1 m along X's x axis; Z sits 2 m along Y's y.
/// let q_y_x = DualQuaternion::from_rotation_translation_reference(
///     Quaternion::from_axis_angle(Vector3::z(), FRAC_PI_2),
///     Vector3::x(),
/// );
/// let q_z_y = DualQuaternion::from_rotation_translation_local(
///     Quaternion::IDENTITY,
///     Vector3::new(0.0, 2.0, 0.0),
/// );
/// let q_z_x = q_y_x * q_z_y;
///
/// // A point given in Z lands at the same place in X directly or through Y ...
/// let p_z = Vector3::new(0.3, -0.2, 0.5);
/// let through_y = q_y_x.transform_point(&q_z_y.transform_point(&p_z));
/// assert!((q_z_x.transform_point(&p_z) - through_y).norm() < 1e-14);
/// // ... Z's origin is 2 m along Y's y axis, which is X's −x: at (1 − 2, 0, 0) in X ...
/// assert!((q_z_x.translation_reference() - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-14);
/// // ... and q q* = 1 for a pose.
/// assert!((q_z_x * q_z_x.conj() - DualQuaternion::IDENTITY).norm() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
pub struct DualQuaternion {
    /// Real part `q_r`.
    pub r: Quaternion,
    /// Dual part `q_d`.
    pub d: Quaternion,
}

impl DualQuaternion {
    /// The null dual quaternion `0 = 0 + ε 0` (Sec. 2.2.3).
    pub const ZERO: Self = Self::new(Quaternion::ZERO, Quaternion::ZERO);
    /// The unit dual quaternion `1 = 1 + ε 0` (Sec. 2.2.3): the identity pose.
    pub const IDENTITY: Self = Self::new(Quaternion::IDENTITY, Quaternion::ZERO);

    /// The dual quaternion `r + ε d`.
    #[inline]
    pub const fn new(r: Quaternion, d: Quaternion) -> Self {
        Self { r, d }
    }

    /// Whether all eight entries are finite (no NaN, no ±∞).
    #[inline]
    pub fn is_finite(&self) -> bool {
        let (r, d) = (&self.r, &self.d);
        [r.w, r.x, r.y, r.z, d.w, d.x, d.y, d.z]
            .iter()
            .fold(true, |ok, x| ok & x.is_finite())
    }

    /// The vector dual quaternion `[0, r̄] + ε [0, d̄]` of the set `ℍ_dᵛ` (Sec. 2.2.3): a dual
    /// velocity `ω + ε v`, or a wrench `f + ε τ` (2.29).
    ///
    /// ```
    /// # use dq::DualQuaternion;
    /// # use nalgebra::Vector3;
    /// let w = DualQuaternion::pure(Vector3::new(1.0, 2.0, 3.0), Vector3::new(4.0, 5.0, 6.0));
    /// assert_eq!(w.to_vec6().as_slice(), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    /// ```
    #[inline]
    pub fn pure(real: Vector3<f64>, dual: Vector3<f64>) -> Self {
        Self::new(Quaternion::pure(real), Quaternion::pure(dual))
    }

    /// The 8-vector `[r0, r1, r2, r3, d0, d1, d2, d3]` (the layout of `docs/design.md`).
    #[inline]
    pub fn to_vec8(&self) -> Vector8 {
        let (r, d) = (self.r, self.d);
        Vector8::from([r.w, r.x, r.y, r.z, d.w, d.x, d.y, d.z])
    }

    /// The dual quaternion whose 8-vector is `v`; inverse of [`Self::to_vec8`].
    #[inline]
    pub fn from_vec8(v: &Vector8) -> Self {
        Self::new(
            Quaternion::new(v[0], v[1], v[2], v[3]),
            Quaternion::new(v[4], v[5], v[6], v[7]),
        )
    }

    /// The "tilde" 6-vector `[r1, r2, r3, d1, d2, d3]` of a vector dual quaternion: the 8-vector
    /// without its scalar rows 1 and 5 (the thesis's `E15`). Scalar parts are dropped.
    #[inline]
    pub fn to_vec6(&self) -> Vector6 {
        let (r, d) = (self.r, self.d);
        Vector6::from([r.x, r.y, r.z, d.x, d.y, d.z])
    }

    /// The vector dual quaternion whose tilde 6-vector is `v`; inverse of [`Self::to_vec6`]
    /// on `ℍ_dᵛ`.
    #[inline]
    pub fn from_vec6(v: &Vector6) -> Self {
        Self::new(
            Quaternion::new(0.0, v[0], v[1], v[2]),
            Quaternion::new(0.0, v[3], v[4], v[5]),
        )
    }

    /// Conjugate `a* = a_r* + ε a_d*` (Table 2.4).
    #[inline]
    pub fn conj(&self) -> Self {
        Self::new(self.r.conj(), self.d.conj())
    }

    /// Swap `a^S = a_d + ε a_r` (Table 2.4).
    #[inline]
    pub fn swap(&self) -> Self {
        Self::new(self.d, self.r)
    }

    /// Vector part `vec(a) = (0, ā_r) + ε (0, ā_d)` (Table 2.4).
    #[inline]
    pub fn vector(&self) -> Self {
        Self::pure(self.r.vector(), self.d.vector())
    }

    /// Dot product `a · b = (a_r · b_r) + ε (a_d · b_r + a_r · b_d)` (Table 2.4), a dual scalar
    /// returned as a dual quaternion with zero vector parts; it equals `½(a* b + b* a)`.
    #[inline]
    pub fn dot(&self, b: &Self) -> Self {
        Self::new(
            Quaternion::new(self.r.dot(&b.r), 0.0, 0.0, 0.0),
            Quaternion::new(self.d.dot(&b.r) + self.r.dot(&b.d), 0.0, 0.0, 0.0),
        )
    }

    /// Cross product `a × b = (a_r × b_r) + ε (a_d × b_r + a_r × b_d)` (Table 2.4), which equals
    /// `½(a b − b* a*)`.
    #[inline]
    pub fn cross(&self, b: &Self) -> Self {
        Self::new(self.r.cross(&b.r), self.d.cross(&b.r) + self.r.cross(&b.d))
    }

    /// Circle product `a ∘ b = a_r · b_r + a_d · b_d` (Table 2.4): the Euclidean inner product
    /// of the two 8-vectors.
    #[inline]
    pub fn circle(&self, b: &Self) -> f64 {
        self.r.dot(&b.r) + self.d.dot(&b.d)
    }

    /// Norm `‖a‖ = √(a ∘ a)` (Table 2.4).
    #[inline]
    pub fn norm(&self) -> f64 {
        sqrt(self.circle(self))
    }

    /// The operator `[s]×` of (2.18), `[[ [s_r]×, 0 ], [ [s_d]×, [s_r]× ]]`, for `s ∈ ℍ_dᵛ`:
    /// `[s]× b` is the 8-vector of `s × b` for `b ∈ ℍ_dᵛ`.
    pub fn cross_matrix(&self) -> Matrix8 {
        block_lower(&self.r.cross_matrix(), &self.d.cross_matrix())
    }

    /// The left product operator `[[a]]_L` of (2.20): `a b = [[a]]_L ⋆ b` (2.19).
    pub fn left_matrix(&self) -> Matrix8 {
        block_lower(&self.r.left_matrix(), &self.d.left_matrix())
    }

    /// The right product operator `[[b]]_R` of (2.20): `a b = [[b]]_R ⋆ a` (2.19).
    pub fn right_matrix(&self) -> Matrix8 {
        block_lower(&self.r.right_matrix(), &self.d.right_matrix())
    }
}

/// The block lower-triangular 8×8 matrix `[[diag, 0], [lower, diag]]` shared by (2.18), (2.20).
fn block_lower(diag: &Matrix4<f64>, lower: &Matrix4<f64>) -> Matrix8 {
    let mut m = Matrix8::zeros();
    m.fixed_view_mut::<4, 4>(0, 0).copy_from(diag);
    m.fixed_view_mut::<4, 4>(4, 0).copy_from(lower);
    m.fixed_view_mut::<4, 4>(4, 4).copy_from(diag);
    m
}

/// Product `a b = a_r b_r + ε (a_d b_r + a_r b_d)` (Table 2.4).
impl Mul for DualQuaternion {
    type Output = Self;
    #[inline]
    fn mul(self, b: Self) -> Self {
        Self::new(self.r * b.r, self.d * b.r + self.r * b.d)
    }
}

/// Addition `a + b = (a_r + b_r) + ε (a_d + b_d)` (Table 2.4).
impl Add for DualQuaternion {
    type Output = Self;
    #[inline]
    fn add(self, b: Self) -> Self {
        Self::new(self.r + b.r, self.d + b.d)
    }
}

/// Subtraction, the addition of Table 2.4 with `−b`.
impl Sub for DualQuaternion {
    type Output = Self;
    #[inline]
    fn sub(self, b: Self) -> Self {
        Self::new(self.r - b.r, self.d - b.d)
    }
}

/// Negation; `q` and `−q` are the same pose.
impl Neg for DualQuaternion {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.r, -self.d)
    }
}

/// Multiplication by a scalar `λ a = (λ a_r) + ε (λ a_d)` (Table 2.4).
impl Mul<f64> for DualQuaternion {
    type Output = Self;
    #[inline]
    fn mul(self, s: f64) -> Self {
        Self::new(self.r * s, self.d * s)
    }
}

/// Multiplication by a scalar `λ a` (Table 2.4), scalar on the left.
impl Mul<DualQuaternion> for f64 {
    type Output = DualQuaternion;
    #[inline]
    fn mul(self, q: DualQuaternion) -> DualQuaternion {
        q * self
    }
}

/// Division by a scalar, `a / λ = (1/λ) a` (Table 2.4).
impl Div<f64> for DualQuaternion {
    type Output = Self;
    #[inline]
    fn div(self, s: f64) -> Self {
        self * (1.0 / s)
    }
}

impl AddAssign for DualQuaternion {
    #[inline]
    fn add_assign(&mut self, b: Self) {
        *self = *self + b;
    }
}

impl SubAssign for DualQuaternion {
    #[inline]
    fn sub_assign(&mut self, b: Self) {
        *self = *self - b;
    }
}

impl MulAssign<f64> for DualQuaternion {
    #[inline]
    fn mul_assign(&mut self, s: f64) {
        *self = *self * s;
    }
}
