//! Dual wrenches `W = f + ε τ` (2.29) moved to another point (2.30).
//!
//! The change of frame (2.32) of a wrench is the dual-vector frame change
//! [`DualQuaternion::to_local`](crate::DualQuaternion::to_local).

use nalgebra::Vector3;

use crate::{DualQuaternion, Quaternion};

impl DualQuaternion {
    /// Transport theorem (2.30): the wrench `self = W^Z(O_p) = f + ε τ` applied at `O_p`, moved
    /// to the point `O_q`: `W^Z(O_q) = f + ε (τ + r_{p/q} × f)`, where `r_pq = r^Z_{p/q}` is the
    /// vector from `O_q` to `O_p`, in the same frame Z.
    ///
    /// ```
    /// # use dq::DualQuaternion;
    /// # use nalgebra::Vector3;
    /// let w = DualQuaternion::pure(Vector3::x(), Vector3::zeros()); // 1 N along x at O_p
    /// let moved = w.transport_wrench(&Vector3::y()); // O_p is 1 m along y from O_q
    /// assert_eq!(moved.d.vector(), Vector3::new(0.0, 0.0, -1.0));
    /// ```
    #[inline]
    pub fn transport_wrench(&self, r_pq: &Vector3<f64>) -> Self {
        let moment = Quaternion::pure(r_pq.cross(&self.r.vector()));
        Self::new(self.r, self.d + moment)
    }
}
