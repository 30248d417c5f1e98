//! The thesis's Algorithm 1 (Sec. 2.4.3), kept as the reference solver: assemble 𝒮₁₁⁻¹
//! (2.69), (2.80), 𝒮₁₂ (2.81)–(2.82), 𝒮₂₁ (2.83)–(2.84), ℬ₁ and ℬ₂ as dense matrices, then solve
//! (2.95) `𝒯 = (𝒮₂₁ 𝒮₁₁⁻¹ 𝒮₁₂)⁻¹ (𝒮₂₁ 𝒮₁₁⁻¹ ℬ₁ − ℬ₂)`, `𝒴̇ = 𝒮₁₁⁻¹ (ℬ₁ − 𝒮₁₂ 𝒯)`.
//!
//! Its cost grows with the cube of the number of bodies; [`crate::tree`] solves the same system
//! in linear time, [`crate::forward_dynamics`] its accelerations, and the three are tested
//! against each other.

use dq::{DualQuaternion, Matrix8, dual_inertia};
use nalgebra::{DMatrix, DVector, Matrix3};

use crate::dynamics::{Terms, check_inputs};
use crate::error::DynamicsError;
use crate::tree::{TreeWorkspace, assemble_matrices, assemble_rhs, joint_accelerations};
use crate::{Input, Model, State, Workspace};
use dq::lu::{lu_factor, lu_solve};

/// Dense matrices of (2.79)–(2.95), allocated once per model.
#[derive(Clone, Debug)]
pub struct DenseWorkspace {
    /// The blocks of (2.79), assembled as the tree solver assembles them, and `𝒯`.
    tree: TreeWorkspace,
    s11_inv: DMatrix<f64>,
    s12: DMatrix<f64>,
    s21: DMatrix<f64>,
    /// `𝒮₁₁⁻¹ 𝒮₁₂`.
    s11_inv_s12: DMatrix<f64>,
    /// `𝒮₂₁ 𝒮₁₁⁻¹ 𝒮₁₂`, then its LU factors.
    k: DMatrix<f64>,
    pivots: Vec<usize>,
    b1: DVector<f64>,
    b2: DVector<f64>,
    s11_inv_b1: DVector<f64>,
}

impl DenseWorkspace {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let (n8, r) = (8 * model.n_bodies(), model.n_reactions());
        Self {
            tree: TreeWorkspace::new(model),
            s11_inv: DMatrix::zeros(n8, n8),
            s12: DMatrix::zeros(n8, r),
            s21: DMatrix::zeros(r, n8),
            s11_inv_s12: DMatrix::zeros(n8, r),
            k: DMatrix::zeros(r, r),
            pivots: vec![0; r],
            b1: DVector::zeros(n8),
            b2: DVector::zeros(r),
            s11_inv_b1: DVector::zeros(n8),
        }
    }

    /// `𝒯`: the reduced reaction wrenches (2.57) of the last solve.
    pub fn reactions(&self) -> &DVector<f64> {
        self.tree.reactions()
    }
}

/// Forward dynamics by Algorithm 1: the same `𝒴̇`, `Γ̇` and `Γ̈` as [`crate::forward_dynamics`],
/// written to the same places of `ws`, from dense matrices, and `𝒯` to
/// [`DenseWorkspace::reactions`]. Allocates nothing.
pub fn forward_dynamics_dense(
    model: &Model,
    ws: &mut Workspace,
    dense: &mut DenseWorkspace,
    state: &State,
    input: &Input,
) -> Result<(), DynamicsError> {
    check_inputs(model, state, input)?;
    let tree = &mut dense.tree;
    assemble_matrices(model, ws, tree, state);
    assemble_rhs(model, ws, tree, state, input, Terms::DriftAndInput);
    dense.s11_inv.fill(0.0);
    dense.s12.fill(0.0);
    dense.s21.fill(0.0);
    for (i, body) in model.bodies().iter().enumerate() {
        let inv = h_inverse(body.mass, &body.inertia).ok_or(DynamicsError::Singular)?;
        dense
            .s11_inv
            .fixed_view_mut::<8, 8>(8 * i, 8 * i)
            .copy_from(&inv);
        let b1 = DualQuaternion::from_vec6(&tree.rhs_body[i]).to_vec8();
        dense.b1.fixed_rows_mut::<8>(8 * i).copy_from(&b1);
    }
    for (j, joint) in model.joints().iter().enumerate() {
        let (r, o) = (joint.kind.reactions(), joint.reaction_offset);
        for k in 0..r {
            // The blocks come in tilde coordinates; the scalar rows 0 and 4 stay zero.
            for (t, row) in [1, 2, 3, 5, 6, 7].into_iter().enumerate() {
                dense.s12[(8 * joint.child + row, o + k)] = tree.child[j].s12[(t, k)];
                dense.s12[(8 * joint.parent + row, o + k)] = tree.s12_parent[j][(t, k)];
                dense.s21[(o + k, 8 * joint.child + row)] = tree.child[j].s21[(k, t)];
                dense.s21[(o + k, 8 * joint.parent + row)] = tree.s21_parent[j][(k, t)];
            }
            dense.b2[o + k] = tree.rhs_joint[j][k];
        }
    }
    mul_into(&mut dense.s11_inv_s12, &dense.s11_inv, &dense.s12);
    mul_into(&mut dense.k, &dense.s21, &dense.s11_inv_s12);
    dense.s11_inv_b1.gemv(1.0, &dense.s11_inv, &dense.b1, 0.0);
    // 𝒯 = K⁻¹ (𝒮₂₁ 𝒮₁₁⁻¹ ℬ₁ − ℬ₂)
    let reactions = &mut dense.tree.reactions;
    reactions.gemv(1.0, &dense.s21, &dense.s11_inv_b1, 0.0);
    *reactions -= &dense.b2;
    lu_factor(&mut dense.k, &mut dense.pivots).ok_or(DynamicsError::Singular)?;
    lu_solve(&dense.k, &dense.pivots, reactions);
    // 𝒴̇ = 𝒮₁₁⁻¹ ℬ₁ − 𝒮₁₁⁻¹ 𝒮₁₂ 𝒯
    dense
        .s11_inv_b1
        .gemv(-1.0, &dense.s11_inv_s12, &dense.tree.reactions, 1.0);
    for i in 0..model.n_bodies() {
        ws.y_dot[i] =
            DualQuaternion::from_vec8(&dense.s11_inv_b1.fixed_rows::<8>(8 * i).into_owned());
    }
    joint_accelerations(model, ws, &dense.tree, state);
    Ok(())
}

/// `H(M)⁻¹` of (2.69): since `H(M) a = M a^S`, `H(M)⁻¹ b = (M⁻¹ b)^S`, the inverse dual
/// inertia `diag(1, I₃/m, 1, Ī⁻¹)` with its two row blocks swapped.
fn h_inverse(mass: f64, inertia: &Matrix3<f64>) -> Option<Matrix8> {
    let m_inv = dual_inertia(1.0 / mass, &inertia.try_inverse()?);
    let mut out = Matrix8::zeros();
    out.fixed_rows_mut::<4>(0)
        .copy_from(&m_inv.fixed_rows::<4>(4));
    out.fixed_rows_mut::<4>(4)
        .copy_from(&m_inv.fixed_rows::<4>(0));
    Some(out)
}

/// `out = a b` by plain loops (nalgebra's `gemm` allocates packing buffers on every call).
fn mul_into(out: &mut DMatrix<f64>, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    out.fill(0.0);
    for c in 0..b.ncols() {
        for k in 0..a.ncols() {
            let b_kc = b[(k, c)];
            if b_kc != 0.0 {
                out.column_mut(c).axpy(b_kc, &a.column(k), 1.0);
            }
        }
    }
}
