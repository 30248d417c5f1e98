//! Joint couplings `Γ_f = m Γ_l + o` between two 1-DOF joints (a URDF `<mimic>` enforced): an
//! ideal holonomic constraint, held by a generalized force `λ` on the follower `f` and `−m λ` on
//! the leader `l` (the coupling's gears or tendons, which do no work), so a coupled model moves
//! as one with the follower's coordinate eliminated (Pinocchio's mimic joints).
//!
//! With the constraint rows `J_c` (`+1` at the follower's coordinate, `−m` at the leader's),
//! the forward dynamics of the tree `M Γ̈ + c = Q` becomes `M Γ̈ + c = Q + J_cᵀ λ`, `J_c Γ̈ = 0`
//! (the constraint is linear in `Γ`, so its second derivative has no velocity term). The
//! articulated-body solve is linear in `Q`: per coupling, one more solve with the unit force
//! `J_cᵀ e_k` and no drift gives the response `Γ̈_k`, `𝒴̇_k` (in [`crate::factorize`], as they
//! depend on the configuration only), then `G λ = −J_c Γ̈₀` with `G = J_c M⁻¹ J_cᵀ`
//! (`G_jk = J_c,j Γ̈_k`, symmetric positive definite) and `Γ̈ = Γ̈₀ + Σ λ_k Γ̈_k`. Linear in the
//! input, so `Φ + Ψ u` (3.38) holds for a coupled model as it does for the tree.

use dq::cholesky::{cholesky_factor, cholesky_solve};

use crate::error::{DynamicsError, ModelError};
use crate::{Joint, JointType};

/// A coupling as the user describes it, by joint names: `Γ_follower = multiplier Γ_leader +
/// offset` (a URDF `<mimic joint="leader" multiplier offset>` on the follower).
#[derive(Clone, Debug, PartialEq)]
pub struct CouplingSpec {
    /// The joint that follows.
    pub follower: String,
    /// The joint it follows.
    pub leader: String,
    /// `m`.
    pub multiplier: f64,
    /// `o` \[rad or m\].
    pub offset: f64,
}

/// A validated coupling `Γ_f = m Γ_l + o`, by joint index (in [`crate::Model::joints`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coupling {
    /// The follower's joint index.
    pub follower: usize,
    /// The leader's joint index.
    pub leader: usize,
    /// `m`.
    pub multiplier: f64,
    /// `o`.
    pub offset: f64,
}

impl Coupling {
    /// Resolves `spec` against the validated `joints` and the couplings already made. Refuses an
    /// unknown joint, a joint that is not revolute or prismatic, a joint coupled to itself, a
    /// follower that already follows, a chain (a follower leading, or a leader following), and
    /// a multiplier or offset that is not finite.
    pub(crate) fn resolve(
        spec: &CouplingSpec,
        joints: &[Joint],
        made: &[Coupling],
    ) -> Result<Self, ModelError> {
        let refuse = |why: String| ModelError::Coupling {
            follower: spec.follower.clone(),
            leader: spec.leader.clone(),
            why,
        };
        let index = |name: &str| {
            joints
                .iter()
                .position(|j| j.name == name)
                .ok_or_else(|| refuse(format!("the model has no joint `{name}`")))
        };
        let (follower, leader) = (index(&spec.follower)?, index(&spec.leader)?);
        for j in [follower, leader] {
            if !matches!(joints[j].kind, JointType::Revolute | JointType::Prismatic) {
                return Err(refuse(format!(
                    "`{}` is {:?}: only revolute and prismatic joints can be coupled",
                    joints[j].name, joints[j].kind
                )));
            }
        }
        if follower == leader {
            return Err(refuse("a joint cannot follow itself".into()));
        }
        if !(spec.multiplier.is_finite() && spec.offset.is_finite()) {
            return Err(refuse("the multiplier and offset must be finite".into()));
        }
        for c in made {
            if c.follower == follower {
                return Err(refuse(format!(
                    "`{}` already follows `{}`",
                    spec.follower, joints[c.leader].name
                )));
            }
            if c.leader == follower || c.follower == leader {
                return Err(refuse(
                    "a chain of couplings (a follower that leads, or a leader that follows) is \
                     not supported: couple each follower to the first leader"
                        .into(),
                ));
            }
        }
        Ok(Self {
            follower,
            leader,
            multiplier: spec.multiplier,
            offset: spec.offset,
        })
    }
}

/// `λ` and the coupled accelerations for the solve just made: `G λ = −J_c Γ̈₀` with the
/// factor of [`factor_gram`], then `𝒴̇`, `Γ̈` and the joint actuation (for the reactions) each
/// plus `Σ λ_k (·)_k`. No allocation.
pub(crate) fn apply(model: &crate::Model, ws: &mut crate::Workspace) {
    let (n, d) = (model.n_bodies(), model.dof());
    let couplings = model.couplings();
    for (k, c) in couplings.iter().enumerate() {
        ws.coupling_force[k] = -constraint_row(model, c, ws.gamma_ddot.as_slice());
    }
    cholesky_solve(&ws.coupling_gram, &mut ws.coupling_force);
    for (k, c) in couplings.iter().enumerate() {
        let lambda = ws.coupling_force[k];
        for b in 0..n {
            ws.acc[b] += ws.coupling_acc[k * n + b] * lambda;
        }
        for i in 0..d {
            ws.gamma_ddot[i] += ws.coupling_gamma_ddot[k * d + i] * lambda;
        }
        let joints = model.joints();
        ws.actuation[joints[c.follower].gamma_offset] += lambda;
        ws.actuation[joints[c.leader].gamma_offset] -= c.multiplier * lambda;
    }
}

/// `J_c,k x = x_f − m x_l` of coordinate vector `x` (a `Γ`, `Γ̇` or `Γ̈`).
pub(crate) fn constraint_row(model: &crate::Model, c: &Coupling, x: &[f64]) -> f64 {
    let joints = model.joints();
    x[joints[c.follower].gamma_offset] - c.multiplier * x[joints[c.leader].gamma_offset]
}

/// The unit force `J_cᵀ e_k` of coupling `c` as a joint actuation: `+1` on the follower, `−m`
/// on the leader.
pub(crate) fn unit_force(model: &crate::Model, c: &Coupling, actuation: &mut [f64]) {
    actuation.fill(0.0);
    let joints = model.joints();
    actuation[joints[c.follower].gamma_offset] = 1.0;
    actuation[joints[c.leader].gamma_offset] = -c.multiplier;
}

/// Fills `G_jk = J_c,j Γ̈_k` from the unit responses and factors it in place (Cholesky, lower
/// triangle, column-major `K × K`, [`dq::cholesky`]); [`DynamicsError::Singular`] if it is not
/// positive definite.
pub(crate) fn factor_gram(
    model: &crate::Model,
    ws: &mut crate::Workspace,
) -> Result<(), DynamicsError> {
    let (kk, d) = (model.couplings().len(), model.dof());
    for (j, c) in model.couplings().iter().enumerate() {
        for k in 0..kk {
            let response = &ws.coupling_gamma_ddot[k * d..(k + 1) * d];
            ws.coupling_gram[j * kk + k] = constraint_row(model, c, response);
        }
    }
    // Symmetric but for round-off: the lower triangle, which the factor reads, is made the
    // average of the two.
    let g = &mut ws.coupling_gram;
    for j in 0..kk {
        for k in j + 1..kk {
            g[j * kk + k] = 0.5 * (g[j * kk + k] + g[k * kk + j]);
        }
    }
    cholesky_factor(g, kk).ok_or(DynamicsError::Singular)
}

impl crate::Model {
    /// The coupling whose follower is `joint`, if there is one.
    pub fn coupling_of(&self, joint: usize) -> Option<&Coupling> {
        self.couplings().iter().find(|c| c.follower == joint)
    }

    /// Every coordinate of `Γ` that no coupling drives (all but the followers'), in order: the
    /// joints a controller can actuate, "every joint" of a tracker's or a stabilizer's settings.
    pub fn free_coordinates(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.n_joints())
            .filter(|&j| self.coupling_of(j).is_none())
            .flat_map(|j| {
                let joint = &self.joints()[j];
                joint.gamma_offset..joint.gamma_offset + joint.dof()
            })
    }

    /// Sets every follower's entry of `gamma` and `gamma_dot` (length `D`) from its leader's:
    /// `Γ_f = m Γ_l + o`, `Γ̇_f = m Γ̇_l` ([`crate::Model::couplings`]).
    pub fn apply_couplings(&self, gamma: &mut [f64], gamma_dot: &mut [f64]) {
        let joints = self.joints();
        for c in self.couplings() {
            let (f, l) = (
                joints[c.follower].gamma_offset,
                joints[c.leader].gamma_offset,
            );
            gamma[f] = c.multiplier * gamma[l] + c.offset;
            gamma_dot[f] = c.multiplier * gamma_dot[l];
        }
    }
}
