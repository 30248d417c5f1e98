//! The constrained Newton–Euler system (2.79) solved by eliminating the body–joint tree from
//! its leaves, kept as a reference for the articulated-body solver of
//! [`crate::forward_dynamics`]: it solves for the body accelerations and the reactions 𝒯
//! together, as the thesis's formulation does.
//!
//! The system (2.79) `[[𝒮₁₁, 𝒮₁₂], [𝒮₂₁, 0]] [𝒴̇; 𝒯] = [ℬ₁; ℬ₂]` couples each body only with
//! the joints that touch it. Seen as a graph of body and joint nodes it is the model's tree
//! itself, so Gaussian elimination ordered leaves first creates no fill-in (Baraff 1996,
//! "Linear-time dynamics using Lagrange multipliers"): each body's block, once its child joints
//! are eliminated, is folded into its parent joint, and each joint's into its parent body.
//! [`crate::dense`] solves the same system as the thesis's Algorithm 1 does, from the blocks
//! assembled here.

use dq::DualQuaternion;
use nalgebra::{DVector, Matrix3};

use crate::dynamics::{Terms, adjoint, check_inputs, tilde_index};
use crate::error::DynamicsError;
use crate::inverse6::invert6;
use crate::workspace::{Matrix6, Vector6};
use crate::{Input, Joint, Model, State, Workspace, forward_kinematics, joint_rates};

/// `H(M)` of (2.67) in tilde coordinates: `[ω̇; v̇] ↦ [m v̇; Ī ω̇]`.
pub(crate) fn h_block(mass: f64, inertia: &Matrix3<f64>) -> Matrix6 {
    let mut h = Matrix6::zeros();
    h.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(Matrix3::identity() * mass));
    h.fixed_view_mut::<3, 3>(3, 0).copy_from(inertia);
    h
}

/// The blocks of (2.79) that depend on a joint's constant `q_c = q_{o_{i+1}/i}` only:
/// `Ad(q_c)` and `Ad(q_c*)`, and the child-body blocks of 𝒮₁₂ (2.82) and 𝒮₂₁ (2.83), padded to
/// 6 reaction components.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ChildBlocks {
    /// `Ad(q_c)`: child-body axes to joint axes.
    pub(crate) ad: Matrix6,
    /// `Ad(q_c*)`: joint axes to child-body axes.
    pub(crate) ad_conj: Matrix6,
    /// (𝒮₁₂) on the child body.
    pub(crate) s12: Matrix6,
    /// (𝒮₂₁) on the child body.
    pub(crate) s21: Matrix6,
}

impl ChildBlocks {
    fn of(joint: &Joint) -> Self {
        let q_c = joint.pose_child_joint;
        let (ad, ad_conj) = (adjoint(&q_c), adjoint(&q_c.conj()));
        let (mut s12, mut s21) = (Matrix6::zeros(), Matrix6::zeros());
        for (k, &row) in joint.kind.reaction_rows().iter().enumerate() {
            s12.set_column(k, &(-ad_conj.column(tilde_index(row))));
        }
        for (k, &row) in joint.kind.constrained_rows().iter().enumerate() {
            s21.set_row(k, &ad.row(tilde_index(row)));
        }
        Self {
            ad,
            ad_conj,
            s12,
            s21,
        }
    }
}

/// The blocks of (2.79) and the buffers of their elimination, for one model.
#[derive(Clone, Debug)]
pub struct TreeWorkspace {
    /// Per body `H(M)` (2.80); per joint its [`ChildBlocks`].
    h: Vec<Matrix6>,
    pub(crate) child: Vec<ChildBlocks>,
    /// `𝒯`: the reduced reaction wrenches (2.57), (2.95).
    pub(crate) reactions: DVector<f64>,
    /// `ℬ₁` (2.85)–(2.86) per body (tilde), then the eliminated right-hand side.
    pub(crate) rhs_body: Vec<Vector6>,
    /// `ℬ₂` (2.87)–(2.88) per joint, padded to 6, then the eliminated right-hand side.
    pub(crate) rhs_joint: Vec<Vector6>,
    /// Per body: the diagonal block `H(M)` less its eliminated children, then its inverse.
    d_body: Vec<Matrix6>,
    /// Per joint: the (padded) diagonal block after eliminating its child, then its inverse.
    d_joint: Vec<Matrix6>,
    /// Per body (but the base): `(𝒮₂₁)_child D_b⁻¹`, folding the body into its parent joint.
    g_body: Vec<Matrix6>,
    /// Per joint: `(𝒮₁₂)_parent D_j⁻¹`, folding the joint into its parent body.
    g_joint: Vec<Matrix6>,
    /// Per joint: `Ad(q_{i/o_k})` and `Ad(q_{i/o_k}*)` of its pose, in tilde coordinates.
    ad_joint: Vec<Matrix6>,
    ad_joint_conj: Vec<Matrix6>,
    /// Per joint: `(𝒮₁₂)` block on its parent body (the child's are in [`ChildBlocks`]).
    pub(crate) s12_parent: Vec<Matrix6>,
    /// Per joint: `(𝒮₂₁)` block on its parent body.
    pub(crate) s21_parent: Vec<Matrix6>,
}

impl TreeWorkspace {
    /// The constant blocks of `model` and buffers sized for it.
    pub fn new(model: &Model) -> Self {
        let (n, j) = (model.n_bodies(), model.n_joints());
        Self {
            h: model
                .bodies()
                .iter()
                .map(|b| h_block(b.mass, &b.inertia))
                .collect(),
            child: model.joints().iter().map(ChildBlocks::of).collect(),
            reactions: DVector::zeros(model.n_reactions()),
            rhs_body: vec![Vector6::zeros(); n],
            rhs_joint: vec![Vector6::zeros(); j],
            d_body: vec![Matrix6::zeros(); n],
            d_joint: vec![Matrix6::zeros(); j],
            g_body: vec![Matrix6::zeros(); n],
            g_joint: vec![Matrix6::zeros(); j],
            ad_joint: vec![Matrix6::zeros(); j],
            ad_joint_conj: vec![Matrix6::zeros(); j],
            s12_parent: vec![Matrix6::zeros(); j],
            s21_parent: vec![Matrix6::zeros(); j],
        }
    }

    /// `𝒯`: the reduced reaction wrenches (2.57) of the last solve.
    pub fn reactions(&self) -> &DVector<f64> {
        &self.reactions
    }
}

/// Kinematics, velocities and the state-dependent matrix blocks of (2.79) in tilde
/// coordinates (the scalar rows of every 8-vector block are zero): per joint `Ad(q_j)`,
/// `Ad(q_j*)` of its pose `q_j = q_{i/o_k}(Γ)` and the parent-body blocks of 𝒮₁₂ (2.82) and
/// 𝒮₂₁ (2.83), padded to 6 reaction components.
pub(crate) fn assemble_matrices(
    model: &Model,
    ws: &mut Workspace,
    tree: &mut TreeWorkspace,
    state: &State,
) {
    forward_kinematics(model, ws, state);
    joint_rates(model, ws, state);
    for (j, joint) in model.joints().iter().enumerate() {
        let kind = joint.kind;
        let q_j = ws.pose_joint[j];
        let (ad_j, ad_j_conj) = (adjoint(&q_j), adjoint(&q_j.conj()));
        let mut s12_p = Matrix6::zeros();
        for (k, &row) in kind.reaction_rows().iter().enumerate() {
            s12_p.set_column(k, &ad_j.column(tilde_index(row)));
        }
        let mut s21_p = Matrix6::zeros();
        for (k, &row) in kind.constrained_rows().iter().enumerate() {
            s21_p.set_row(k, &(-ad_j_conj.row(tilde_index(row))));
        }
        tree.ad_joint[j] = ad_j;
        tree.ad_joint_conj[j] = ad_j_conj;
        tree.s12_parent[j] = s12_p;
        tree.s21_parent[j] = s21_p;
    }
}

/// The right-hand side of (2.79): ℬ₁ (2.85)–(2.86) per body and ℬ₂ (2.87)–(2.88) per joint
/// (padded to 6), with or without the velocity-product terms. Needs [`assemble_matrices`].
pub(crate) fn assemble_rhs(
    model: &Model,
    ws: &Workspace,
    tree: &mut TreeWorkspace,
    state: &State,
    input: &Input,
    terms: Terms,
) {
    let full = terms == Terms::DriftAndInput;
    for i in 0..model.n_bodies() {
        let mut b1 = input.body_wrenches[i];
        if full {
            // −ω × (M ⋆ ω^S), with M ⋆ ω^S = m v + ε Ī ω.
            let (w, body) = (state.y(i), &model.bodies()[i]);
            let h = DualQuaternion::pure(w.d.vector() * body.mass, body.inertia * w.r.vector());
            b1 -= w.cross(&h);
        }
        if i == 0 {
            b1 += input.base_wrench;
        }
        tree.rhs_body[i] = b1.to_vec6();
    }
    let actuation = input.joint_actuation.as_slice();
    for (j, joint) in model.joints().iter().enumerate() {
        let kind = joint.kind;
        let mut b2 = Vector6::zeros();
        if full {
            let accel_term = ws.w_parent[j].cross(&ws.w_joint[j]).to_vec8();
            for (k, &row) in kind.constrained_rows().iter().enumerate() {
                b2[k] = accel_term[row];
            }
        }
        tree.rhs_joint[j] = b2;
        // (2.86): the actuation, a wrench in joint axes, acts on the child (in its axes,
        // q_c* w q_c) and, reversed, on the parent (q_j w q_j*): one adjoint column per
        // actuated component.
        for (k, &row) in kind.actuation_rows().iter().enumerate() {
            let a = actuation[joint.gamma_offset + k];
            if a != 0.0 {
                let col = tilde_index(row);
                let (to_parent, to_child) = (
                    tree.ad_joint[j].column(col) * a,
                    tree.child[j].ad_conj.column(col) * a,
                );
                tree.rhs_body[joint.parent] -= to_parent;
                tree.rhs_body[joint.child] += to_child;
            }
        }
    }
}

/// Forward dynamics by elimination of (2.79) on the tree: `𝒴̇`, `Γ̇` and `Γ̈` written to the
/// same places of `ws` as [`crate::forward_dynamics`] writes them, the reactions `𝒯` to
/// [`TreeWorkspace::reactions`]. Linear in the number of bodies, with two 6 × 6 inversions per
/// joint; nothing is allocated.
pub fn forward_dynamics_tree(
    model: &Model,
    ws: &mut Workspace,
    tree: &mut TreeWorkspace,
    state: &State,
    input: &Input,
) -> Result<(), DynamicsError> {
    check_inputs(model, state, input)?;
    assemble_matrices(model, ws, tree, state);
    for i in 0..model.n_bodies() {
        tree.d_body[i] = tree.h[i];
    }
    // Bodies are in depth-first order, so every descendant of body b has a larger index and is
    // folded into b before b is folded into its parent joint, and that joint into its parent.
    for b in (1..model.n_bodies()).rev() {
        let j = b - 1;
        let p = model.joints()[j].parent;
        let d_inv = invert6(&tree.d_body[b]).ok_or(DynamicsError::Singular)?;
        tree.d_body[b] = d_inv;
        let mut d_j = Matrix6::identity();
        for k in 0..model.joints()[j].kind.reactions() {
            d_j[(k, k)] = 0.0;
        }
        let child = &tree.child[j];
        tree.g_body[b] = child.s21 * d_inv;
        d_j -= tree.g_body[b] * child.s12;
        let d_j_inv = invert6(&d_j).ok_or(DynamicsError::Singular)?;
        tree.d_joint[j] = d_j_inv;
        tree.g_joint[j] = tree.s12_parent[j] * d_j_inv;
        let fold = tree.g_joint[j] * tree.s21_parent[j];
        tree.d_body[p] -= fold;
    }
    tree.d_body[0] = invert6(&tree.d_body[0]).ok_or(DynamicsError::Singular)?;

    assemble_rhs(model, ws, tree, state, input, Terms::DriftAndInput);
    for b in (1..model.n_bodies()).rev() {
        let j = b - 1;
        let p = model.joints()[j].parent;
        let update = tree.g_body[b] * tree.rhs_body[b];
        tree.rhs_joint[j] -= update;
        let update = tree.g_joint[j] * tree.rhs_joint[j];
        tree.rhs_body[p] -= update;
    }
    tree.rhs_body[0] = tree.d_body[0] * tree.rhs_body[0];
    // Back-substitute from the root outward.
    for b in 1..model.n_bodies() {
        let j = b - 1;
        let joint = &model.joints()[j];
        let t = tree.d_joint[j]
            * (tree.rhs_joint[j] - tree.s21_parent[j] * tree.rhs_body[joint.parent]);
        tree.rhs_joint[j] = t;
        tree.rhs_body[b] = tree.d_body[b] * (tree.rhs_body[b] - tree.child[j].s12 * t);
    }
    for b in 0..model.n_bodies() {
        ws.y_dot[b] = DualQuaternion::from_vec6(&tree.rhs_body[b]);
    }
    for (j, joint) in model.joints().iter().enumerate() {
        let r = joint.kind.reactions();
        tree.reactions.as_mut_slice()[joint.reaction_offset..joint.reaction_offset + r]
            .copy_from_slice(&tree.rhs_joint[j].as_slice()[..r]);
    }
    joint_accelerations(model, ws, tree, state);
    Ok(())
}

/// `Γ̈` from `𝒴̇`: the joint dual acceleration of (2.77),
/// `ω̇^i_{i/o_k} = q_{o_{i+1}/i} ω̇^{o_{i+1}} q* − q*_{i/o_k} ω̇^{o_k} q_{i/o_k} − ω^i_{o_k} × ω^i_{i/o_k}`
/// (the two frame changes as the adjoints `Ad(q_c)`, `Ad(q_j*)`), through the rate map of
/// (2.58), `Γ̈ = L ω̇^i + L̇ ω^i`.
pub(crate) fn joint_accelerations(
    model: &Model,
    ws: &mut Workspace,
    tree: &TreeWorkspace,
    state: &State,
) {
    let gamma = state.gamma();
    for (j, joint) in model.joints().iter().enumerate() {
        let range = joint.gamma_offset..joint.gamma_offset + joint.dof();
        let w_dot6 = tree.child[j].ad * ws.y_dot[joint.child].to_vec6()
            - tree.ad_joint_conj[j] * ws.y_dot[joint.parent].to_vec6();
        let w_dot = DualQuaternion::from_vec6(&w_dot6) - ws.w_parent[j].cross(&ws.w_joint[j]);
        let g = &gamma[range.clone()];
        let mut l_dot_w = [0.0; 3];
        let rates = &ws.gamma_dot.as_slice()[range.clone()];
        joint
            .kind
            .rates_derivative(g, rates, &ws.w_joint[j], &mut l_dot_w[..joint.dof()]);
        let out = &mut ws.gamma_ddot.as_mut_slice()[range];
        joint.kind.rates(g, &w_dot, out);
        for (o, extra) in out.iter_mut().zip(l_dot_w) {
            *o += extra;
        }
    }
}
