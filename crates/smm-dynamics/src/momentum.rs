//! The system's momentum as a linear map of the generalized velocity, and the generalized
//! Jacobian of the free-floating robot (Umetani and Yoshida, "Resolved motion rate control of
//! space manipulators with generalized Jacobian matrix", 1989): a body's dual velocity from the
//! joint rates alone, the base moving so that the momentum stays zero.

use dq::DualQuaternion;
use nalgebra::DMatrix;

use crate::diagnostics::center_of_mass;
use crate::dynamics::{adjoint, pair};
use crate::error::DynamicsError;
use crate::frame::FrameChange;
use crate::inverse::check_len;
use crate::inverse6::invert6;
use crate::mass::composite_inertias;
use crate::workspace::{Matrix6, Vector6};
use crate::{Model, State, Workspace, body_jacobian, forward_kinematics};

/// The momentum matrix `A(x)` (`6 × (6 + D)`): the system's linear momentum and its angular
/// momentum about the system's centre of mass, both in inertial axes, are `[p; L] = A ν` for
/// the generalized velocity `ν = [v_b, ω_b, Γ̇]` (see the crate docs) — Pinocchio's
/// centroidal momentum map. Column by column: the composite inertia of the bodies a coordinate
/// moves, times its screw, carried to the inertial frame. `a` must be `6 × (6 + D)`. Replaces any
/// factorization in `ws`. No allocation.
pub fn momentum_matrix(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    a: &mut DMatrix<f64>,
) -> Result<(), DynamicsError> {
    check_len("state", state.x.len(), model.state_len())?;
    state.check_finite()?;
    check_len("momentum matrix rows", a.nrows(), 6)?;
    check_len("momentum matrix columns", a.ncols(), 6 + model.dof())?;
    forward_kinematics(model, ws, state);
    composite_inertias(model, ws, state);
    let com = center_of_mass(model, ws);
    // A momentum `[p; L]` about the origin of the frame whose pose is `pose`, in its axes, as
    // `[p; L − c × p]` about the centre of mass, inertial axes.
    let about_com = |pose: &DualQuaternion| {
        let x = FrameChange::of(&DualQuaternion::from_rotation_translation_reference(
            pose.r,
            pose.translation_reference() - com,
        ));
        move |h: &Vector6| x.up(h)
    };
    let base = about_com(&ws.pose_body[0]);
    for c in 0..6 {
        let h = ws.ic[0].column(pair(c)).into_owned();
        a.fixed_view_mut::<6, 1>(0, c).copy_from(&base(&h));
    }
    for (j, joint) in model.joints().iter().enumerate() {
        let to_com = about_com(&ws.pose_joint_frame[j]);
        for c in 0..joint.dof() {
            let h = ws.ic[joint.child] * ws.screw[j].column(c);
            a.fixed_view_mut::<6, 1>(0, 6 + joint.gamma_offset + c)
                .copy_from(&to_com(&h));
        }
    }
    Ok(())
}

/// The generalized Jacobian `J*(x)` of `body` (`6 × D`): its dual velocity `ω + ε v` (tilde
/// layout `[ω; v]`, its own axes, `v` that of its centre of mass) is `J* Γ̇` when the system's
/// momentum is zero, as it stays in free flight from rest. With the momentum matrix split as
/// `[A_b, A_Γ]` and the body Jacobian (2.54) and base-to-body map as `J_Γ`, `J_b`:
/// `J* = J_Γ − J_b A_b⁻¹ A_Γ`, the base's velocity being `ν_b = −A_b⁻¹ A_Γ Γ̇`. `jac` must be
/// `6 × D`. Refuses a body the model does not have ([`DynamicsError::Length`]). Replaces any
/// factorization in `ws`. No allocation.
pub fn generalized_jacobian(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    body: usize,
    jac: &mut DMatrix<f64>,
) -> Result<(), DynamicsError> {
    if body >= model.n_bodies() {
        return Err(DynamicsError::Length {
            what: "body index (bodies)",
            got: body,
            expected: model.n_bodies(),
        });
    }
    check_len("generalized Jacobian rows", jac.nrows(), 6)?;
    check_len("generalized Jacobian columns", jac.ncols(), model.dof())?;
    let mut a = std::mem::take(&mut ws.momentum);
    let result = momentum_matrix(model, ws, state, &mut a);
    ws.momentum = a;
    result?;
    let a_b: Matrix6 = ws.momentum.fixed_view::<6, 6>(0, 0).into_owned();
    let a_b_inv = invert6(&a_b).ok_or(DynamicsError::Singular)?;
    let mut j_gamma = std::mem::take(&mut ws.jacobian);
    body_jacobian(model, ws, state.gamma(), body, &mut j_gamma);
    // The body's dual velocity from the base's, `Ad(q*_{o_b/o_1})`, its columns in the order
    // of ν_b = [v_b, ω_b].
    let to_body = adjoint(&(ws.pose_body[0].conj() * ws.pose_body[body]).conj());
    let mut j_base = Matrix6::zeros();
    for c in 0..6 {
        j_base.set_column(c, &to_body.column(pair(c)));
    }
    for d in 0..model.dof() {
        let col: Vector6 = ws.momentum.fixed_view::<6, 1>(0, 6 + d).into_owned();
        let base = j_base * (a_b_inv * col);
        for (r, row) in [1, 2, 3, 5, 6, 7].into_iter().enumerate() {
            jac[(r, d)] = j_gamma[(row, d)] - base[r];
        }
    }
    ws.jacobian = j_gamma;
    Ok(())
}
