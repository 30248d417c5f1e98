//! Forward dynamics of the tree by Featherstone's articulated-body algorithm, in the
//! dual-quaternion 6-vector arithmetic of the thesis (Sec. 2.4.2): the same body accelerations
//! `𝒴̇` and joint accelerations `Γ̈` as the constrained Newton–Euler system (2.79), without
//! its reactions, which [`joint_reactions`] recovers from the accelerations by one backward
//! pass when they are wanted.
//!
//! Each body `b > 0` is handled in the frame `F_b` of its parent joint (its constant pose
//! `q_{o_{i+1}/i}` away from the centre-of-mass frame), the base in its own. There a joint's
//! motion subspace is made of unit tilde vectors, so a 1-DOF joint costs a scalar division and
//! a 3-DOF joint a 3 × 3 inverse; the base, free, is the root of the recursion. The dual
//! adjoint `Ad(q)` changes the frame of dual velocities (2.27) and of wrenches (2.32) alike, and
//! `a × b` of Table 2.4 is both the motion and the force cross product, so every step is the
//! textbook one (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, Table 7.1) written in
//! tilde coordinates, where the power of a wrench `[f; τ]` on a twist `[ω; v]` is
//! `f · v + τ · ω` ([`pair`]).

use dq::DualQuaternion;
use nalgebra::{DMatrix, Matrix3, SMatrix, Vector3};

use crate::coupling;
use crate::error::DynamicsError;
use crate::frame::{FrameChange, Offset};
use crate::inverse::check_len;
use crate::kinematics::joint_motions;
use crate::state::{all_finite, all_finite_dq};
use crate::tree::h_block;
use crate::workspace::{Matrix6, Vector6};
use crate::{Input, Joint, JointType, Model, State, Workspace, forward_kinematics, joint_rates};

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
    let wrenches_finite = all_finite_dq(&input.body_wrenches) && input.base_wrench.is_finite();
    if !(wrenches_finite && all_finite(input.joint_actuation.as_slice())) {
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

/// The tilde index a wrench component pairs with in the power `f · v + τ · ω`: `f_k` with `v_k`,
/// `τ_k` with `ω_k`, so index `k` with `k ± 3`.
#[inline]
pub(crate) fn pair(k: usize) -> usize {
    if k < 3 { k + 3 } else { k - 3 }
}

/// `a × b` of Table 2.4 on tilde 6-vectors, `[a_r × b_r; a_r × b_d + a_d × b_r]`: the cross
/// product of two dual velocities, or of a dual velocity and a wrench.
#[inline]
pub(crate) fn cross6(a: &Vector6, b: &Vector6) -> Vector6 {
    let (ar, ad) = (
        Vector3::new(a[0], a[1], a[2]),
        Vector3::new(a[3], a[4], a[5]),
    );
    let (br, bd) = (
        Vector3::new(b[0], b[1], b[2]),
        Vector3::new(b[3], b[4], b[5]),
    );
    let (r, d) = (ar.cross(&br), ar.cross(&bd) + ad.cross(&br));
    Vector6::new(r.x, r.y, r.z, d.x, d.y, d.z)
}

/// What the articulated-body recursion needs of one joint that depends on the model only,
/// made once when the model is built.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct JointConstants {
    /// The parent body's frame `F_p` seen from its centre-of-mass frame: `q_{o_k/i'}` of the
    /// parent's own joint `i'`, the identity when the parent is the base. The pose of this
    /// joint's frame in `F_p` is then `q_{o_k/i'} q_{i/o_k}(Γ)`.
    pub(crate) parent_frame: DualQuaternion,
    /// `Ad` of this joint's frame in `F_p` at zero coordinates, `q_{o_k/i'} q_{i/o_k}(0)`:
    /// turned about z (R) or moved along z (P), the frame change at any Γ.
    pub(crate) frame_at_zero: FrameChange,
    /// `Ad(q_c)` of the child's `q_c = q_{o_{i+1}/i}`: the child's centre-of-mass axes to
    /// `F_b` ([`Offset::up`]; `down` back).
    pub(crate) child: Offset,
    /// The child's `H(M)` (2.67) carried into `F_b`, `Ad(q_c) H Ad(q_c*)`.
    pub(crate) inertia: Matrix6,
    /// The tilde indices of the motion subspace in `F_b`, in the order of `Γ` (the rows that
    /// [`JointType::rates`] reads): ω_z for R, v_z for P, ω for S, `[ω_z, v_z]` for C, v for U.
    pub(crate) motion: [usize; 3],
    /// Per motion component, the index in the joint's reduced actuation (Table 2.11) of the
    /// component that does work on it (C lists `[f_z, τ_z]`, the reverse of `Γ`).
    pub(crate) force: [usize; 3],
    /// Degrees of freedom `d_i`.
    pub(crate) dof: usize,
}

impl JointConstants {
    /// The constants of `joints[j]`.
    pub(crate) fn of(joints: &[Joint], bodies: &[crate::Body], j: usize) -> Self {
        let joint = &joints[j];
        let q_c = joint.pose_child_joint;
        let (ad_child, ad_child_conj) = (adjoint(&q_c), adjoint(&q_c.conj()));
        let body = &bodies[joint.child];
        let inertia = ad_child * h_block(body.mass, &body.inertia) * ad_child_conj;
        let parent_frame = match joint.parent {
            0 => DualQuaternion::IDENTITY,
            p => joints[p - 1].pose_child_joint,
        };
        let motion_rows = motion_indices(joint.kind);
        let (mut motion, mut force) = ([0; 3], [0; 3]);
        for (r, &m) in motion_rows.iter().enumerate() {
            motion[r] = m;
            force[r] = joint
                .kind
                .actuation_rows()
                .iter()
                .position(|&row| tilde_index(row) == pair(m))
                .unwrap_or_default();
        }
        Self {
            parent_frame,
            frame_at_zero: FrameChange::of(&(parent_frame * joint.pose_joint_parent)),
            child: Offset::of(&q_c),
            inertia,
            motion,
            force,
            dof: joint.kind.dof(),
        }
    }
}

/// The tilde indices of a joint's motion subspace in its own frame, in the order of `Γ`.
fn motion_indices(kind: JointType) -> &'static [usize] {
    match kind {
        JointType::Revolute => &[2],
        JointType::Prismatic => &[5],
        JointType::Spherical => &[0, 1, 2],
        JointType::Cylindrical => &[2, 5],
        JointType::Cartesian => &[3, 4, 5],
    }
}

/// `D⁻¹` of a joint's `d × d` block `D = Sᵀ I^A S` (upper-left `d × d` of `d_mat`, the rest
/// zero), or `None` when it is singular or not finite.
fn invert_small(d_mat: &Matrix3<f64>, dof: usize) -> Option<Matrix3<f64>> {
    let inv = match dof {
        1 => {
            let mut inv = Matrix3::zeros();
            inv[(0, 0)] = 1.0 / d_mat[(0, 0)];
            inv
        }
        2 => {
            let (a, b, c, d) = (d_mat[(0, 0)], d_mat[(0, 1)], d_mat[(1, 0)], d_mat[(1, 1)]);
            let det = a * d - b * c;
            let mut inv = Matrix3::zeros();
            inv[(0, 0)] = d / det;
            inv[(0, 1)] = -b / det;
            inv[(1, 0)] = -c / det;
            inv[(1, 1)] = a / det;
            inv
        }
        _ => d_mat.try_inverse()?,
    };
    inv.iter().all(|x| x.is_finite()).then_some(inv)
}

/// Forward dynamics by the articulated-body algorithm: [`factorize`] then [`solve`] with
/// [`Terms::DriftAndInput`]: the body dual accelerations `𝒴̇` of (2.79), `Γ̇` (2.58) and `Γ̈`.
/// Cost is linear in the number of bodies; nothing is allocated. Results in
/// [`Workspace::y_dot`], [`Workspace::gamma_dot`], [`Workspace::gamma_ddot`]; the reactions
/// `𝒯`, when wanted, from [`joint_reactions`].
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
    forward_dynamics_with(model, ws, state, input, Poses::Inertial)
}

/// [`forward_dynamics`], with the inertial poses or without.
pub(crate) fn forward_dynamics_with(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    input: &Input,
    poses: Poses,
) -> Result<(), DynamicsError> {
    check_inputs(model, state, input)?;
    factorize_with(model, ws, state, poses)?;
    solve_checked(model, ws, state, input, Terms::DriftAndInput);
    Ok(())
}

/// Whether an evaluation of the dynamics also leaves the inertial poses of the bodies and joint
/// frames ([`forward_kinematics`]) in the workspace, or only what the recursions need.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Poses {
    /// [`Workspace::body_pose`] and [`Workspace::joint_frame_pose`] of the state evaluated.
    Inertial,
    /// Left as they were: two dual-quaternion products per joint fewer (an integrator's stage).
    Skipped,
}

/// The kinematics (`poses`) and joint rates of `state` ([`forward_kinematics`],
/// [`joint_rates`]), then per joint the frame changes between `F_p` and `F_b` and the
/// velocity-product acceleration `ω^i_{o_k} × ω^i_{i/o_k}` of (2.77), in `F_b`.
pub(crate) fn joint_transforms(model: &Model, ws: &mut Workspace, state: &State, poses: Poses) {
    match poses {
        Poses::Inertial => forward_kinematics(model, ws, state),
        Poses::Skipped => joint_motions(model, ws, state),
    }
    joint_rates(model, ws, state);
    for j in 0..model.n_joints() {
        ws.c_acc[j] = cross6(&ws.w_parent[j].to_vec6(), &ws.w_joint[j].to_vec6());
    }
}

/// The articulated-body inertias at `state`, which depend on the state only: the kinematics
/// and joint rates, then, from the leaves to the base, each body's articulated inertia `I^A`
/// in its frame `F_b`, its joint's `U = I^A S` and `D⁻¹ = (Sᵀ U)⁻¹`, the projected
/// `I^a = I^A − U D⁻¹ Uᵀ` folded into the parent, and the Cholesky factor of the base's. Any number
/// of [`solve`]s for different inputs may follow, each a backward and a forward pass of
/// 6-vectors — one factorization, several right-hand sides, as the feedback-linearization
/// terms (3.39)–(3.40) need. Refuses a singular articulated inertia
/// ([`DynamicsError::Singular`]).
pub fn factorize(model: &Model, ws: &mut Workspace, state: &State) -> Result<(), DynamicsError> {
    factorize_with(model, ws, state, Poses::Inertial)
}

/// [`factorize`], with the inertial poses or without.
fn factorize_with(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    poses: Poses,
) -> Result<(), DynamicsError> {
    check_len("state", state.x.len(), model.state_len())?;
    joint_transforms(model, ws, state, poses);
    // A body's I^A is its own inertia plus its children's folds: the first child to fold (the
    // last in the joint order, the pass running backwards) writes the sum over the body's own,
    // the others add to it; a leaf's is its own.
    if model.child_joints(0).is_empty() {
        ws.ia[0] = *model.base_inertia();
    }
    let d = model.n_joints();
    let (x, u_mats, d_invs) = (&ws.x[..d], &mut ws.u_mat[..d], &mut ws.d_inv[..d]);
    let joints = model.joints().iter().zip(model.all_joint_constants());
    for (j, (joint, k)) in joints.enumerate().rev() {
        let b = j + 1;
        let (lower, upper) = ws.ia.split_at_mut(b);
        let ia = &mut upper[0];
        if model.child_joints(b).is_empty() {
            *ia = k.inertia;
        }
        let projected = match k.dof {
            1 => project::<1>(ia, &k.motion),
            2 => project::<2>(ia, &k.motion),
            _ => project::<3>(ia, &k.motion),
        };
        let (u, d_inv) = projected.ok_or(DynamicsError::Singular)?;
        u_mats[j] = u;
        d_invs[j] = d_inv;
        let parent = joint.parent;
        if model.child_joints(parent).last() == Some(&j) {
            let own = match parent {
                0 => model.base_inertia(),
                p => &model.joint_constants(p - 1).inertia,
            };
            x[j].fold_onto(ia, own, &mut lower[parent]);
        } else {
            x[j].fold_into(ia, &mut lower[parent]);
        }
    }
    ws.ia0 = swap_halves_rows(&ws.ia[0])
        .cholesky()
        .ok_or(DynamicsError::Singular)?;
    if !model.couplings().is_empty() {
        coupling_responses(model, ws, state)?;
    }
    Ok(())
}

/// Per coupling, the response to its unit force `J_cᵀ e_k` with no drift and no wrench (a
/// [`Terms::InputOnly`] solve), stored for [`coupling::apply`], and the factor of
/// `G = J_c M⁻¹ J_cᵀ` ([`crate::coupling`]).
fn coupling_responses(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
) -> Result<(), DynamicsError> {
    let (n, d) = (model.n_bodies(), model.dof());
    for (k, c) in model.couplings().iter().enumerate() {
        ws.bias.fill(Vector6::zeros());
        coupling::unit_force(model, c, ws.actuation.as_mut_slice());
        articulated_pass(model, ws, state, Sources::All);
        ws.coupling_acc[k * n..(k + 1) * n].copy_from_slice(&ws.acc);
        ws.coupling_gamma_ddot[k * d..(k + 1) * d].copy_from_slice(ws.gamma_ddot.as_slice());
    }
    coupling::factor_gram(model, ws)
}

/// A joint's `U = I^A S` and `D⁻¹ = (Sᵀ U)⁻¹` for its `D` motion components at the tilde
/// indices `motion[..D]`, and `I^A` replaced by `I^a = I^A − U D⁻¹ (P U)ᵀ` (`P` the swap of
/// the power pairing); `None` if `D` is singular.
fn project<const D: usize>(
    ia: &mut Matrix6,
    motion: &[usize; 3],
) -> Option<(SMatrix<f64, 6, 3>, Matrix3<f64>)> {
    let mut u = SMatrix::<f64, 6, 3>::zeros();
    let mut d_mat = Matrix3::zeros();
    for c in 0..D {
        u.set_column(c, &ia.column(motion[c]));
        for r in 0..D {
            d_mat[(r, c)] = ia[(pair(motion[r]), motion[c])];
        }
    }
    let d_inv = invert_small(&d_mat, D)?;
    let mut ud = [[0.0; D]; 6];
    for (r, row) in ud.iter_mut().enumerate() {
        for (a, x) in row.iter_mut().enumerate() {
            *x = (0..D).map(|e| u[(r, e)] * d_inv[(e, a)]).sum();
        }
    }
    for c in 0..6 {
        let pc = pair(c);
        for (r, row) in ud.iter().enumerate() {
            let s: f64 = (0..D).map(|a| row[a] * u[(pc, a)]).sum();
            ia[(r, c)] -= s;
        }
    }
    Some((u, d_inv))
}

/// `P m`: the rows of `m` with their halves swapped, `P` the swap of the power pairing; for an
/// inertia `m` (dual velocity to wrench), `P m` is symmetric, and positive definite for the
/// base's articulated inertia.
fn swap_halves_rows(m: &Matrix6) -> Matrix6 {
    Matrix6::from_fn(|r, c| m[(pair(r), c)])
}

/// Solves for `input` from the last [`factorize`] (which must have been at the same `state`),
/// including the terms `terms` selects: the bias wrenches, the backward pass that folds them
/// into the articulated bias of each parent, and the forward pass from the base's
/// acceleration `−(I^A_0)⁻¹ p^A_0` out to the leaves, with `Γ̈ = L ν̇ + L̇ ν` (2.58) from each
/// joint's `ν̇ = D⁻¹ (u − Uᵀ a')`. Results as [`forward_dynamics`]'s.
pub fn solve(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    input: &Input,
    terms: Terms,
) -> Result<(), DynamicsError> {
    check_inputs(model, state, input)?;
    solve_checked(model, ws, state, input, terms);
    Ok(())
}

/// One input at 1, every other input and wrench at 0: the actuation of coordinate `k` of `Γ`
/// (its index in [`Input::joint_actuation`]), or component `k` of the base wrench in the tilde
/// layout `[f_x, f_y, f_z, τ_x, τ_y, τ_z]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnitInput {
    /// Coordinate `k`'s actuation.
    Actuation(usize),
    /// Component `k` of the base wrench.
    BaseWrench(usize),
}

/// [`solve`] with [`Terms::InputOnly`] for the input that is `unit` alone: one column of the
/// response to the inputs, as the controller's linearization (3.39)–(3.40) takes one per
/// actuator, without building that input — no wrench to move into the bodies' frames and no
/// input to check but the index, and a backward pass along the input's path to the base only
/// (the articulated bias is zero elsewhere). The results equal that solve's (a zero may differ
/// in sign). Needs the last [`factorize`] at `state`; refuses a state of another model's length
/// and an index past the model's coordinates or the six wrench components
/// ([`DynamicsError::OutOfRange`]).
pub fn solve_unit(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    unit: UnitInput,
) -> Result<(), DynamicsError> {
    unit_passes(model, ws, state, unit)?;
    body_accelerations(model, ws);
    Ok(())
}

/// [`solve_unit`], its two results written into the caller's slices rather than the
/// workspace's `Γ̈` and `𝒴̇`: `Γ̈` into `gamma_ddot` (D) and each body's tilde dual
/// acceleration `(𝒴̇̃)_i` into `y_dot[6i..6i + 6]` (6N) — one column each of the input maps
/// `H V_map` (3.49) and `Ψ V_map` (3.40), as the linearization keeps them, with no copy
/// through the workspace. The workspace's [`Workspace::y_dot`] is left as it was. Refuses
/// what [`solve_unit`] refuses, and slices of other lengths ([`DynamicsError::Length`]).
pub fn solve_unit_into(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    unit: UnitInput,
    gamma_ddot: &mut [f64],
    y_dot: &mut [f64],
) -> Result<(), DynamicsError> {
    check_len("joint accelerations", gamma_ddot.len(), model.dof())?;
    check_len("body accelerations", y_dot.len(), 6 * model.n_bodies())?;
    unit_passes(model, ws, state, unit)?;
    gamma_ddot.copy_from_slice(ws.gamma_ddot.as_slice());
    for (out, acc) in y_dot.chunks_exact_mut(6).zip(&ws.acc) {
        out.copy_from_slice(acc.as_slice());
    }
    to_body_axes(model, y_dot);
    Ok(())
}

/// [`solve_unit_into`] for each input of `units` at once, column `c` of `gamma_ddot` (D × m)
/// and of `y_dot` (6N × m) the `Γ̈` and `𝒴̇` of `units[c]` — the linearization's `H V_map`
/// (3.49) and `Ψ V_map` (3.40) — the numbers of [`solve_unit`] bit for bit (up to the sign
/// of a zero). Each column's backward pass walks its input's path as [`solve_unit`]'s does;
/// the forward pass then runs joint by joint over all the columns, whose recursions are
/// independent, so that the processor overlaps them instead of waiting on one column's chain
/// of products at a time. A coupled model's columns are solved one by one
/// ([`solve_unit_into`]). Refuses what [`solve_unit`] refuses, and matrices of other shapes
/// ([`DynamicsError::Length`]).
pub fn solve_units_into(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    units: &[UnitInput],
    gamma_ddot: &mut DMatrix<f64>,
    y_dot: &mut DMatrix<f64>,
) -> Result<(), DynamicsError> {
    let (d, n, m) = (model.dof(), model.n_bodies(), units.len());
    check_len("joint accelerations' rows", gamma_ddot.nrows(), d)?;
    check_len("joint accelerations' columns", gamma_ddot.ncols(), m)?;
    check_len("body accelerations' rows", y_dot.nrows(), 6 * n)?;
    check_len("body accelerations' columns", y_dot.ncols(), m)?;
    let (gv, yv) = (gamma_ddot.as_mut_slice(), y_dot.as_mut_slice());
    let columns = units
        .iter()
        .zip(gv.chunks_exact_mut(d).zip(yv.chunks_exact_mut(6 * n)));
    if !model.couplings().is_empty() {
        for (&unit, (g, y)) in columns {
            solve_unit_into(model, ws, state, unit, g, y)?;
        }
        return Ok(());
    }
    // Backward, column by column: each joint's u into its column of Γ̈ (read back by the
    // forward pass), the base's acceleration into its column of 𝒴̇.
    for (&unit, (g, y)) in columns {
        let source = unit_source(model, ws, state, unit)?;
        backward_pass(model, ws, Sources::Path(source));
        for (joint, u) in model.joints().iter().zip(&ws.u_force) {
            let dof = joint.dof();
            g[joint.gamma_offset..joint.gamma_offset + dof].copy_from_slice(&u.as_slice()[..dof]);
        }
        y[..6].copy_from_slice(ws.acc[0].as_slice());
    }
    // Forward, joint by joint over the columns: each body's acceleration in F_b into its rows
    // of 𝒴̇, each joint's Γ̈ over its u.
    let gamma = state.gamma();
    let joints = model.joints().iter().zip(model.all_joint_constants());
    for (j, (joint, k)) in joints.enumerate() {
        let step = JointStep {
            joint,
            k,
            x: &ws.x[j],
            u_mat: &ws.u_mat[j],
            d_inv: &ws.d_inv[j],
        };
        let (p, b) = (6 * joint.parent, 6 * (j + 1));
        for (g, y) in gv.chunks_exact_mut(d).zip(yv.chunks_exact_mut(6 * n)) {
            let out = &mut g[joint.gamma_offset..];
            let u = Vector3::from_fn(|r, _| if r < k.dof { out[r] } else { 0.0 });
            let a_parent = Vector6::from_column_slice(&y[p..p + 6]);
            let a = step.forward::<false>(&a_parent, &u, &ws.c_acc[j], gamma, out, || [0.0; 3]);
            y[b..b + 6].copy_from_slice(a.as_slice());
        }
    }
    for y in yv.chunks_exact_mut(6 * n) {
        to_body_axes(model, y);
    }
    Ok(())
}

/// The checks and the articulated-body passes of [`solve_unit`]: `ws.acc` and `ws.gamma_ddot`.
fn unit_passes(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    unit: UnitInput,
) -> Result<(), DynamicsError> {
    let source = unit_source(model, ws, state, unit)?;
    articulated_pass(model, ws, state, Sources::Path(source));
    if !model.couplings().is_empty() {
        coupling::apply(model, ws);
    }
    Ok(())
}

/// The checks of [`solve_unit`], and `unit` alone as the workspace's bias wrenches and
/// actuation; returns the body on whose path to the base the articulated bias lives.
fn unit_source(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    unit: UnitInput,
) -> Result<usize, DynamicsError> {
    check_len("state", state.x.len(), model.state_len())?;
    let (what, index, count) = match unit {
        UnitInput::Actuation(k) => ("actuated coordinate", k, model.dof()),
        UnitInput::BaseWrench(k) => ("base wrench component", k, 6),
    };
    if index >= count {
        return Err(DynamicsError::OutOfRange { what, index, count });
    }
    ws.bias.fill(Vector6::zeros());
    ws.actuation.fill(0.0);
    Ok(match unit {
        UnitInput::Actuation(k) => {
            ws.actuation[k] = 1.0;
            // The body of the joint that owns coordinate k: joint j, whose child is body
            // j + 1, is the last whose coordinates start at or before k.
            model
                .joints()
                .partition_point(|joint| joint.gamma_offset <= k)
        }
        UnitInput::BaseWrench(k) => {
            // As `bias_wrenches`: the base's bias is minus its wrench.
            ws.bias[0][k] = -1.0;
            0
        }
    })
}

/// Each body's own bias wrench in its frame, `p = ω × (M ⋆ ω^S) − W` (the velocity product only
/// if `velocity_products`), `W` its exogenous wrench `exogenous[b]` about its centre of mass
/// (2.85)–(2.86), and on the base also `base_wrench`: into [`Workspace`]'s `bias`.
pub(crate) fn bias_wrenches(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    exogenous: &[DualQuaternion],
    base_wrench: &DualQuaternion,
    velocity_products: bool,
) {
    for (b, body) in model.bodies().iter().enumerate() {
        let mut own = -exogenous[b].to_vec6();
        if velocity_products {
            // ω × h of the pure ω = ω_r + ε v and h = m v + ε I ω_r by Table 2.4's
            // `(a_r × b_r) + ε (a_d × b_r + a_r × b_d)` on their 3-vectors.
            let w = state.y(b);
            let (omega, v) = (w.r.vector(), w.d.vector());
            let (mv, i_omega) = (v * body.mass, body.inertia * omega);
            let (r, d) = (omega.cross(&mv), v.cross(&mv) + omega.cross(&i_omega));
            own += Vector6::new(r.x, r.y, r.z, d.x, d.y, d.z);
        }
        ws.bias[b] = if b == 0 {
            own - base_wrench.to_vec6()
        } else {
            model.joint_constants(b - 1).child.up(&own)
        };
    }
}

/// [`solve`] on inputs already checked against the model: the articulated-body passes, then,
/// for a coupled model, the coupling forces ([`coupling::apply`]).
fn solve_checked(model: &Model, ws: &mut Workspace, state: &State, input: &Input, terms: Terms) {
    let full = terms == Terms::DriftAndInput;
    bias_wrenches(
        model,
        ws,
        state,
        &input.body_wrenches,
        &input.base_wrench,
        full,
    );
    ws.actuation.copy_from(&input.joint_actuation);
    let sources = if full {
        Sources::AllWithDrift
    } else {
        Sources::All
    };
    passes(model, ws, state, sources);
}

/// Where the backward pass of [`articulated_pass`] finds bias wrenches and actuation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sources {
    /// Anywhere, with the velocity-product terms `c` of every joint (the drift).
    AllWithDrift,
    /// Anywhere, without the velocity-product terms.
    All,
    /// A unit input: on the joint of this body (its actuation) or on the base (body 0, its
    /// wrench) alone. The articulated bias is zero off the body's path to the base, so the
    /// backward pass walks that path alone; the forward pass visits every body as before.
    Path(usize),
}

/// From the bias wrenches and the actuation in `ws`: the articulated-body passes, for a
/// coupled model the coupling forces ([`coupling::apply`]), then `𝒴̇`.
fn passes(model: &Model, ws: &mut Workspace, state: &State, sources: Sources) {
    articulated_pass(model, ws, state, sources);
    if !model.couplings().is_empty() {
        coupling::apply(model, ws);
    }
    body_accelerations(model, ws);
}

/// `𝒴̇` from the accelerations in the bodies' frames `F_b` (`ws.acc`).
fn body_accelerations(model: &Model, ws: &mut Workspace) {
    ws.y_dot[0] = DualQuaternion::from_vec6(&ws.acc[0]);
    for (k, (y_dot, acc)) in model
        .all_joint_constants()
        .iter()
        .zip(ws.y_dot[1..].iter_mut().zip(&ws.acc[1..]))
    {
        *y_dot = DualQuaternion::from_vec6(&k.child.down(acc));
    }
}

/// Every body's acceleration in its frame `F_b` (6N entries, body i's at `6i..6i + 6`) turned,
/// in place, into its tilde dual acceleration `(𝒴̇̃)_i` in its own frame: [`body_accelerations`]
/// into a column of the caller's (the base's frame is its own).
fn to_body_axes(model: &Model, y: &mut [f64]) {
    for (k, y_b) in model
        .all_joint_constants()
        .iter()
        .zip(y.chunks_exact_mut(6).skip(1))
    {
        let a = k.child.down(&Vector6::from_column_slice(y_b));
        y_b.copy_from_slice(a.as_slice());
    }
}

/// The backward pass of the bias wrenches `ws.bias` and the joint actuation `ws.actuation`,
/// folded into each parent's articulated bias, and the forward pass from the base out to the
/// leaves (with the velocity-product terms for [`Sources::AllWithDrift`]): `ws.acc`,
/// `ws.gamma_ddot`.
fn articulated_pass(model: &Model, ws: &mut Workspace, state: &State, sources: Sources) {
    backward_pass(model, ws, sources);
    let full = sources == Sources::AllWithDrift;
    let gamma = state.gamma();
    let d = model.n_joints();
    let (x, c_acc) = (&ws.x[..d], &ws.c_acc[..d]);
    let (u_mats, d_invs, u_forces) = (&ws.u_mat[..d], &ws.d_inv[..d], &ws.u_force[..d]);
    let joints = model.joints().iter().zip(model.all_joint_constants());
    for (j, (joint, k)) in joints.enumerate() {
        // L̇ ν of a spherical joint (2.58), with the velocity-product terms only.
        let l_dot_w = || {
            let mut l_dot_w = [0.0; 3];
            if full {
                let range = joint.gamma_offset..joint.gamma_offset + 3;
                let (g, rates) = (&gamma[range.clone()], &ws.gamma_dot.as_slice()[range]);
                joint
                    .kind
                    .rates_derivative(g, rates, &ws.w_joint[j], &mut l_dot_w);
            }
            l_dot_w
        };
        let step = JointStep {
            joint,
            k,
            x: &x[j],
            u_mat: &u_mats[j],
            d_inv: &d_invs[j],
        };
        let out = &mut ws.gamma_ddot.as_mut_slice()[joint.gamma_offset..];
        let (a_parent, u) = (&ws.acc[joint.parent], &u_forces[j]);
        ws.acc[j + 1] = if full {
            step.forward::<true>(a_parent, u, &c_acc[j], gamma, out, l_dot_w)
        } else {
            step.forward::<false>(a_parent, u, &c_acc[j], gamma, out, l_dot_w)
        };
    }
}

/// The backward pass of [`articulated_pass`]: `ws.u_force` of every joint, and the base's
/// acceleration `ws.acc[0] = −(I^A_0)⁻¹ p^A_0`.
#[inline(always)]
fn backward_pass(model: &Model, ws: &mut Workspace, sources: Sources) {
    let full = sources == Sources::AllWithDrift;
    if let Sources::Path(body) = sources {
        ws.pa.fill(Vector6::zeros());
        ws.pa[0] = ws.bias[0];
        ws.u_force.fill(Vector3::zeros());
        let mut b = body;
        while b > 0 {
            fold_bias(model, ws, b, false);
            b = model.joints()[b - 1].parent;
        }
    } else {
        ws.pa.copy_from_slice(&ws.bias);
        for b in (1..model.n_bodies()).rev() {
            fold_bias(model, ws, b, full);
        }
    }
    let p0 = ws.pa[0];
    ws.acc[0] = -ws.ia0.solve(&Vector6::from_fn(|r, _| p0[pair(r)]));
}

/// What one joint's step of the forward pass reads of the model and the factorization.
struct JointStep<'a> {
    joint: &'a Joint,
    k: &'a JointConstants,
    x: &'a FrameChange,
    u_mat: &'a SMatrix<f64, 6, 3>,
    d_inv: &'a Matrix3<f64>,
}

impl JointStep<'_> {
    /// The body's acceleration in its frame from its parent's `a_parent`, with the joint's
    /// `u` of the backward pass and, with the velocity-product terms (`VELOCITY_PRODUCTS`),
    /// `c_acc`: `a = X a' + c + S ν̇`, and the joint's `Γ̈` into `out[..dof]` (`out` from the
    /// joint's first coordinate on). `Γ̇` is `ν` itself (Table 2.9) but for S, whose
    /// `Γ̈ = L ν̇ + L̇ ν` (2.58), `l_dot_w` giving `L̇ ν`.
    #[inline(always)]
    fn forward<const VELOCITY_PRODUCTS: bool>(
        &self,
        a_parent: &Vector6,
        u: &Vector3<f64>,
        c_acc: &Vector6,
        gamma: &[f64],
        out: &mut [f64],
        l_dot_w: impl FnOnce() -> [f64; 3],
    ) -> Vector6 {
        let (k, joint) = (self.k, self.joint);
        let mut a = self.x.down(a_parent);
        if VELOCITY_PRODUCTS {
            a += c_acc;
        }
        let nu_dot = match k.dof {
            1 => joint_acceleration::<1>(k, self.u_mat, self.d_inv, u, &mut a, out),
            2 => joint_acceleration::<2>(k, self.u_mat, self.d_inv, u, &mut a, out),
            _ => joint_acceleration::<3>(k, self.u_mat, self.d_inv, u, &mut a, out),
        };
        if joint.kind == JointType::Spherical {
            let g = &gamma[joint.gamma_offset..joint.gamma_offset + k.dof];
            let extra = l_dot_w();
            let mut w_dot = Vector6::zeros();
            for r in 0..3 {
                w_dot[k.motion[r]] = nu_dot[r];
            }
            let out = &mut out[..3];
            joint.kind.rates(g, &DualQuaternion::from_vec6(&w_dot), out);
            for (o, extra) in out.iter_mut().zip(extra) {
                *o += extra;
            }
        }
        a
    }
}

/// Body `b`'s step of the backward pass: its joint's `u` and `p^A + U D⁻¹ u` (plus `I^A c`,
/// the velocity-product term, if `full`) carried into the parent's articulated bias.
#[inline(always)]
fn fold_bias(model: &Model, ws: &mut Workspace, b: usize, full: bool) {
    let j = b - 1;
    let (k, joint) = (model.joint_constants(j), &model.joints()[j]);
    let actuation = &ws.actuation.as_slice()[joint.gamma_offset..];
    let (u_mat, d_inv) = (&ws.u_mat[j], &ws.d_inv[j]);
    let (u, mut pa) = match k.dof {
        1 => joint_bias::<1>(k, actuation, &ws.pa[b], u_mat, d_inv),
        2 => joint_bias::<2>(k, actuation, &ws.pa[b], u_mat, d_inv),
        _ => joint_bias::<3>(k, actuation, &ws.pa[b], u_mat, d_inv),
    };
    ws.u_force[j] = u;
    if full {
        pa += ws.ia[b] * ws.c_acc[j];
    }
    let up = ws.x[j].up(&pa);
    ws.pa[joint.parent] += up;
}

/// A joint's share of the backward pass, for its `D` motion components: `u = τ − Sᵀ p^A` (the
/// actuation less the articulated bias's power on the motion subspace) and `p^A + U D⁻¹ u`.
#[inline(always)]
fn joint_bias<const D: usize>(
    k: &JointConstants,
    actuation: &[f64],
    pa: &Vector6,
    u_mat: &SMatrix<f64, 6, 3>,
    d_inv: &Matrix3<f64>,
) -> (Vector3<f64>, Vector6) {
    let mut u = Vector3::zeros();
    for r in 0..D {
        u[r] = actuation[k.force[r]] - pa[pair(k.motion[r])];
    }
    let mut out = *pa;
    for a in 0..D {
        let mut coef = 0.0;
        for e in 0..D {
            coef += d_inv[(a, e)] * u[e];
        }
        out += u_mat.column(a) * coef;
    }
    (u, out)
}

/// A joint's share of the forward pass, for its `D` motion components: `ν̇ = D⁻¹ (u − Uᵀ a')`
/// from the parent's acceleration `a'` carried into the joint's frame (`a`), which becomes the
/// body's, `a' + S ν̇`; `ν̇` also into `out[..D]`.
#[inline]
fn joint_acceleration<const D: usize>(
    k: &JointConstants,
    u_mat: &SMatrix<f64, 6, 3>,
    d_inv: &Matrix3<f64>,
    u: &Vector3<f64>,
    a: &mut Vector6,
    out: &mut [f64],
) -> [f64; 3] {
    let mut rhs = [0.0; 3];
    for c in 0..D {
        let mut s = 0.0;
        for r in 0..6 {
            s += u_mat[(r, c)] * a[pair(r)];
        }
        rhs[c] = u[c] - s;
    }
    let mut nu_dot = [0.0; 3];
    for r in 0..D {
        for e in 0..D {
            nu_dot[r] += d_inv[(r, e)] * rhs[e];
        }
        a[k.motion[r]] += nu_dot[r];
        out[r] = nu_dot[r];
    }
    nu_dot
}

/// The reduced reaction wrenches `𝒯` (2.57), (2.95) of the last [`forward_dynamics`] or
/// [`solve`] of `ws`, written into `reactions` (length [`Model::n_reactions`]): one backward
/// pass of Newton–Euler (2.66) from the accelerations, leaves first. The wrench that joint `i`
/// transmits to its child, in joint axes, is the child's `H(M) 𝒴̇ + ω × (M ⋆ ω^S) − W` plus what
/// the child passes on to its own children; its constrained components are the joint's `𝒯_i`,
/// the others its actuation, which is how the children's full wrenches are rebuilt from the
/// reactions already written. The terms included are those of that solve. No allocation.
pub fn joint_reactions(
    model: &Model,
    ws: &Workspace,
    reactions: &mut [f64],
) -> Result<(), DynamicsError> {
    if reactions.len() != model.n_reactions() {
        return Err(DynamicsError::Length {
            what: "reactions",
            got: reactions.len(),
            expected: model.n_reactions(),
        });
    }
    for b in (1..model.n_bodies()).rev() {
        let j = b - 1;
        let mut f = model.joint_constants(j).inertia * ws.acc[b] + ws.bias[b];
        for &c in model.child_joints(b) {
            let child = &model.joints()[c];
            let mut w = Vector6::zeros();
            for (k, &row) in child.kind.reaction_rows().iter().enumerate() {
                w[tilde_index(row)] = reactions[child.reaction_offset + k];
            }
            for (k, &row) in child.kind.actuation_rows().iter().enumerate() {
                w[tilde_index(row)] = ws.actuation[child.gamma_offset + k];
            }
            f += ws.x[c].up(&w);
        }
        let joint = &model.joints()[j];
        for (k, &row) in joint.kind.reaction_rows().iter().enumerate() {
            reactions[joint.reaction_offset + k] = f[tilde_index(row)];
        }
    }
    Ok(())
}
