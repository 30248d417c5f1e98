//! Conserved quantities and constraint health: kinetic energy (2.72), dual momentum (2.71),
//! the system's center of mass, and the velocity-constraint residual `Λ_i ω^i_{i/o_k}`.

use dq::DualQuaternion;
use nalgebra::Vector3;

use crate::{Model, State, Workspace, forward_kinematics, joint_rates};

/// Kinetic energy (2.72), `½ Σ ω^S ∘ (M ⋆ ω^S) = ½ Σ (m |v|² + ωᵀ Ī ω)` \[J\].
pub fn kinetic_energy(model: &Model, state: &State) -> f64 {
    model
        .bodies()
        .iter()
        .enumerate()
        .map(|(i, body)| {
            let w = state.y(i);
            let (omega, v) = (w.r.vector(), w.d.vector());
            0.5 * (body.mass * v.norm_squared() + omega.dot(&(body.inertia * omega)))
        })
        .sum()
}

/// Dual momentum about the inertial origin, in inertial axes (2.71):
/// `Σ q_{o_i/I} (M ⋆ ω^S) q*_{o_i/I}`, real part the linear momentum [N s], dual part the angular
/// momentum about `O_I` [N m s]. Needs [`forward_kinematics`] first.
pub fn dual_momentum(model: &Model, ws: &Workspace, state: &State) -> DualQuaternion {
    let mut total = DualQuaternion::ZERO;
    for (i, body) in model.bodies().iter().enumerate() {
        let w = state.y(i);
        let h = DualQuaternion::pure(w.d.vector() * body.mass, body.inertia * w.r.vector());
        total += ws.body_pose(i).to_reference(h);
    }
    total
}

/// The system's center of mass in inertial coordinates \[m\]. Needs [`forward_kinematics`] first.
pub fn center_of_mass(model: &Model, ws: &Workspace) -> Vector3<f64> {
    let weighted: Vector3<f64> = model
        .bodies()
        .iter()
        .enumerate()
        .map(|(i, body)| ws.body_pose(i).translation_reference() * body.mass)
        .sum();
    weighted / model.total_mass()
}

/// The largest velocity-constraint violation `max_i |Λ_i ω^i_{i/o_k}|` [rad/s or m/s]: zero for
/// a consistent state, it drifts because (2.78) holds the constraints at acceleration level
/// only. Evaluates the kinematics itself.
pub fn constraint_residual(model: &Model, ws: &mut Workspace, state: &State) -> f64 {
    forward_kinematics(model, ws, state);
    joint_rates(model, ws, state);
    let mut worst: f64 = 0.0;
    for (j, joint) in model.joints().iter().enumerate() {
        let w = ws.joint_dual_velocity(j).to_vec8();
        for &row in joint.kind.constrained_rows() {
            worst = worst.max(w[row].abs());
        }
    }
    worst
}
