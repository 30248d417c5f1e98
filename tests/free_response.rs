//! Free response (thesis Sec. 5.3.2): no input for 20 s, integrated by Dormand–Prince at tight
//! tolerance. Kinetic energy (2.72) and dual momentum (2.71) stay constant, the system's center
//! of mass moves on a straight line at the momentum's velocity (it "stays put" for the thesis's
//! 1e12 kg base), and the velocity-constraint residual stays bounded. The thesis reports an
//! energy variation "in the order of 10⁻⁵".

use std::path::Path;

use dq::DualQuaternion;
use nalgebra::{DVector, Vector3};
use smm::free_response::{FreeResponse, TABLE_5_10, TABLE_5_11, free_response};
use smm::model_file::load_model;
use smm_dynamics::{State, Workspace, set_body_velocities};

fn assert_conserved(r: &FreeResponse, what: &str) {
    println!(
        "{what}: E0 {:.9} J, |H0| {:.6}: dE/E {:.1e}, dH/|H| {:.1e}, CoM off line {:.1e} m, max residual {:.1e}, {:?}",
        r.energy,
        r.momentum.norm(),
        r.energy_drift,
        r.momentum_drift,
        r.com_off_line,
        r.max_residual,
        r.stats
    );
    assert!(
        r.energy_drift <= 1e-9,
        "{what}: relative energy drift {:e}",
        r.energy_drift
    );
    assert!(
        r.momentum_drift <= 1e-9,
        "{what}: relative dual-momentum drift {:e}",
        r.momentum_drift
    );
    assert!(
        r.com_off_line <= 1e-9,
        "{what}: center of mass {:e} m off its line",
        r.com_off_line
    );
    assert!(
        r.max_residual <= 1e-8,
        "{what}: constraint residual {:e}",
        r.max_residual
    );
}

#[test]
fn thesis_models_conserve_from_tables_5_10_and_5_11() {
    for name in ["ur10e_rail", "ur10e_rail_corrected"] {
        let file =
            load_model(Path::new(&format!("models/{name}.toml"))).expect("the thesis model loads");
        let gamma0: DVector<f64> = file.reference_gamma.expect("Table 5.5's configuration");
        for (rates, table) in [(TABLE_5_10, "Table 5.10"), (TABLE_5_11, "Table 5.11")] {
            let state = smm_dynamics::state_from_joints(
                &file.model,
                &dq::DualQuaternion::IDENTITY,
                &dq::DualQuaternion::ZERO,
                gamma0.as_slice(),
                &rates,
            );
            let r = free_response(&file.model, state, 20.0).expect("free response integrates");
            assert_conserved(&r, &format!("{name}, {table}"));
        }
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
        let r = free_response(&model, state, 20.0).expect("free response integrates");
        assert_conserved(&r, name);
    }
}
