//! Kinematics against finite differences of the forward kinematics: body velocities (5.6), the
//! body Jacobian (2.54)–(2.55), joint rates (2.58) and joint accelerations.

mod common;

use common::{ALL_KINDS, Rng, random_chain, random_input, random_state, random_tree};
use dq::DualQuaternion;
use nalgebra::{DMatrix, DVector, SMatrix};
use smm_dynamics::{
    JointType, Rk4, State, Workspace, body_jacobian, forward_dynamics, forward_kinematics,
    joint_rates, manipulability, set_body_velocities, state_derivative,
};

fn close(a: DualQuaternion, b: DualQuaternion, tol: f64) -> bool {
    (a - b).norm() <= tol * (1.0 + a.norm().max(b.norm()))
}

#[test]
fn body_velocities_and_jacobian_match_pose_derivatives() {
    let mut rng = Rng::new(21);
    for trial in 0..20 {
        let model = random_tree(&mut rng, 3 + trial % 6, &ALL_KINDS, 10.0);
        let mut ws = Workspace::new(&model);
        let mut state = random_state(&mut rng, &model, &mut ws);
        let rates: Vec<f64> = (0..model.dof()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        // Base at rest: every body moves by the joints alone (2.55).
        set_body_velocities(&model, &mut ws, &mut state, &DualQuaternion::ZERO, &rates);
        let pose_at = |h: f64, b: usize| {
            let mut s: State = state.clone();
            for (g, r) in s.gamma_mut().iter_mut().zip(&rates) {
                *g += h * r;
            }
            let mut w = Workspace::new(&model);
            forward_kinematics(&model, &mut w, &s);
            w.body_pose(b)
        };
        forward_kinematics(&model, &mut ws, &state);
        let mut jac = DMatrix::zeros(8, model.dof());
        for b in 0..model.n_bodies() {
            let h = 1e-6;
            let q_dot = (pose_at(h, b) - pose_at(-h, b)) / (2.0 * h);
            // (2.28): ω^{o_b} = 2 q* q̇
            let from_fd = ws.body_pose(b).conj() * q_dot * 2.0;
            assert!(
                close(state.y(b), from_fd, 1e-7),
                "trial {trial} body {b}: (5.6) vs pose derivative"
            );
            body_jacobian(&model, &ws, state.gamma(), b, &mut jac);
            let from_jac = DualQuaternion::from_vec8(
                &(jac.clone() * DVector::from_column_slice(&rates))
                    .fixed_rows::<8>(0)
                    .into_owned(),
            );
            assert!(
                close(state.y(b), from_jac, 1e-12),
                "trial {trial} body {b}: (2.55) vs (5.6)"
            );
        }
    }
}

#[test]
fn joint_rates_invert_the_screw_maps() {
    let mut rng = Rng::new(4);
    for _ in 0..20 {
        let model = random_tree(&mut rng, 7, &ALL_KINDS, 10.0);
        let mut ws = Workspace::new(&model);
        let mut state = random_state(&mut rng, &model, &mut ws);
        let rates: Vec<f64> = (0..model.dof()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let w_base = DualQuaternion::pure(rng.vector(0.5), rng.vector(0.5));
        set_body_velocities(&model, &mut ws, &mut state, &w_base, &rates);
        forward_kinematics(&model, &mut ws, &state);
        joint_rates(&model, &mut ws, &state);
        let gap = (ws.gamma_dot() - DVector::from_column_slice(&rates)).norm();
        assert!(gap < 1e-12, "(2.58) after (5.6): Γ̇ off by {gap:e}");
    }
}

#[test]
fn joint_accelerations_match_rate_differences() {
    let mut rng = Rng::new(9);
    for trial in 0..10 {
        let model = random_tree(&mut rng, 6, &ALL_KINDS, 10.0);
        let mut ws = Workspace::new(&model);
        let state = random_state(&mut rng, &model, &mut ws);
        let input = random_input(&mut rng, &model);
        forward_dynamics(&model, &mut ws, &state, &input).unwrap();
        let gamma_ddot = ws.gamma_ddot().clone();
        let rates_after = |h: f64| {
            let mut s = state.clone();
            let mut rk4 = Rk4::new(&model);
            let mut w = Workspace::new(&model);
            rk4.step(
                |_, s, dx| state_derivative(&model, &mut w, s, &input, dx),
                &mut s,
                0.0,
                h,
            )
            .unwrap();
            forward_kinematics(&model, &mut w, &s);
            joint_rates(&model, &mut w, &s);
            w.gamma_dot().clone()
        };
        let h = 1e-4;
        let fd = (rates_after(h) - rates_after(-h)) / (2.0 * h);
        let gap = (fd - &gamma_ddot).norm() / gamma_ddot.norm();
        assert!(
            gap < 1e-6,
            "trial {trial}: Γ̈ vs difference of Γ̇, relative gap {gap:e}"
        );
    }
}

#[test]
fn manipulability_is_the_jacobian_determinant_for_six_joints() {
    let mut rng = Rng::new(13);
    let model = random_chain(&mut rng, 7, &[JointType::Revolute], 10.0);
    let mut ws = Workspace::new(&model);
    let state = random_state(&mut rng, &model, &mut ws);
    forward_kinematics(&model, &mut ws, &state);
    let mut jac = DMatrix::zeros(8, 6);
    let leaf = (0..model.n_bodies())
        .rev()
        .find(|&b| model.is_ancestor(1, b))
        .unwrap_or(1);
    body_jacobian(&model, &ws, state.gamma(), leaf, &mut jac);
    let rows = [1, 2, 3, 5, 6, 7];
    let square = SMatrix::<f64, 6, 6>::from_fn(|r, c| jac[(rows[r], c)]);
    let w = manipulability(&jac);
    assert!(
        (w - square.determinant().abs()).abs() <= 1e-10 * (1.0 + w),
        "w = {w}, |det| = {}",
        square.determinant().abs()
    );
    // With fewer than 6 joints on the path the index vanishes.
    let short = DMatrix::from_fn(8, 6, |r, c| if c < 3 { jac[(r, c)] } else { 0.0 });
    assert!(manipulability(&short) < 1e-20 * (1.0 + w));
    assert!(w > 1e-6, "a random 6R chain is not singular: w = {w}");
}
