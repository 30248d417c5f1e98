//! The dynamics API beside forward dynamics, on random trees of every joint type: inverse
//! dynamics inverts forward dynamics (actuation, base wrench and reactions); the mass matrix and
//! nonlinear effects give back forward dynamics' accelerations (`M ν̇ + c = Q`) and the kinetic
//! energy (2.72); the momentum map gives the dual momentum (2.71); the generalized Jacobian
//! gives the end-effector velocity along a momentum-conserving motion, by finite differences.

mod common;

use common::{
    ALL_KINDS, Rng, assert_inverse_dynamics_inverts, generalized_acceleration, random_input,
    random_state, random_tree,
};
use dq::DualQuaternion;
use nalgebra::{DMatrix, DVector, Vector3};
use smm_dynamics::diagnostics::{center_of_mass, dual_momentum, kinetic_energy};
use smm_dynamics::{
    DynamicsError, Input, Model, Rk4, State, Workspace, forward_dynamics, forward_kinematics,
    generalized_forces, generalized_jacobian, inverse_dynamics, joint_rates, joint_reactions,
    mass_matrix, momentum_matrix, nonlinear_effects, set_body_velocities, state_derivative,
};
use smm_testkit::relative_gap;

/// `ν = [v_b, ω_b, Γ̇]` of `state` (needs nothing evaluated).
fn generalized_velocity(model: &Model, ws: &mut Workspace, state: &State) -> DVector<f64> {
    forward_kinematics(model, ws, state);
    joint_rates(model, ws, state);
    let w = state.y(0);
    let mut nu = DVector::zeros(6 + model.dof());
    nu.fixed_rows_mut::<3>(0).copy_from(&w.d.vector());
    nu.fixed_rows_mut::<3>(3).copy_from(&w.r.vector());
    nu.rows_mut(6, model.dof()).copy_from(ws.gamma_dot());
    nu
}

#[test]
fn inverse_dynamics_inverts_forward_dynamics_with_its_reactions() {
    let mut rng = Rng::new(41);
    for trial in 0..30 {
        let base_mass = rng.uniform(5.0, 500.0);
        let model = random_tree(&mut rng, 2 + trial % 10, &ALL_KINDS, base_mass);
        let mut ws = Workspace::new(&model);
        let state = random_state(&mut rng, &model, &mut ws);
        let input = random_input(&mut rng, &model);
        forward_dynamics(&model, &mut ws, &state, &input).unwrap();
        let actuation = input.joint_actuation.as_slice();
        let what = format!("trial {trial}");
        assert_inverse_dynamics_inverts(&model, &mut ws, &state, &input, actuation, &what);
    }
}

#[test]
fn mass_matrix_and_nonlinear_effects_give_forward_dynamics_and_energy() {
    let mut rng = Rng::new(43);
    for trial in 0..30 {
        let base_mass = rng.uniform(5.0, 500.0);
        let model = random_tree(&mut rng, 2 + trial % 10, &ALL_KINDS, base_mass);
        let n = 6 + model.dof();
        let mut ws = Workspace::new(&model);
        let state = random_state(&mut rng, &model, &mut ws);
        let input = random_input(&mut rng, &model);
        let mut m = DMatrix::zeros(n, n);
        mass_matrix(&model, &mut ws, &state, &mut m).unwrap();
        assert!(
            (&m - m.transpose()).norm() <= 1e-12 * m.norm(),
            "trial {trial}: M not symmetric"
        );
        assert!(m.clone().cholesky().is_some(), "trial {trial}: M not SPD");
        let nu = generalized_velocity(&model, &mut ws, &state);
        let energy = 0.5 * nu.dot(&(&m * &nu));
        let expected = kinetic_energy(&model, &state);
        assert!(
            (energy - expected).abs() <= 1e-10 * expected,
            "trial {trial}: ½ νᵀ M ν = {energy}, kinetic energy {expected}"
        );
        let mut c = DVector::zeros(n);
        nonlinear_effects(&model, &mut ws, &state, &input.body_wrenches, &mut c).unwrap();
        let mut q = DVector::zeros(n);
        generalized_forces(&model, &state, &input, &mut q).unwrap();
        forward_dynamics(&model, &mut ws, &state, &input).unwrap();
        let lhs = &m * generalized_acceleration(&model, &ws) + &c;
        assert!(
            relative_gap(lhs.as_slice(), q.as_slice()) < 1e-10,
            "trial {trial}: M ν̇ + c ≠ Q"
        );
    }
}

#[test]
fn momentum_matrix_gives_the_dual_momentum() {
    let mut rng = Rng::new(47);
    for trial in 0..30 {
        let base_mass = rng.uniform(5.0, 500.0);
        let model = random_tree(&mut rng, 2 + trial % 10, &ALL_KINDS, base_mass);
        let mut ws = Workspace::new(&model);
        let state = random_state(&mut rng, &model, &mut ws);
        let mut a = DMatrix::zeros(6, 6 + model.dof());
        momentum_matrix(&model, &mut ws, &state, &mut a).unwrap();
        let h = &a * generalized_velocity(&model, &mut ws, &state);
        // The dual momentum is about the inertial origin: L_O = L_c + c × p.
        forward_kinematics(&model, &mut ws, &state);
        let (expected, c) = (
            dual_momentum(&model, &ws, &state),
            center_of_mass(&model, &ws),
        );
        let p = Vector3::new(h[0], h[1], h[2]);
        let l = Vector3::new(h[3], h[4], h[5]) + c.cross(&p);
        let ours = DualQuaternion::pure(p, l);
        assert!(
            (ours - expected).norm() <= 1e-10 * expected.norm(),
            "trial {trial}: A ν = {ours:?}, dual momentum {expected:?}"
        );
    }
}

/// The state at `gamma`, `gamma_dot` whose base moves so that the momentum is zero.
fn zero_momentum_state(model: &Model, ws: &mut Workspace, state: &mut State, gamma_dot: &[f64]) {
    set_body_velocities(model, ws, state, &DualQuaternion::ZERO, gamma_dot);
    let mut a = DMatrix::zeros(6, 6 + model.dof());
    momentum_matrix(model, ws, state, &mut a).unwrap();
    let a_b = a.columns(0, 6).into_owned();
    let rhs = -(a.columns(6, model.dof()) * DVector::from_column_slice(gamma_dot));
    let nu_b = a_b.lu().solve(&rhs).unwrap();
    let w_base = DualQuaternion::pure(
        Vector3::new(nu_b[3], nu_b[4], nu_b[5]),
        Vector3::new(nu_b[0], nu_b[1], nu_b[2]),
    );
    set_body_velocities(model, ws, state, &w_base, gamma_dot);
}

#[test]
fn generalized_jacobian_predicts_the_motion_of_a_free_floating_robot() {
    let mut rng = Rng::new(53);
    for trial in 0..12 {
        let base_mass = rng.uniform(5.0, 50.0);
        let model = random_tree(&mut rng, 3 + trial % 8, &ALL_KINDS, base_mass);
        let mut ws = Workspace::new(&model);
        let mut state = random_state(&mut rng, &model, &mut ws);
        let rates: Vec<f64> = (0..model.dof()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        zero_momentum_state(&model, &mut ws, &mut state, &rates);
        forward_kinematics(&model, &mut ws, &state);
        let h0 = dual_momentum(&model, &ws, &state);
        assert!(h0.norm() < 1e-12, "trial {trial}: momentum {h0:?}");
        // Internal actuation only: the momentum stays zero along the motion.
        let mut input = Input::zero(&model);
        input.joint_actuation = DVector::from_fn(model.dof(), |_, _| rng.uniform(-2.0, 2.0));
        let body = model.n_bodies() - 1;
        let (h, steps) = (1e-4, 200);
        let mut rk4 = Rk4::new(&model);
        let mut f_ws = Workspace::new(&model);
        let mut poses = Vec::new();
        let mut mid = state.clone();
        for k in 0..=steps {
            forward_kinematics(&model, &mut ws, &state);
            poses.push(ws.body_pose(body));
            if k == steps / 2 {
                mid = state.clone();
            }
            if k < steps {
                rk4.step(
                    |_, s, dx| state_derivative(&model, &mut f_ws, s, &input, dx),
                    &mut state,
                    0.0,
                    h,
                )
                .unwrap();
            }
        }
        // The body's dual velocity by central differences of its pose, q̇ = ½ q ω (2.28).
        let (before, at, after) = (poses[steps / 2 - 1], poses[steps / 2], poses[steps / 2 + 1]);
        let q_dot = (after - before) * (1.0 / (2.0 * h));
        let fd = (at.conj() * q_dot * 2.0).to_vec6();
        let mut jac = DMatrix::zeros(6, model.dof());
        generalized_jacobian(&model, &mut ws, &mid, body, &mut jac).unwrap();
        joint_rates(&model, &mut ws, &mid);
        let predicted = &jac * ws.gamma_dot();
        let gap = relative_gap(predicted.as_slice(), fd.as_slice());
        assert!(gap < 1e-6, "trial {trial}: J* Γ̇ off by {gap:e}");
        let direct = relative_gap(mid.y(body).to_vec6().as_slice(), fd.as_slice());
        assert!(
            direct < 1e-6,
            "trial {trial}: the state's own velocity off by {direct:e}"
        );
    }
}

#[test]
fn the_api_refuses_buffers_of_the_wrong_size() {
    let mut rng = Rng::new(59);
    let model = random_tree(&mut rng, 4, &ALL_KINDS, 10.0);
    let mut ws = Workspace::new(&model);
    let state = random_state(&mut rng, &model, &mut ws);
    let n = 6 + model.dof();
    let wrong = |r: Result<(), DynamicsError>| matches!(r, Err(DynamicsError::Length { .. }));
    assert!(wrong(mass_matrix(
        &model,
        &mut ws,
        &state,
        &mut DMatrix::zeros(n, n - 1)
    )));
    assert!(wrong(momentum_matrix(
        &model,
        &mut ws,
        &state,
        &mut DMatrix::zeros(5, n)
    )));
    assert!(wrong(generalized_jacobian(
        &model,
        &mut ws,
        &state,
        model.n_bodies(),
        &mut DMatrix::zeros(6, model.dof())
    )));
    assert!(wrong(joint_reactions(&model, &ws, &mut [0.0; 1])));
    let zero = vec![DualQuaternion::ZERO; model.n_bodies()];
    let mut tau = vec![0.0; model.dof()];
    let short = vec![0.0; model.dof() - 1];
    assert!(matches!(
        inverse_dynamics(
            &model,
            &mut ws,
            &state,
            &DualQuaternion::ZERO,
            &short,
            &zero,
            &mut tau
        ),
        Err(DynamicsError::Length { .. })
    ));
    let mut bad = vec![0.0; model.dof()];
    bad[0] = f64::NAN;
    assert!(matches!(
        inverse_dynamics(
            &model,
            &mut ws,
            &state,
            &DualQuaternion::ZERO,
            &bad,
            &zero,
            &mut tau
        ),
        Err(DynamicsError::NonFinite { .. })
    ));
}
