//! The dual inertia matrix (2.60) and the swap-absorbing operator `H(·)` (2.65)–(2.67).

use nalgebra::Matrix3;

use crate::Matrix8;

/// The dual inertia matrix (2.60) of a body of mass `m` and inertia `inertia` about its center
/// of mass: `diag(1, m I₃, 1, Ī)`, so that `M ⋆ (ω + ε v)^S = m v + ε Ī ω` is the dual momentum
/// (2.61). The two unit entries keep `M` invertible; they act only on scalar parts.
pub fn dual_inertia(m: f64, inertia: &Matrix3<f64>) -> Matrix8 {
    let mut out = Matrix8::zeros();
    out[(0, 0)] = 1.0;
    out[(4, 4)] = 1.0;
    for k in 1..4 {
        out[(k, k)] = m;
    }
    out.fixed_view_mut::<3, 3>(5, 5).copy_from(inertia);
    out
}

/// The operator `H(·)` of (2.65)–(2.66): for `M = [M₁, M₂]` with 8×4 blocks,
/// `H(M) = [M₂, M₁]`, so that `H(M) ⋆ a = M ⋆ a^S` for every dual quaternion `a`.
/// Applied to (2.60) it gives (2.67).
///
/// ```
/// # use dq::{h_operator, DualQuaternion, Matrix8};
/// let m = Matrix8::from_fn(|i, j| (i * 8 + j) as f64);
/// let a = DualQuaternion::from_vec8(&dq::Vector8::from_fn(|i, _| i as f64 - 3.5));
/// assert_eq!(h_operator(&m) * a.to_vec8(), m * a.swap().to_vec8());
/// ```
pub fn h_operator(m: &Matrix8) -> Matrix8 {
    let mut out = Matrix8::zeros();
    out.fixed_columns_mut::<4>(0)
        .copy_from(&m.fixed_columns::<4>(4));
    out.fixed_columns_mut::<4>(4)
        .copy_from(&m.fixed_columns::<4>(0));
    out
}
