//! Dual-quaternion Newton–Euler dynamics (Sec. 2.4.2): the blocks of (2.79)–(2.88), solved by
//! eliminating the body–joint tree from its leaves (linear in the number of bodies), and the
//! joint accelerations that follow.
//!
//! The system (2.79) `[[𝒮₁₁, 𝒮₁₂], [𝒮₂₁, 0]] [𝒴̇; 𝒯] = [ℬ₁; ℬ₂]` couples each body only with
//! the joints that touch it. Seen as a graph of body and joint nodes it is the model's tree
//! itself, so Gaussian elimination ordered leaves first creates no fill-in (Baraff 1996,
//! "Linear-time dynamics using Lagrange multipliers"): each body's block, once its child joints
//! are eliminated, is folded into its parent joint, and each joint's into its parent body.
//! [`crate::dense`] solves the same system as the thesis's Algorithm 1 does, for reference.

use dq::DualQuaternion;
use nalgebra::Matrix3;

use crate::error::DynamicsError;
use crate::inverse6::invert6;
use crate::workspace::{Matrix6, Vector6};
use crate::{Input, Joint, Model, State, Workspace, forward_kinematics, joint_rates};

/// Position in the tilde 6-vector `[r1, r2, r3, d1, d2, d3]` of row `k` of an 8-vector (the
/// scalar rows 0 and 4 have none).
pub(crate) fn tilde_index(k: usize) -> usize {
    if k < 4 { k - 1 } else { k - 2 }
}

/// `Ad(q) = [[q]]_L [[q*]]_R`, the matrix of `x ↦ q x q*` (see (2.23)), restricted to vector dual
/// quaternions in tilde coordinates: `[[R, 0], [[t]× R, R]]` for `q = q_r + ε ½ t q_r`, `R` the
/// rotation of `q_r` — the frame change of dual velocities (2.27) and of wrenches (2.32).
pub(crate) fn adjoint(q: &DualQuaternion) -> Matrix6 {
    let rot = q.r.to_rotation_matrix();
    let t_rot = dq::skew(&q.translation_reference()) * rot;
    let mut ad = Matrix6::zeros();
    ad.fixed_view_mut::<3, 3>(0, 0).copy_from(&rot);
    ad.fixed_view_mut::<3, 3>(3, 3).copy_from(&rot);
    ad.fixed_view_mut::<3, 3>(3, 0).copy_from(&t_rot);
    ad
}

/// `H(M)` of (2.67) in tilde coordinates: `[ω̇; v̇] ↦ [m v̇; Ī ω̇]`.
pub(crate) fn h_block(mass: f64, inertia: &Matrix3<f64>) -> Matrix6 {
    let mut h = Matrix6::zeros();
    h.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(Matrix3::identity() * mass));
    h.fixed_view_mut::<3, 3>(3, 0).copy_from(inertia);
    h
}

/// Checks the lengths and finiteness of the state and inputs against the model.
pub(crate) fn check_inputs(
    model: &Model,
    state: &State,
    input: &Input,
) -> Result<(), DynamicsError> {
    let lengths = [
        ("state", state.x.len(), model.state_len()),
        ("joint actuation", input.joint_actuation.len(), model.dof()),
        ("body wrenches", input.body_wrenches.len(), model.n_bodies()),
    ];
    for (what, got, expected) in lengths {
        if got != expected {
            return Err(DynamicsError::Length {
                what,
                got,
                expected,
            });
        }
    }
    state.check_finite()?;
    let wrenches_finite = input
        .body_wrenches
        .iter()
        .chain(std::iter::once(&input.base_wrench))
        .all(|w| w.to_vec8().iter().all(|x| x.is_finite()));
    if !(wrenches_finite && input.joint_actuation.iter().all(|x| x.is_finite())) {
        return Err(DynamicsError::NonFinite { what: "input" });
    }
    Ok(())
}

/// Which terms of (2.79)'s right-hand side a solve includes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Terms {
    /// Everything: the velocity-product terms of ℬ₁ (2.86) and ℬ₂ (2.87) and every wrench of
    /// the input — `𝒴̇ = Φ(x) + Ψ(x) u` of (3.38).
    DriftAndInput,
    /// The wrenches of the input alone, without the velocity-product terms: linear in the
    /// input, so with an actuation-only input it is `Ψ(x) u` of (3.38)–(3.40), and one solve per
    /// unit input gives a column of Ψ.
    InputOnly,
}

/// The blocks of (2.79) that depend on a joint's constant `q_c = q_{o_{i+1}/i}` only, made
/// once per model: `Ad(q_c)` and `Ad(q_c*)`, and the child-body blocks of 𝒮₁₂ (2.82) and 𝒮₂₁
/// (2.83), padded to 6 reaction components.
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
    pub(crate) fn of(joint: &Joint) -> Self {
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

/// Kinematics, velocities and the state-dependent matrix blocks of (2.79) in tilde
/// coordinates (the scalar rows of every 8-vector block are zero): per joint `Ad(q_j)`,
/// `Ad(q_j*)` of its pose `q_j = q_{i/o_k}(Γ)` and the parent-body blocks of 𝒮₁₂ (2.82) and
/// 𝒮₂₁ (2.83), padded to 6 reaction components; per body `H(M)` (2.80). The child-body blocks
/// are the model's [`ChildBlocks`].
pub(crate) fn assemble_matrices(model: &Model, ws: &mut Workspace, state: &State) {
    forward_kinematics(model, ws, state);
    joint_rates(model, ws, state);
    for i in 0..model.n_bodies() {
        ws.d_body[i] = *model.h_block(i);
    }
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
        ws.ad_joint[j] = ad_j;
        ws.ad_joint_conj[j] = ad_j_conj;
        ws.s12_parent[j] = s12_p;
        ws.s21_parent[j] = s21_p;
    }
}

/// The right-hand side of (2.79): ℬ₁ (2.85)–(2.86) per body and ℬ₂ (2.87)–(2.88) per joint
/// (padded to 6), with or without the velocity-product terms. Needs [`assemble_matrices`].
pub(crate) fn assemble_rhs(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    input: &Input,
    response: Terms,
) {
    let full = response == Terms::DriftAndInput;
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
        ws.rhs_body[i] = b1.to_vec6();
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
        ws.rhs_joint[j] = b2;
        // (2.86): the actuation, a wrench in joint axes, acts on the child (in its axes,
        // q_c* w q_c) and, reversed, on the parent (q_j w q_j*): one adjoint column per
        // actuated component.
        let ad_c_conj = &model.child_blocks(j).ad_conj;
        for (k, &row) in kind.actuation_rows().iter().enumerate() {
            let a = actuation[joint.gamma_offset + k];
            if a != 0.0 {
                let col = tilde_index(row);
                ws.rhs_body[joint.parent] -= ws.ad_joint[j].column(col) * a;
                ws.rhs_body[joint.child] += ad_c_conj.column(col) * a;
            }
        }
    }
}

/// Forward dynamics: [`factorize`] then [`solve`] with [`Terms::DriftAndInput`]: the body dual
/// accelerations `𝒴̇` and reactions `𝒯` of (2.79), `Γ̇` (2.58) and `Γ̈`. Cost is linear in
/// the number of bodies; nothing is allocated. Results in [`Workspace::y_dot`],
/// [`Workspace::reactions`], [`Workspace::gamma_dot`], [`Workspace::gamma_ddot`].
///
/// With no external wrench, the momentum of the system stays constant: a torque on the joint
/// of [`Model`]'s example, from rest, turns the link one way and the base the other, and the
/// body accelerations balance.
///
/// ```
/// # use dq::Quaternion;
/// # use nalgebra::{Matrix3, Vector3};
/// # use smm_dynamics::{Body, JointSpec, JointType, ModelBuilder};
/// use smm_dynamics::{Input, State, Workspace, forward_dynamics};
///
/// # let body = |name: &str, mass: f64| Body {
/// #     name: name.into(),
/// #     mass,
/// #     inertia: Matrix3::identity() * mass * 0.1,
/// # };
/// # let model = ModelBuilder::new()
/// #     .body(body("base", 10.0))
/// #     .body(body("link", 1.0))
/// #     .joint(JointSpec {
/// #         name: "hinge".into(),
/// #         kind: JointType::Revolute,
/// #         parent: "base".into(),
/// #         child: "link".into(),
/// #         q_joint_parent: Quaternion::IDENTITY,
/// #         r_joint_parent: Vector3::new(0.5, 0.0, 0.0),
/// #         q_child_joint: Quaternion::IDENTITY,
/// #         r_child_joint: Vector3::new(0.5, 0.0, 0.0),
/// #     })
/// #     .build()?;
/// // The model of `Model`'s example: a 10 kg base, a 1 kg link whose centre of mass is 1 m
/// // along the base's x axis, the hinge about z halfway.
/// let mut ws = Workspace::new(&model);
/// let state = State::new(&model); // at rest, Γ = 0: every body's axes are the base's
/// let mut input = Input::zero(&model);
/// input.joint_actuation[0] = 2.0; // τ_z [N m]
/// forward_dynamics(&model, &mut ws, &state, &input)?;
///
/// assert!(ws.gamma_ddot()[0] > 0.0); // the joint turns the way it is pushed
/// let alpha = |i: usize| ws.y_dot(i).r.vector(); // angular accelerations
/// let accel = |i: usize| ws.y_dot(i).d.vector(); // accelerations of the centres of mass
/// assert!(alpha(0).z < 0.0 && alpha(1).z > 0.0);
/// // Linear momentum: Σ m_i a_i = 0.
/// let masses = [10.0, 1.0];
/// let p_dot = accel(0) * masses[0] + accel(1) * masses[1];
/// assert!(p_dot.norm() < 1e-12);
/// // Angular momentum (about any point, as Σ m_i a_i = 0): Σ (Ī_i α_i + c_i × m_i a_i) = 0,
/// // c_i the centres of mass.
/// let centres = [Vector3::zeros(), Vector3::x()];
/// let h_dot: Vector3<f64> = (0..2)
///     .map(|i| {
///         model.bodies()[i].inertia * alpha(i) + centres[i].cross(&(accel(i) * masses[i]))
///     })
///     .sum();
/// assert!(h_dot.norm() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn forward_dynamics(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    input: &Input,
) -> Result<(), DynamicsError> {
    check_inputs(model, state, input)?;
    factorize(model, ws, state)?;
    solve_checked(model, ws, state, input, Terms::DriftAndInput);
    Ok(())
}

/// Factorizes (2.79) at `state`: the kinematics, the matrix blocks, and their elimination
/// leaves first (see the module docs), which depends on the state only. Any number of
/// [`solve`]s for different inputs may follow, each linear in the number of bodies — one
/// factorization, several right-hand sides, as the feedback-linearization terms (3.39)–(3.40)
/// need.
pub fn factorize(model: &Model, ws: &mut Workspace, state: &State) -> Result<(), DynamicsError> {
    if state.x.len() != model.state_len() {
        return Err(DynamicsError::Length {
            what: "state",
            got: state.x.len(),
            expected: model.state_len(),
        });
    }
    assemble_matrices(model, ws, state);
    // Bodies are in depth-first order, so every descendant of body b has a larger index and is
    // folded into b before b is folded into its parent joint, and that joint into its parent.
    for b in (1..model.n_bodies()).rev() {
        let j = b - 1;
        let p = model.joints()[j].parent;
        let d_inv = invert6(&ws.d_body[b]).ok_or(DynamicsError::Singular)?;
        ws.d_body[b] = d_inv;
        let mut d_j = Matrix6::identity();
        for k in 0..model.joints()[j].kind.reactions() {
            d_j[(k, k)] = 0.0;
        }
        let child = model.child_blocks(j);
        ws.g_body[b] = child.s21 * d_inv;
        d_j -= ws.g_body[b] * child.s12;
        let d_j_inv = invert6(&d_j).ok_or(DynamicsError::Singular)?;
        ws.d_joint[j] = d_j_inv;
        ws.g_joint[j] = ws.s12_parent[j] * d_j_inv;
        ws.d_body[p] -= ws.g_joint[j] * ws.s21_parent[j];
    }
    ws.d_body[0] = invert6(&ws.d_body[0]).ok_or(DynamicsError::Singular)?;
    Ok(())
}

/// Solves (2.79) for `input` from the last [`factorize`] (which must have been at the same
/// `state`), including the terms `response` selects, then `Γ̈`. Results as
/// [`forward_dynamics`]'s.
pub fn solve(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    input: &Input,
    response: Terms,
) -> Result<(), DynamicsError> {
    check_inputs(model, state, input)?;
    solve_checked(model, ws, state, input, response);
    Ok(())
}

/// [`solve`] on inputs already checked against the model.
fn solve_checked(model: &Model, ws: &mut Workspace, state: &State, input: &Input, response: Terms) {
    assemble_rhs(model, ws, state, input, response);
    for b in (1..model.n_bodies()).rev() {
        let j = b - 1;
        let p = model.joints()[j].parent;
        let update = ws.g_body[b] * ws.rhs_body[b];
        ws.rhs_joint[j] -= update;
        let update = ws.g_joint[j] * ws.rhs_joint[j];
        ws.rhs_body[p] -= update;
    }
    ws.rhs_body[0] = ws.d_body[0] * ws.rhs_body[0];
    // Back-substitute from the root outward.
    for b in 1..model.n_bodies() {
        let j = b - 1;
        let joint = &model.joints()[j];
        let t = ws.d_joint[j] * (ws.rhs_joint[j] - ws.s21_parent[j] * ws.rhs_body[joint.parent]);
        ws.rhs_joint[j] = t;
        ws.rhs_body[b] = ws.d_body[b] * (ws.rhs_body[b] - model.child_blocks(j).s12 * t);
    }
    for b in 0..model.n_bodies() {
        ws.y_dot[b] = DualQuaternion::from_vec6(&ws.rhs_body[b]);
    }
    for (j, joint) in model.joints().iter().enumerate() {
        let r = joint.kind.reactions();
        ws.reactions.as_mut_slice()[joint.reaction_offset..joint.reaction_offset + r]
            .copy_from_slice(&ws.rhs_joint[j].as_slice()[..r]);
    }
    joint_accelerations(model, ws, state, response);
}

/// `Γ̈` from `𝒴̇`: the joint dual acceleration of (2.77),
/// `ω̇^i_{i/o_k} = q_{o_{i+1}/i} ω̇^{o_{i+1}} q* − q*_{i/o_k} ω̇^{o_k} q_{i/o_k} − ω^i_{o_k} × ω^i_{i/o_k}`
/// (the two frame changes as the adjoints `Ad(q_c)`, `Ad(q_j*)`), through the rate map of
/// (2.58), `Γ̈ = L ω̇^i + L̇ ω^i`.
pub(crate) fn joint_accelerations(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    response: Terms,
) {
    let full = response == Terms::DriftAndInput;
    let gamma = state.gamma();
    for (j, joint) in model.joints().iter().enumerate() {
        let range = joint.gamma_offset..joint.gamma_offset + joint.dof();
        let w_dot6 = model.child_blocks(j).ad * ws.y_dot[joint.child].to_vec6()
            - ws.ad_joint_conj[j] * ws.y_dot[joint.parent].to_vec6();
        let mut w_dot = DualQuaternion::from_vec6(&w_dot6);
        let g = &gamma[range.clone()];
        let mut l_dot_w = [0.0; 3];
        if full {
            w_dot -= ws.w_parent[j].cross(&ws.w_joint[j]);
            let rates = &ws.gamma_dot.as_slice()[range.clone()];
            joint
                .kind
                .rates_derivative(g, rates, &ws.w_joint[j], &mut l_dot_w[..joint.dof()]);
        }
        let out = &mut ws.gamma_ddot.as_mut_slice()[range];
        joint.kind.rates(g, &w_dot, out);
        for (o, extra) in out.iter_mut().zip(l_dot_w) {
            *o += extra;
        }
    }
}
