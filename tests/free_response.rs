//! Free response (thesis Sec. 5.3.2): no input for 20 s, integrated by Dormand–Prince at tight
//! tolerance. Kinetic energy (2.72) and dual momentum (2.71) stay constant, the system's center
//! of mass moves on a straight line at the momentum's velocity (it "stays put" for the thesis's
//! 1e12 kg base), and the velocity-constraint residual stays bounded. The thesis reports an
//! energy variation "in the order of 10⁻⁵".

use std::path::Path;

use dq::DualQuaternion;
use nalgebra::Vector3;
use smm::model_file::load_model;
use smm_dynamics::diagnostics::{
    center_of_mass, constraint_residual, dual_momentum, kinetic_energy,
};
use smm_dynamics::{
    DormandPrince, Input, Model, State, Workspace, forward_kinematics, set_body_velocities,
    state_derivative,
};

struct Drift {
    energy: f64,
    momentum: f64,
    com: f64,
    residual: f64,
}

/// Integrates the free response for `duration` seconds from `state`.
fn free_response(model: &Model, mut state: State, duration: f64) -> Drift {
    let mut ws = Workspace::new(model);
    let input = Input::zero(model);
    forward_kinematics(model, &mut ws, &state);
    let (e0, h0, c0) = (
        kinetic_energy(model, &state),
        dual_momentum(model, &ws, &state),
        center_of_mass(model, &ws),
    );
    // A tiny atol: the thesis model's 1e12 kg base moves at ~1e-12 m/s yet carries the arm's
    // momentum back, so its velocity needs ~1e-21 m/s absolute accuracy for the momentum to
    // hold to 1e-9 (a smaller atol only lets round-off in components born at zero reject steps).
    let mut ode = DormandPrince::new(model, 1e-12, 1e-20);
    let mut f_ws = Workspace::new(model);
    let mut f = |_t: f64, s: &State, dx: &mut _| state_derivative(model, &mut f_ws, s, &input, dx);
    let mut t = 0.0;
    let mut residual: f64 = 0.0;
    let mut r_ws = Workspace::new(model);
    ode.advance(&mut f, &mut state, &mut t, duration, |_, s| {
        residual = residual.max(constraint_residual(model, &mut r_ws, s));
    })
    .expect("free response integrates");
    forward_kinematics(model, &mut ws, &state);
    let h = dual_momentum(model, &ws, &state);
    let c_line = c0 + h0.r.vector() * (duration / model.total_mass());
    let drift = Drift {
        energy: (kinetic_energy(model, &state) - e0).abs() / e0,
        momentum: (h - h0).norm() / h0.norm(),
        com: (center_of_mass(model, &ws) - c_line).norm(),
        residual,
    };
    println!(
        "E0 {e0:.9} J, |H0| {:.6}: dE/E {:.1e}, dH/|H| {:.1e}, CoM off line {:.1e} m, max residual {:.1e}, {:?}",
        h0.norm(),
        drift.energy,
        drift.momentum,
        drift.com,
        drift.residual,
        ode.stats()
    );
    drift
}

fn assert_conserved(d: &Drift, what: &str) {
    assert!(
        d.energy <= 1e-9,
        "{what}: relative energy drift {:e}",
        d.energy
    );
    assert!(
        d.momentum <= 1e-9,
        "{what}: relative dual-momentum drift {:e}",
        d.momentum
    );
    assert!(
        d.com <= 1e-9,
        "{what}: center of mass {:e} m off its line",
        d.com
    );
    assert!(
        d.residual <= 1e-8,
        "{what}: constraint residual {:e}",
        d.residual
    );
}

/// The thesis's initial condition (Sec. 5.3.1): Table 5.5's configuration, the base at rest, the
/// joint rates of Table 5.10 or 5.11 (rad/s, joint order rail, J2, …, J7).
fn thesis_state(model: &Model, gamma0: &[f64], rates: &[f64]) -> State {
    let mut state = State::new(model);
    state.gamma_mut().copy_from_slice(gamma0);
    let mut ws = Workspace::new(model);
    set_body_velocities(model, &mut ws, &mut state, &DualQuaternion::ZERO, rates);
    state
}

/// A thesis model and Table 5.5's configuration, from `models/NAME.toml`.
fn thesis_model(name: &str) -> (Model, Vec<f64>) {
    let file =
        load_model(Path::new(&format!("models/{name}.toml"))).expect("the thesis model loads");
    let gamma0 = file
        .reference_gamma
        .expect("the thesis models carry Table 5.5's configuration");
    (file.model, gamma0.as_slice().to_vec())
}

const TABLE_5_10: [f64; 7] = [0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
const TABLE_5_11: [f64; 7] = [0.0, 0.3, 0.0, 0.3, -0.1, -0.2, 0.0];

#[test]
fn ur10e_free_response_table_5_10() {
    let (model, gamma0) = thesis_model("ur10e_rail");
    let d = free_response(&model, thesis_state(&model, &gamma0, &TABLE_5_10), 20.0);
    assert_conserved(&d, "Table 5.10");
}

#[test]
fn ur10e_free_response_table_5_11() {
    let (model, gamma0) = thesis_model("ur10e_rail");
    let d = free_response(&model, thesis_state(&model, &gamma0, &TABLE_5_11), 20.0);
    assert_conserved(&d, "Table 5.11");
}

#[test]
fn corrected_ur10e_free_response() {
    let (model, gamma0) = thesis_model("ur10e_rail_corrected");
    for (rates, what) in [
        (TABLE_5_10, "corrected, Table 5.10"),
        (TABLE_5_11, "corrected, Table 5.11"),
    ] {
        let d = free_response(&model, thesis_state(&model, &gamma0, &rates), 20.0);
        assert_conserved(&d, what);
    }
}

#[test]
fn other_models_conserve_from_random_rates() {
    for name in ["two_arm_spacecraft", "scu_chain"] {
        let model = load_model(Path::new(&format!("models/{name}.toml")))
            .expect("model loads")
            .model;
        let mut state = State::new(&model);
        let mut ws = Workspace::new(&model);
        // Deterministic "random" rates and base motion, different per joint.
        let rates: Vec<f64> = (0..model.dof())
            .map(|k| 0.4 * ((k as f64 + 1.0) * 2.3).sin())
            .collect();
        let w_base = DualQuaternion::pure(
            Vector3::new(0.02, -0.01, 0.03),
            Vector3::new(0.05, 0.0, -0.02),
        );
        set_body_velocities(&model, &mut ws, &mut state, &w_base, &rates);
        print!("{name}: ");
        let d = free_response(&model, state, 20.0);
        assert_conserved(&d, name);
    }
}
