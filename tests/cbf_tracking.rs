//! The first 3 s of tracking the thesis's circle (Table 5.12) with the CLF-CBF-QP (4.48)–(4.53)
//! and the thesis's elbow and wrist barriers (4.39)–(4.40) with Table 5.15's parameters, from
//! Table 5.5's configuration on the faithful model: the barriers stay positive and the CLF
//! condition `V̇ ≤ −W` holds at every step where the QP returns δ = 0.
//!
//! Not yet the reproduction of Sec. 5.5.3: run longer, the faithful run diverges near
//! t ≈ 4.9 s (joint coordinates reach 1e6 and the QP then fails with `QpError::NoCandidate`);
//! see the issue tracker's notes.

mod common;

use nalgebra::DMatrix;
use smm_control::barrier::{THESIS_ELBOW_COORDINATE, THESIS_WRIST_COORDINATE};
use smm_control::{Allocator, Barrier, Circle, ClfCbfQp, ConstantPose, Reciprocal};
use smm_dynamics::{
    Input, Rk4, Workspace, body_jacobian, forward_kinematics, manipulability, state_derivative,
};

#[test]
fn thesis_circle_first_seconds_with_the_clf_cbf_qp() {
    let (model, _, mut state) = common::ur10e_at_rest();
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let (cart, hand) = (1, model.n_bodies() - 1);
    let base_ref = ConstantPose::new(ws.body_pose(cart)).unwrap();
    let circle = Circle::thesis();
    let elbow = Reciprocal::thesis_elbow(THESIS_ELBOW_COORDINATE);
    let wrist = Reciprocal::thesis_wrist(THESIS_WRIST_COORDINATE);
    let barriers: Vec<Box<dyn Barrier + Send>> = vec![Box::new(elbow), Box::new(wrist)];
    // p_δ = H_δ of Table 5.15.
    let qp = ClfCbfQp::new(7, 1e-5, barriers).unwrap();
    let mut tracker = common::thesis_tracker(&model, Allocator::Pseudoinverse).with_qp(qp);
    let mut input = Input::zero(&model);
    let mut rk4 = Rk4::new(&model);
    let mut jac = DMatrix::zeros(8, model.dof());
    let dt = 1e-3;
    let (mut h_e_min, mut h_w_min, mut w_min) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let (mut worst_clf, mut relaxed) = (f64::NEG_INFINITY, 0);
    let steps = 3_000;
    for n in 0..steps {
        let t = n as f64 * dt;
        tracker.step(&model, &state, t, &base_ref, &circle).unwrap();
        tracker.apply(&mut input);
        let report = tracker.qp().and_then(|q| q.report()).unwrap();
        if report.delta.abs() < 1e-9 {
            worst_clf = worst_clf.max(tracker.clf_margin());
        } else {
            relaxed += 1;
        }
        h_e_min = h_e_min.min(elbow.h(state.gamma()));
        h_w_min = h_w_min.min(wrist.h(state.gamma()));
        if n % 50 == 0 {
            forward_kinematics(&model, &mut ws, &state);
            body_jacobian(&model, &ws, state.gamma(), hand, &mut jac);
            w_min = w_min.min(manipulability(&jac));
        }
        rk4.step(
            |_, s, dx| state_derivative(&model, &mut ws, s, &input, dx),
            &mut state,
            t,
            dt,
        )
        .unwrap();
    }
    println!(
        "CLF-CBF-QP: min h_e {h_e_min:.3e}, min h_w {h_w_min:.3e}, min w {w_min:.3e}, \
         worst V̇+W at δ=0 {worst_clf:.1e}, relaxed steps {relaxed}/{steps}"
    );
    assert!(h_e_min > 0.0 && h_w_min > 0.0, "a barrier reached zero");
    assert!(
        worst_clf <= 1e-8,
        "V̇ > −W by {worst_clf:e} at a step with δ = 0"
    );
}
