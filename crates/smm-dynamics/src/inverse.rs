//! Inverse dynamics of the free-floating tree by the recursive Newton–Euler algorithm (RNEA),
//! in the frames and 6-vectors of [`crate::forward_dynamics`]: the joint actuation and base
//! wrench a motion needs, its nonlinear effects in generalized coordinates, and the
//! generalized forces of an input, in the crate's generalized coordinates (see the crate docs).

use dq::DualQuaternion;
use nalgebra::{DVector, SMatrix};

use crate::dynamics::{Poses, bias_wrenches, joint_transforms, pair, tilde_index};
use crate::error::DynamicsError;
use crate::state::{all_finite, all_finite_dq};
use crate::workspace::Vector6;
use crate::{Input, JointType, Model, State, Workspace};

/// The joint's screw matrix `ζ_i` (Table 2.8) at `gamma` in tilde coordinates of its own frame,
/// its first `d_i` columns.
pub(crate) fn screws(kind: JointType, gamma: &[f64]) -> SMatrix<f64, 6, 3> {
    let mut s = SMatrix::<f64, 6, 3>::zeros();
    for c in 0..kind.dof() {
        s.set_column(
            c,
            &DualQuaternion::from_vec8(&kind.screw_column(gamma, c)).to_vec6(),
        );
    }
    s
}

/// The power `Σ_k s_k w_{pair(k)}` of the wrench `w` on the dual velocity `s` (tilde layouts).
#[inline]
pub(crate) fn power(s: &Vector6, w: &Vector6) -> f64 {
    (0..6).map(|k| s[k] * w[pair(k)]).sum()
}

/// Refuses a slice that is not `expected` long or has a non-finite entry.
fn check_slice(what: &'static str, v: &[f64], expected: usize) -> Result<(), DynamicsError> {
    if v.len() != expected {
        return Err(DynamicsError::Length {
            what,
            got: v.len(),
            expected,
        });
    }
    if !all_finite(v) {
        return Err(DynamicsError::NonFinite { what });
    }
    Ok(())
}

/// Refuses a state or exogenous wrenches that do not fit `model`.
fn check_state_wrenches(
    model: &Model,
    state: &State,
    exogenous: &[DualQuaternion],
) -> Result<(), DynamicsError> {
    if state.x.len() != model.state_len() {
        return Err(DynamicsError::Length {
            what: "state",
            got: state.x.len(),
            expected: model.state_len(),
        });
    }
    state.check_finite()?;
    if exogenous.len() != model.n_bodies() {
        return Err(DynamicsError::Length {
            what: "body wrenches",
            got: exogenous.len(),
            expected: model.n_bodies(),
        });
    }
    if !all_finite_dq(exogenous) {
        return Err(DynamicsError::NonFinite {
            what: "body wrenches",
        });
    }
    Ok(())
}

/// The RNEA on `state` with the base's tilde acceleration `base_acceleration` and `Γ̈` in
/// `ws.gamma_ddot`: outward, each body's dual acceleration `a_b = Ad(q*) a_p + ζ (Γ̈ − L̇ ω)
/// + ω^i_{o_k} × ω^i_{i/o_k}` in its frame (the inverse of (2.77) and (2.58); the velocity
/// products only if `velocity_products`); inward, the wrench each joint transmits to its child,
/// `H(M) a_b + ω × (M ⋆ ω^S) − W` plus what the child passes on (2.66), into `ws.pa`, and the
/// base's into `ws.pa[0]`.
fn rnea(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    base_acceleration: &Vector6,
    exogenous: &[DualQuaternion],
    velocity_products: bool,
) {
    joint_transforms(model, ws, state, Poses::Inertial);
    ws.acc[0] = *base_acceleration;
    ws.y_dot[0] = DualQuaternion::from_vec6(base_acceleration);
    let gamma = state.gamma();
    for (j, joint) in model.joints().iter().enumerate() {
        let (k, b) = (model.joint_constants(j), joint.child);
        let range = joint.gamma_offset..joint.gamma_offset + k.dof;
        let g = &gamma[range.clone()];
        let mut rates = [0.0; 3];
        if velocity_products {
            joint.kind.rates_derivative(
                g,
                &ws.gamma_dot.as_slice()[range.clone()],
                &ws.w_joint[j],
                &mut rates[..k.dof],
            );
        }
        for (r, &a) in rates.iter_mut().zip(&ws.gamma_ddot.as_slice()[range]) {
            *r = a - *r;
        }
        let mut a = ws.x[j].down(&ws.acc[joint.parent])
            + joint.kind.dual_velocity(g, &rates[..k.dof]).to_vec6();
        if velocity_products {
            a += ws.c_acc[j];
        }
        ws.acc[b] = a;
        ws.y_dot[b] = DualQuaternion::from_vec6(&k.child.down(&a));
    }
    bias_wrenches(
        model,
        ws,
        state,
        exogenous,
        &DualQuaternion::ZERO,
        velocity_products,
    );
    ws.pa[0] = model.base_inertia() * ws.acc[0] + ws.bias[0];
    for j in 0..model.n_joints() {
        ws.pa[j + 1] = model.joint_constants(j).inertia * ws.acc[j + 1] + ws.bias[j + 1];
    }
    for (j, joint) in model.joints().iter().enumerate().rev() {
        let up = ws.x[j].up(&ws.pa[joint.child]);
        ws.pa[joint.parent] += up;
    }
}

/// Inverse dynamics (RNEA): the joint actuation (Table 2.11 layout, written into
/// `joint_actuation`, length `D`) and the base actuation wrench (returned; about its centre of
/// mass, base axes) under which `state` has the base dual acceleration `base_acceleration`
/// (`ω̇ + ε v̇`, base axes) and the joint accelerations `gamma_ddot`, with the exogenous body
/// wrenches `exogenous` (about each centre of mass, body axes, one per body). The inverse of
/// [`crate::forward_dynamics`]: fed back as the input, these give back the same accelerations.
/// Afterwards [`crate::joint_reactions`] gives that motion's reactions 𝒯, and
/// [`Workspace::y_dot`] every body's dual acceleration. Replaces any factorization in `ws`
/// (call [`crate::factorize`] again before a [`crate::solve`]). No allocation.
pub fn inverse_dynamics(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    base_acceleration: &DualQuaternion,
    gamma_ddot: &[f64],
    exogenous: &[DualQuaternion],
    joint_actuation: &mut [f64],
) -> Result<DualQuaternion, DynamicsError> {
    check_state_wrenches(model, state, exogenous)?;
    check_slice("joint accelerations", gamma_ddot, model.dof())?;
    check_slice(
        "base acceleration",
        base_acceleration.to_vec8().as_slice(),
        8,
    )?;
    if joint_actuation.len() != model.dof() {
        return Err(DynamicsError::Length {
            what: "joint actuation",
            got: joint_actuation.len(),
            expected: model.dof(),
        });
    }
    ws.gamma_ddot.copy_from_slice(gamma_ddot);
    rnea(
        model,
        ws,
        state,
        &base_acceleration.to_vec6(),
        exogenous,
        true,
    );
    for joint in model.joints() {
        for (k, &row) in joint.kind.actuation_rows().iter().enumerate() {
            joint_actuation[joint.gamma_offset + k] = ws.pa[joint.child][tilde_index(row)];
        }
    }
    ws.actuation.copy_from_slice(joint_actuation);
    Ok(DualQuaternion::from_vec6(&ws.pa[0]))
}

/// The nonlinear effects `c(x, w)` in generalized coordinates (see the crate docs, length
/// `6 + D`): the generalized forces `state` needs for zero generalized acceleration — the
/// velocity products less the generalized forces of the exogenous body wrenches `exogenous` —
/// so that `M(x) ν̇ + c(x, w) = Q` ([`crate::mass_matrix`], [`generalized_forces`]). Replaces
/// any factorization in `ws`. No allocation.
pub fn nonlinear_effects(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    exogenous: &[DualQuaternion],
    out: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    check_state_wrenches(model, state, exogenous)?;
    check_len("nonlinear effects", out.len(), 6 + model.dof())?;
    ws.gamma_ddot.fill(0.0);
    rnea(model, ws, state, &Vector6::zeros(), exogenous, true);
    out.fixed_rows_mut::<6>(0).copy_from(&ws.pa[0]);
    let gamma = state.gamma();
    for joint in model.joints() {
        let range = joint.gamma_offset..joint.gamma_offset + joint.dof();
        let s = screws(joint.kind, &gamma[range]);
        for c in 0..joint.dof() {
            out[6 + joint.gamma_offset + c] = power(&s.column(c).into_owned(), &ws.pa[joint.child]);
        }
    }
    Ok(())
}

/// The generalized forces (see the crate docs, length `6 + D`) of `input`'s base wrench and
/// joint actuation at `state` (the exogenous body wrenches are not included: they are in
/// [`nonlinear_effects`]): `[f_b, τ_b]`, then per joint `ζ_iᵀ V_act,i W̃_act,i`.
pub fn generalized_forces(
    model: &Model,
    state: &State,
    input: &Input,
    out: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    crate::dynamics::check_inputs(model, state, input)?;
    check_len("generalized forces", out.len(), 6 + model.dof())?;
    out.fixed_rows_mut::<6>(0)
        .copy_from(&input.base_wrench.to_vec6());
    let gamma = state.gamma();
    for joint in model.joints() {
        let range = joint.gamma_offset..joint.gamma_offset + joint.dof();
        let mut w = Vector6::zeros();
        for (k, &row) in joint.kind.actuation_rows().iter().enumerate() {
            w[tilde_index(row)] = input.joint_actuation[joint.gamma_offset + k];
        }
        let s = screws(joint.kind, &gamma[range]);
        for c in 0..joint.dof() {
            out[6 + joint.gamma_offset + c] = power(&s.column(c).into_owned(), &w);
        }
    }
    Ok(())
}

/// Refuses an output buffer of the wrong length.
pub(crate) fn check_len(
    what: &'static str,
    got: usize,
    expected: usize,
) -> Result<(), DynamicsError> {
    if got == expected {
        Ok(())
    } else {
        Err(DynamicsError::Length {
            what,
            got,
            expected,
        })
    }
}
