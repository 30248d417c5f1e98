//! Forward kinematics (2.40), (2.44), joint rates (2.58), body velocities from joint rates
//! (5.6), the body Jacobian (2.54) and the manipulability index (5.4).

use dq::{DualQuaternion, Vector8};
use nalgebra::{DMatrix, SMatrix};

use crate::frame::FrameChange;
use crate::model::half_turn;
use crate::{JointType, Model, State, Workspace};

/// Poses of every joint frame and body from the base pose and `Γ`: `q_{i/o_k}(Γ)` (2.40),
/// `q_{i/I} = q_{o_k/I} q_{i/o_k}` and `q_{o_{i+1}/I} = q_{i/I} q_{o_{i+1}/i}` (2.44), for any
/// tree. Results in [`Workspace::body_pose`], [`Workspace::joint_frame_pose`].
pub fn forward_kinematics(model: &Model, ws: &mut Workspace, state: &State) {
    let gamma = state.gamma();
    ws.pose_body[0] = state.q_base();
    let joints = model.joints().iter().zip(model.all_joint_constants());
    for (j, (joint, k)) in joints.enumerate() {
        let g = &gamma[joint.gamma_offset..joint.gamma_offset + joint.dof()];
        ws.pose_joint[j] = match joint.kind {
            JointType::Revolute => {
                ws.half_turn[j] = half_turn(g[0]);
                joint.turned(ws.half_turn[j])
            }
            _ => joint.pose(g),
        };
        ws.pose_joint_frame[j] = ws.pose_body[joint.parent] * ws.pose_joint[j];
        ws.pose_body[joint.child] = k.child.after(&ws.pose_joint_frame[j]);
    }
}

/// What the articulated-body recursions need of the joints' poses at `state`, without the
/// inertial poses of [`forward_kinematics`]: `(sin, cos)` of half an R joint's angle (its frame
/// change is made from them, [`joint_frame_change`]), nothing for P, the pose `q_{i/o_k}(Γ)`
/// (2.40) of the others.
pub(crate) fn joint_motions(model: &Model, ws: &mut Workspace, state: &State) {
    let gamma = state.gamma();
    for (j, joint) in model.joints().iter().enumerate() {
        let g = &gamma[joint.gamma_offset..joint.gamma_offset + joint.dof()];
        match joint.kind {
            JointType::Revolute => ws.half_turn[j] = half_turn(g[0]),
            JointType::Prismatic => {}
            _ => ws.pose_joint[j] = joint.pose(g),
        }
    }
}

/// Joint dual velocities (2.76), `ω^i_{i/o_k} = q_{o_{i+1}/i} ω^{o_{i+1}} q*_{o_{i+1}/i} −
/// q*_{i/o_k} ω^{o_k} q_{i/o_k}`, and the joint rates `Γ̇ = L_{J_i} ω^i_{i/o_k}` (2.58).
/// Needs [`forward_kinematics`] (or `joint_motions`) first. Result in [`Workspace::gamma_dot`].
/// On the way, the frame changes of the articulated-body recursion: each body's dual velocity
/// in its parent joint's frame (the child's, carried by `q_{o_{i+1}/i}`; the parent's, by
/// `q_{i/o_k}`, gives the second term).
pub fn joint_rates(model: &Model, ws: &mut Workspace, state: &State) {
    let gamma = state.gamma();
    ws.v_frame[0] = state.y(0).to_vec6();
    let joints = model.joints().iter().zip(model.all_joint_constants());
    for (j, (joint, k)) in joints.enumerate() {
        ws.x[j] = joint_frame_change(model, ws, gamma, j);
        let v = k.child.up(&state.y(joint.child).to_vec6());
        ws.v_frame[joint.child] = v;
        let w_parent = ws.x[j].down(&ws.v_frame[joint.parent]);
        ws.w_parent[j] = DualQuaternion::from_vec6(&w_parent);
        ws.w_joint[j] = DualQuaternion::from_vec6(&(v - w_parent));
        let range = joint.gamma_offset..joint.gamma_offset + joint.dof();
        joint.kind.rates(
            &gamma[range.clone()],
            &ws.w_joint[j],
            &mut ws.gamma_dot.as_mut_slice()[range],
        );
    }
}

/// `Ad` of the pose of joint `j`'s frame in its parent body's frame of the articulated-body
/// recursions (the parent's own joint frame, or the base's): `q_{o_k/i'} q_{i/o_k}(Γ)`. Needs
/// [`forward_kinematics`] (or `joint_motions`) first. An R joint's is its frame change at zero
/// turned about z by `θ`, a P joint's moved along z by `h` (`gamma` are the state's Γ); the
/// other joints' are made from the product of the poses.
#[inline]
pub(crate) fn joint_frame_change(
    model: &Model,
    ws: &Workspace,
    gamma: &[f64],
    j: usize,
) -> FrameChange {
    let k = model.joint_constants(j);
    let joint = &model.joints()[j];
    match joint.kind {
        JointType::Revolute => {
            // sin θ = 2 s c, cos θ = 1 − 2 s² for s, c of θ/2.
            let (s, c) = ws.half_turn[j];
            k.frame_at_zero
                .turned_about_z(2.0 * s * c, 1.0 - 2.0 * s * s)
        }
        JointType::Prismatic => k.frame_at_zero.moved_along_z(gamma[joint.gamma_offset]),
        _ => FrameChange::of(&(k.parent_frame * ws.pose_joint[j])),
    }
}

/// Sets every body's dual velocity in `state` from the base's and the joint rates, outward from
/// the base (5.6): `ω^{o_{i+1}} = q*_{o_{i+1}/i} (ω^i_{i/o_k} + q*_{i/o_k} ω^{o_k} q_{i/o_k})
/// q_{o_{i+1}/i}`, with `ω^i_{i/o_k} = ζ_i Γ̇` (Table 2.7). The result satisfies every velocity
/// constraint `Λ_i ω^i_{i/o_k} = 0` exactly.
pub fn set_body_velocities(
    model: &Model,
    ws: &mut Workspace,
    state: &mut State,
    w_base: &DualQuaternion,
    gamma_dot: &[f64],
) {
    forward_kinematics(model, ws, state);
    state.set_y(0, w_base);
    for (j, joint) in model.joints().iter().enumerate() {
        let range = joint.gamma_offset..joint.gamma_offset + joint.dof();
        let w_rel = joint
            .kind
            .dual_velocity(&state.gamma()[range.clone()], &gamma_dot[range]);
        let w_in_joint = w_rel + ws.pose_joint[j].to_local(state.y(joint.parent));
        state.set_y(joint.child, &joint.pose_child_joint.to_local(w_in_joint));
    }
}

/// The state (2.97) with the base at `base_pose` moving at `base_velocity` (its dual velocity in
/// base axes), the joints at `gamma` with rates `gamma_dot`, and every other body's velocity
/// from (5.6) by [`set_body_velocities`]: the thesis's initial condition (Sec. 5.3.1) with the
/// base at the identity and at rest. A coupled joint ([`Model::couplings`]) takes its `Γ` and
/// `Γ̇` from its leader's, whatever `gamma` and `gamma_dot` hold there. Allocates the state and
/// one workspace.
pub fn state_from_joints(
    model: &Model,
    base_pose: &DualQuaternion,
    base_velocity: &DualQuaternion,
    gamma: &[f64],
    gamma_dot: &[f64],
) -> State {
    let mut state = State::new(model);
    state.set_q_base(base_pose);
    let mut rates = gamma_dot.to_vec();
    state.gamma_mut().copy_from_slice(gamma);
    model.apply_couplings(state.gamma_mut(), &mut rates);
    let mut ws = Workspace::new(model);
    set_body_velocities(model, &mut ws, &mut state, base_velocity, &rates);
    state
}

/// Projects the body velocities of `state` onto the velocity constraints: the joint rates of
/// (2.58) are read from the current velocities, then every body's velocity is rebuilt from the
/// base's by (5.6). Leaves a consistent state unchanged.
pub fn project_velocities(model: &Model, ws: &mut Workspace, state: &mut State) {
    forward_kinematics(model, ws, state);
    joint_rates(model, ws, state);
    let w_base = state.y(0);
    let gamma_dot = std::mem::take(&mut ws.gamma_dot);
    set_body_velocities(model, ws, state, &w_base, gamma_dot.as_slice());
    ws.gamma_dot = gamma_dot;
}

/// The body Jacobian (2.54) of `body`, `8 × D`: column block `i` is joint i's screw `ζ_i`
/// carried into the body frame, `q*_{o_b/i} ζ_i q_{o_b/i}`, for the joints on the path from
/// the base to the body, zero for the others; so `ω^{o_b}_{o_b/o_1} = J Γ̇` (2.55). Needs
/// [`forward_kinematics`] first; `jac` must be `8 × D`.
pub fn body_jacobian(
    model: &Model,
    ws: &Workspace,
    gamma: &[f64],
    body: usize,
    jac: &mut DMatrix<f64>,
) {
    jac.fill(0.0);
    let mut b = body;
    while let Some(j) = model.parent_joint(b) {
        let joint = &model.joints()[j];
        let q_b_j = ws.pose_joint_frame[j].conj() * ws.pose_body[body];
        let g = &gamma[joint.gamma_offset..joint.gamma_offset + joint.dof()];
        for c in 0..joint.dof() {
            let screw = DualQuaternion::from_vec8(&joint.kind.screw_column(g, c));
            jac.set_column(joint.gamma_offset + c, &q_b_j.to_local(screw).to_vec8());
        }
        b = joint.parent;
    }
}

/// The inertial pose `q_{e/I} = q_{o_b/I} q_{e/o_b}` of the frame `e` fixed to `body` at
/// `offset = q_{e/o_b}`, composed by (2.26); the body's pose itself for the identity `offset`. Needs
/// [`forward_kinematics`] first.
pub fn frame_pose(ws: &Workspace, body: usize, offset: &DualQuaternion) -> DualQuaternion {
    let pose = ws.body_pose(body);
    if *offset == DualQuaternion::IDENTITY {
        pose
    } else {
        pose * *offset
    }
}

/// The Jacobian of the frame `e` fixed to `body` at `offset = q_{e/o_b}` (a tool centre
/// point), `8 × D`: the body Jacobian (2.54) with each column moved to `e` by the frame change
/// (2.27), `q*_{e/o_b} ζ q_{e/o_b}`; so `ω^e_{e/o_1} = J Γ̇`. The identity `offset` leaves the
/// body Jacobian as it is. Needs [`forward_kinematics`] first; `jac` must be `8 × D`.
pub fn frame_jacobian(
    model: &Model,
    ws: &Workspace,
    gamma: &[f64],
    body: usize,
    offset: &DualQuaternion,
    jac: &mut DMatrix<f64>,
) {
    body_jacobian(model, ws, gamma, body, jac);
    if *offset == DualQuaternion::IDENTITY {
        return;
    }
    for mut column in jac.column_iter_mut() {
        let zeta = DualQuaternion::from_vec8(&Vector8::from_iterator(column.iter().copied()));
        column.copy_from(&offset.to_local(zeta).to_vec8());
    }
}

/// Manipulability index (5.4), `w = √det(J̃ J̃ᵀ)`, with `J̃` the body Jacobian without its
/// scalar rows 1 and 5 (6 × D). Zero when `D < 6` or at a singular configuration.
pub fn manipulability(jac: &DMatrix<f64>) -> f64 {
    const ROWS: [usize; 6] = [1, 2, 3, 5, 6, 7];
    let mut gram = SMatrix::<f64, 6, 6>::zeros();
    for (a, &ra) in ROWS.iter().enumerate() {
        for (b, &rb) in ROWS.iter().enumerate() {
            gram[(a, b)] = jac.row(ra).dot(&jac.row(rb));
        }
    }
    gram.determinant().max(0.0).sqrt()
}
