//! The free response of thesis Sec. 5.3.2: no input, Dormand–Prince at tight tolerance, and the
//! drift of what must be conserved — kinetic energy (2.72), dual momentum (2.71), the center of
//! mass's straight line — and of the velocity constraints.

use dq::DualQuaternion;
use nalgebra::Vector3;
use smm_dynamics::diagnostics::{
    center_of_mass, constraint_residual, dual_momentum, kinetic_energy,
};
use smm_dynamics::{
    DormandPrince, Input, IntegrationError, Model, State, StepStats, Workspace, forward_kinematics,
    state_derivative,
};

/// Joint rates of Table 5.10 (rad/s; rail, J2, …, J7): the shoulder pan alone (the initial
/// state: [`smm_dynamics::state_from_joints`]).
pub const TABLE_5_10: [f64; 7] = [0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
/// Joint rates of Table 5.11 (rad/s): shoulder pan, elbow, wrist 1 and wrist 2.
pub const TABLE_5_11: [f64; 7] = [0.0, 0.3, 0.0, 0.3, -0.1, -0.2, 0.0];

/// What a free response conserved, and how well.
#[derive(Clone, Debug, PartialEq)]
pub struct FreeResponse {
    /// Initial kinetic energy \[J\].
    pub energy: f64,
    /// Initial dual momentum about the inertial origin.
    pub momentum: DualQuaternion,
    /// `|E(T) − E(0)| / E(0)`.
    pub energy_drift: f64,
    /// `|H(T) − H(0)| / |H(0)|`.
    pub momentum_drift: f64,
    /// Distance of the final center of mass from `c(0) + p t / m` \[m\].
    pub com_off_line: f64,
    /// Largest velocity-constraint residual `max |Λ_i ω^i_{i/o_k}|` seen after any step.
    pub max_residual: f64,
    /// The integrator's counters.
    pub stats: StepStats,
}

/// Integrates the unforced motion from `state` for `duration` seconds with Dormand–Prince at
/// `rtol = 1e-12`. The absolute tolerance is tiny (1e-20): the thesis model's 1e12 kg base
/// moves at ~1e-12 m/s yet carries the arm's momentum back, so its velocity needs ~1e-21 m/s
/// accuracy for the momentum to hold to 1e-9.
pub fn free_response(
    model: &Model,
    mut state: State,
    duration: f64,
) -> Result<FreeResponse, IntegrationError> {
    let mut ws = Workspace::new(model);
    let input = Input::zero(model);
    forward_kinematics(model, &mut ws, &state);
    let (e0, h0, c0) = (
        kinetic_energy(model, &state),
        dual_momentum(model, &ws, &state),
        center_of_mass(model, &ws),
    );
    let mut ode = DormandPrince::new(model, 1e-12, 1e-20);
    let mut f_ws = Workspace::new(model);
    let mut r_ws = Workspace::new(model);
    let mut max_residual: f64 = 0.0;
    let mut t = 0.0;
    ode.advance(
        |_, s, dx| state_derivative(model, &mut f_ws, s, &input, dx),
        &mut state,
        &mut t,
        duration,
        |_, s| max_residual = max_residual.max(constraint_residual(model, &mut r_ws, s)),
    )?;
    forward_kinematics(model, &mut ws, &state);
    let c_line: Vector3<f64> = c0 + h0.r.vector() * (duration / model.total_mass());
    Ok(FreeResponse {
        energy: e0,
        momentum: h0,
        energy_drift: (kinetic_energy(model, &state) - e0).abs() / e0,
        momentum_drift: (dual_momentum(model, &ws, &state) - h0).norm() / h0.norm(),
        com_off_line: (center_of_mass(model, &ws) - c_line).norm(),
        max_residual,
        stats: ode.stats(),
    })
}
