//! Conversions to and from nalgebra's `UnitDualQuaternion`, `Isometry3`, `UnitQuaternion` and
//! homogeneous `Matrix4`.
//!
//! nalgebra stores a pose as `real + ε dual` with `dual = ½ t real`, `t` in the reference frame:
//! the form (3.83), so the components map one to one.

use nalgebra::{
    Isometry3, Matrix3, Matrix4, Translation3, Unit, UnitDualQuaternion, UnitQuaternion,
};

use crate::{DqError, DualQuaternion, Quaternion};

/// Tolerance on `RᵀR − I`, `det R − 1` and the bottom row when reading a homogeneous matrix.
pub const RIGID_TOLERANCE: f64 = 1e-9;

impl From<nalgebra::Quaternion<f64>> for Quaternion {
    #[inline]
    fn from(q: nalgebra::Quaternion<f64>) -> Self {
        Self::new(q.w, q.i, q.j, q.k)
    }
}

impl From<Quaternion> for nalgebra::Quaternion<f64> {
    #[inline]
    fn from(q: Quaternion) -> Self {
        Self::new(q.w, q.x, q.y, q.z)
    }
}

impl From<UnitQuaternion<f64>> for Quaternion {
    #[inline]
    fn from(q: UnitQuaternion<f64>) -> Self {
        q.into_inner().into()
    }
}

impl From<Quaternion> for UnitQuaternion<f64> {
    /// Normalizes: the result is the nearest unit quaternion.
    #[inline]
    fn from(q: Quaternion) -> Self {
        Unit::new_unchecked(q.normalize().into())
    }
}

impl From<nalgebra::DualQuaternion<f64>> for DualQuaternion {
    #[inline]
    fn from(q: nalgebra::DualQuaternion<f64>) -> Self {
        Self::new(q.real.into(), q.dual.into())
    }
}

impl From<DualQuaternion> for nalgebra::DualQuaternion<f64> {
    #[inline]
    fn from(q: DualQuaternion) -> Self {
        Self::from_real_and_dual(q.r.into(), q.d.into())
    }
}

impl From<UnitDualQuaternion<f64>> for DualQuaternion {
    #[inline]
    fn from(q: UnitDualQuaternion<f64>) -> Self {
        q.into_inner().into()
    }
}

impl From<DualQuaternion> for UnitDualQuaternion<f64> {
    /// Projects onto the unit set first ([`DualQuaternion::normalize`]).
    #[inline]
    fn from(q: DualQuaternion) -> Self {
        Unit::new_unchecked(q.normalize().into())
    }
}

impl From<Isometry3<f64>> for DualQuaternion {
    /// The pose (3.83) of the isometry's rotation and translation.
    #[inline]
    fn from(iso: Isometry3<f64>) -> Self {
        Self::from_rotation_translation_reference(iso.rotation.into(), iso.translation.vector)
    }
}

impl From<DualQuaternion> for Isometry3<f64> {
    /// Rotation `q_r` (normalized) and translation `r^X` of (3.83).
    #[inline]
    fn from(q: DualQuaternion) -> Self {
        Isometry3::from_parts(Translation3::from(q.translation_reference()), q.r.into())
    }
}

impl DualQuaternion {
    /// The homogeneous transform `[[R, r^X], [0, 1]]` of the pose `self = q_{Y/X}`, mapping
    /// Y coordinates of a point to X coordinates.
    pub fn to_homogeneous(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.r.to_rotation_matrix());
        m.fixed_view_mut::<3, 1>(0, 3)
            .copy_from(&self.translation_reference());
        m
    }
}

impl TryFrom<&Matrix4<f64>> for DualQuaternion {
    type Error = DqError;

    /// The pose of a homogeneous transform; refused if it is not rigid within
    /// [`RIGID_TOLERANCE`].
    fn try_from(m: &Matrix4<f64>) -> Result<Self, DqError> {
        let rot: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
        let deviation = (rot.transpose() * rot - Matrix3::identity())
            .abs()
            .max()
            .max((rot.determinant() - 1.0).abs())
            .max(m[(3, 0)].abs())
            .max(m[(3, 1)].abs())
            .max(m[(3, 2)].abs())
            .max((m[(3, 3)] - 1.0).abs())
            .max(if m.iter().all(|x| x.is_finite()) {
                0.0
            } else {
                f64::INFINITY
            });
        if deviation > RIGID_TOLERANCE {
            return Err(DqError::NotRigid {
                deviation,
                tolerance: RIGID_TOLERANCE,
            });
        }
        let q = UnitQuaternion::from_matrix(&rot);
        let r_x = m.fixed_view::<3, 1>(0, 3).into_owned();
        Ok(Self::from_rotation_translation_reference(q.into(), r_x))
    }
}
