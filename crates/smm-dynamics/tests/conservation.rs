//! Free response of random trees with every joint type: with no input, kinetic energy (2.72) and
//! dual momentum (2.71) stay constant, the center of mass moves on a straight line at the
//! momentum's velocity, and the velocity constraints stay satisfied. With inputs, the energy
//! changes at the power they put in.

mod common;

use common::{ALL_KINDS, Rng, random_input, random_state, random_tree};
use dq::DualQuaternion;
use nalgebra::DVector;
use smm_dynamics::diagnostics::{
    center_of_mass, constraint_residual, dual_momentum, kinetic_energy,
};
use smm_dynamics::{
    DormandPrince, Input, JointType, Rk4, Workspace, forward_kinematics, project_velocities,
    state_derivative,
};

#[test]
fn free_response_conserves_energy_and_momentum() {
    let mut rng = Rng::new(11);
    for trial in 0..6 {
        let model = random_tree(&mut rng, 4 + trial, &ALL_KINDS, 20.0);
        let mut ws = Workspace::new(&model);
        let mut state = random_state(&mut rng, &model, &mut ws);
        let input = Input::zero(&model);
        forward_kinematics(&model, &mut ws, &state);
        let (e0, h0, c0) = (
            kinetic_energy(&model, &state),
            dual_momentum(&model, &ws, &state),
            center_of_mass(&model, &ws),
        );
        let mut ode = DormandPrince::new(&model, 1e-12, 1e-13);
        let (mut t, duration) = (0.0, 3.0);
        let mut f_ws = Workspace::new(&model);
        let mut f = |_t: f64, s: &_, dx: &mut _| state_derivative(&model, &mut f_ws, s, &input, dx);
        ode.advance(&mut f, &mut state, &mut t, duration, |_, _| {})
            .unwrap();
        forward_kinematics(&model, &mut ws, &state);
        let e = kinetic_energy(&model, &state);
        let h = dual_momentum(&model, &ws, &state);
        let c = center_of_mass(&model, &ws);
        let de = (e - e0).abs() / e0;
        let dh = (h - h0).norm() / h0.norm();
        let c_expected = c0 + h0.r.vector() * (duration / model.total_mass());
        let residual = constraint_residual(&model, &mut ws, &state);
        println!(
            "trial {trial}: dE/E {de:.1e}, dH/|H| {dh:.1e}, CoM {:.1e} m, residual {residual:.1e}, {:?}",
            (c - c_expected).norm(),
            ode.stats()
        );
        assert!(de < 1e-9, "trial {trial}: energy drift {de:e}");
        assert!(dh < 1e-9, "trial {trial}: momentum drift {dh:e}");
        assert!(
            (c - c_expected).norm() < 1e-9,
            "trial {trial}: CoM off its line"
        );
        assert!(
            residual < 1e-8,
            "trial {trial}: constraint residual {residual:e}"
        );
    }
}

#[test]
fn rk4_energy_error_shrinks_at_fourth_order() {
    let mut rng = Rng::new(5);
    let model = random_tree(&mut rng, 5, &ALL_KINDS, 20.0);
    let mut ws = Workspace::new(&model);
    let start = random_state(&mut rng, &model, &mut ws);
    let input = Input::zero(&model);
    let e0 = kinetic_energy(&model, &start);
    let drift = |h: f64| {
        let mut state = start.clone();
        let mut rk4 = Rk4::new(&model);
        let mut f_ws = Workspace::new(&model);
        let mut t = 0.0;
        while t < 1.0 - 1e-12 {
            rk4.step(
                |_t, s, dx| state_derivative(&model, &mut f_ws, s, &input, dx),
                &mut state,
                t,
                h,
            )
            .unwrap();
            t += h;
        }
        (kinetic_energy(&model, &state) - e0).abs()
    };
    let (coarse, fine) = (drift(0.02), drift(0.01));
    println!(
        "RK4 energy error: h = 0.02 → {coarse:e}, h = 0.01 → {fine:e}, ratio {}",
        coarse / fine
    );
    assert!(
        coarse / fine > 10.0,
        "halving h cut the error by only {}",
        coarse / fine
    );
}

#[test]
fn projection_restores_the_velocity_constraints() {
    let mut rng = Rng::new(17);
    let model = random_tree(&mut rng, 8, &ALL_KINDS, 20.0);
    let mut ws = Workspace::new(&model);
    let consistent = random_state(&mut rng, &model, &mut ws);
    let mut state = consistent.clone();
    project_velocities(&model, &mut ws, &mut state);
    assert!(
        (&state.x - &consistent.x).norm() < 1e-13,
        "a consistent state moved"
    );
    for i in 1..model.n_bodies() {
        let w = state.y(i) + dq::DualQuaternion::pure(rng.vector(0.01), rng.vector(0.01));
        state.set_y(i, &w);
    }
    assert!(constraint_residual(&model, &mut ws, &state) > 1e-4);
    project_velocities(&model, &mut ws, &mut state);
    let residual = constraint_residual(&model, &mut ws, &state);
    assert!(residual < 1e-14, "residual after projection {residual:e}");
}

/// With inputs, the kinetic energy (2.72) changes at the rate of the power the inputs put in:
/// `dE/dt = Σ τ_k Γ̇_k` over the R and P joints' actuation, plus `f · v + τ · ω` of every body
/// wrench and of the base wrench (`f + ε τ` on the body whose dual velocity is `ω + ε v`, both in
/// body axes). The reactions and the velocity-product terms do no work. E is quadratic in the
/// body velocities, so the central difference of E along ẋ is its exact rate. An actuation or
/// wrench mapped into the wrong frame, or a velocity term that works, breaks the balance.
#[test]
fn inputs_change_the_energy_at_the_power_they_put_in() {
    let mut rng = Rng::new(23);
    let kinds = [JointType::Revolute, JointType::Prismatic];
    let mut worst = 0.0_f64;
    for trial in 0..20 {
        let model = random_tree(&mut rng, 3 + trial % 6, &kinds, 5.0);
        let mut ws = Workspace::new(&model);
        let state = random_state(&mut rng, &model, &mut ws);
        let input = random_input(&mut rng, &model);
        let mut x_dot = DVector::zeros(model.state_len());
        state_derivative(&model, &mut ws, &state, &input, &mut x_dot).unwrap();
        let energy_along = |h: f64| {
            let mut s = state.clone();
            s.x.axpy(h, &x_dot, 1.0);
            kinetic_energy(&model, &s)
        };
        let h = 1e-3;
        let rate = (energy_along(h) - energy_along(-h)) / (2.0 * h);
        let d = model.dof();
        let wrench_power = |w: &DualQuaternion, y: &DualQuaternion| {
            w.r.vector().dot(&y.d.vector()) + w.d.vector().dot(&y.r.vector())
        };
        let mut power: f64 = (0..d)
            .map(|k| input.joint_actuation[k] * x_dot[8 + k])
            .sum();
        for i in 0..model.n_bodies() {
            power += wrench_power(&input.body_wrenches[i], &state.y(i));
        }
        power += wrench_power(&input.base_wrench, &state.y(0));
        let error = (rate - power).abs() / (1.0 + power.abs());
        worst = worst.max(error);
        assert!(
            error < 1e-9,
            "trial {trial}: dE/dt {rate:e}, power {power:e}"
        );
    }
    println!("dE/dt against the inputs' power over 20 R/P trees: worst {worst:.1e}");
}
