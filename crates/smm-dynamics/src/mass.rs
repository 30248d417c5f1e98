//! The joint-space mass matrix of the free-floating tree by the composite-rigid-body algorithm
//! (CRBA), in the crate's generalized coordinates (see the crate docs).

use nalgebra::DMatrix;

use crate::dynamics::pair;
use crate::error::DynamicsError;
use crate::inverse::{check_len, power, screws};
use crate::kinematics::joint_frame_change;
use crate::{Model, State, Workspace, forward_kinematics};

/// Each body's composite inertia (its own and its descendants' `H(M)`, in its frame), leaves
/// first, each joint's frame change and its screw matrix in tilde coordinates: into `ws.ic`,
/// `ws.x`, `ws.screw`. Needs [`forward_kinematics`] first.
pub(crate) fn composite_inertias(model: &Model, ws: &mut Workspace, state: &State) {
    ws.ic[0] = *model.base_inertia();
    let gamma = state.gamma();
    for (j, joint) in model.joints().iter().enumerate() {
        ws.x[j] = joint_frame_change(model, ws, gamma, j);
        ws.ic[j + 1] = model.joint_constants(j).inertia;
        let range = joint.gamma_offset..joint.gamma_offset + joint.dof();
        ws.screw[j] = screws(joint.kind, &gamma[range]);
    }
    for (j, joint) in model.joints().iter().enumerate().rev() {
        let (lower, upper) = ws.ic.split_at_mut(joint.child);
        ws.x[j].fold_into(&upper[0], &mut lower[joint.parent]);
    }
}

/// The mass matrix `M(x)` (`(6 + D) × (6 + D)`, symmetric positive definite) of the
/// generalized coordinates: the kinetic energy (2.72) is `½ νᵀ M ν`, and with the nonlinear
/// effects [`crate::nonlinear_effects`] the equations of motion read `M ν̇ + c = Q`. Column
/// by column from the composite inertias: a joint's `ζᵀ I^c ζ`, and the wrench `I^c ζ` carried
/// towards the base against every ancestor joint's screw and the base's. `m` must be
/// `(6 + D) × (6 + D)`. Replaces any factorization in `ws`. No allocation.
pub fn mass_matrix(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    m: &mut DMatrix<f64>,
) -> Result<(), DynamicsError> {
    let n = 6 + model.dof();
    check_len("state", state.x.len(), model.state_len())?;
    state.check_finite()?;
    check_len("mass matrix rows", m.nrows(), n)?;
    check_len("mass matrix columns", m.ncols(), n)?;
    forward_kinematics(model, ws, state);
    composite_inertias(model, ws, state);
    for r in 0..6 {
        for c in 0..6 {
            m[(r, c)] = ws.ic[0][(r, pair(c))];
        }
    }
    for (j, joint) in model.joints().iter().enumerate() {
        for c in 0..joint.dof() {
            let col = 6 + joint.gamma_offset + c;
            let mut f = ws.ic[joint.child] * ws.screw[j].column(c);
            for c2 in 0..joint.dof() {
                m[(6 + joint.gamma_offset + c2, col)] =
                    power(&ws.screw[j].column(c2).into_owned(), &f);
            }
            let mut jj = j;
            loop {
                f = ws.x[jj].up(&f);
                let body = model.joints()[jj].parent;
                let Some(up) = model.parent_joint(body) else {
                    break;
                };
                let ancestor = &model.joints()[up];
                for c2 in 0..ancestor.dof() {
                    let row = 6 + ancestor.gamma_offset + c2;
                    let v = power(&ws.screw[up].column(c2).into_owned(), &f);
                    m[(row, col)] = v;
                    m[(col, row)] = v;
                }
                jj = up;
            }
            for r in 0..6 {
                m[(r, col)] = f[r];
                m[(col, r)] = f[r];
            }
        }
    }
    Ok(())
}
