//! What a control-rate run reuses from one computation to the next, and the proof that it
//! changes nothing: the QP's previous active set (Clarabel runs only when it changes) and the
//! controller's factorization of the dynamics at the control instant (RK4's first stage).

mod common;

use std::path::Path;
use std::sync::atomic::AtomicBool;

use nalgebra::DVector;
use smm::run::simulate;
use smm::sample::Sample;
use smm::scenario::parse_scenario;
use smm::summary::Summary;
use smm_control::settings::AllocationSettings;
use smm_control::{Circle, ConstantPose, Linearization};
use smm_dynamics::{Input, Workspace, forward_kinematics, project_velocities, state_derivative};
use smm_testkit::SplitMix64;

/// `scenarios/tracking_cbf.toml` (the recommended CLF-CBF-QP) for `seconds`, the QP's
/// active-set reuse on or off; every sample and the summary.
fn tracking_cbf(seconds: f64, reuse: bool) -> (Vec<Sample>, Summary) {
    let text = std::fs::read_to_string("scenarios/tracking_cbf.toml").unwrap();
    let text = text.replace(
        "\nmethod = \"qp\"",
        &format!("\nmethod = \"qp\"\nreuse_active_set = {reuse}"),
    );
    assert!(
        text.contains("reuse_active_set"),
        "the allocation's method line moved"
    );
    let mut scenario = parse_scenario(&text, "tracking_cbf", Path::new("scenarios")).unwrap();
    scenario.duration = seconds;
    let mut samples = Vec::new();
    let out = simulate(
        &scenario,
        &AtomicBool::new(false),
        &mut |s| {
            samples.push(s.clone());
            Ok(())
        },
        &mut |_| {},
    );
    assert!(out.error.is_none(), "{:?}", out.error);
    (samples, out.summary)
}

fn max_difference<'a>(a: impl Iterator<Item = &'a f64>, b: impl Iterator<Item = &'a f64>) -> f64 {
    a.zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn reusing_the_qp_active_set_leaves_the_closed_loop_unchanged() {
    // The whole run: the CLF is relaxed (δ > 0) and the active set changes between 18.8 and
    // 36 s.
    let (on, summary_on) = tracking_cbf(40.0, true);
    let (off, summary_off) = tracking_cbf(40.0, false);
    assert_eq!(on.len(), off.len());
    let (mut gamma, mut actuation, mut barrier) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (a, b) in on.iter().zip(&off) {
        gamma = gamma.max(max_difference(a.gamma.iter(), b.gamma.iter()));
        actuation = actuation.max(max_difference(
            a.joint_actuation.iter(),
            b.joint_actuation.iter(),
        ));
        for (ha, hb) in a.barriers.iter().zip(&b.barriers) {
            barrier = barrier.max((ha.h - hb.h).abs());
        }
    }
    let steps = summary_on.steps;
    println!(
        "reuse on / off over 40 s: max |ΔΓ| {gamma:.1e} rad, max |Δτ| {actuation:.1e}, max |Δh| \
         {barrier:.1e}; Clarabel ran at {} / {} of {steps} steps, δ > 0 at {} / {}",
        summary_on.qp_clarabel,
        summary_off.qp_clarabel,
        summary_on.qp_relaxed,
        summary_off.qp_relaxed
    );
    // Both answer the same QPs exactly (the KKT solve on the same active set), so the runs
    // differ by round-off only.
    assert!(gamma < 1e-9, "{gamma:e}");
    assert!(actuation < 1e-6, "{actuation:e}");
    assert!(barrier < 1e-9, "{barrier:e}");
    assert_eq!(summary_on.qp_relaxed, summary_off.qp_relaxed);
    assert!(
        summary_on.qp_relaxed > 1000,
        "the run exercises the relaxed CLF"
    );
    assert_eq!(
        summary_off.qp_clarabel, steps,
        "reuse off: Clarabel at every step"
    );
    assert!(
        (summary_on.qp_clarabel as f64) < 0.05 * steps as f64,
        "Clarabel at {} of {steps} steps",
        summary_on.qp_clarabel
    );
}

#[test]
fn the_controller_factorization_gives_the_state_equation_at_its_state() {
    let (model, _, mut state) = common::ur10e_at_rest();
    let mut rng = SplitMix64::new(96);
    // Nonzero velocities, so that every velocity-product term counts.
    let mut ws = Workspace::new(&model);
    for i in 0..model.n_bodies() {
        let w = dq::Vector6::from_fn(|_, _| rng.range(-0.3, 0.3));
        state.set_y(i, &dq::DualQuaternion::from_vec6(&w));
    }
    project_velocities(&model, &mut ws, &mut state);
    let mut tracker = common::thesis_tracker(&model, AllocationSettings::Pseudoinverse);
    forward_kinematics(&model, &mut ws, &state);
    let base_ref = ConstantPose::new(ws.body_pose(1)).unwrap();
    tracker
        .step(&model, &state, 0.0, &base_ref, &Circle::thesis())
        .unwrap();
    // Any input, with exogenous wrenches on every body and on the base.
    let mut input = Input::zero(&model);
    for u in input.joint_actuation.iter_mut() {
        *u = rng.range(-2.0, 2.0);
    }
    for w in input.body_wrenches.iter_mut() {
        *w = dq::DualQuaternion::from_vec6(&dq::Vector6::from_fn(|_, _| rng.range(-1.0, 1.0)));
    }
    input.base_wrench =
        dq::DualQuaternion::from_vec6(&dq::Vector6::from_fn(|_, _| rng.range(-1.0, 1.0)));
    let n = model.state_len();
    let (mut reused, mut direct) = (DVector::zeros(n), DVector::zeros(n));
    let lin: &mut Linearization = tracker.linearization_mut();
    assert!(
        lin.state_derivative(&model, &state, &input, &mut reused)
            .unwrap()
    );
    state_derivative(&model, &mut ws, &state, &input, &mut direct).unwrap();
    assert_eq!(reused, direct, "the same factorization, the same solve");
    // At any other state it refuses, and writes nothing.
    let mut moved = state.clone();
    moved.gamma_mut()[3] += 1e-12;
    let mut untouched = DVector::from_element(n, 7.0);
    assert!(
        !lin.state_derivative(&model, &moved, &input, &mut untouched)
            .unwrap()
    );
    assert!(untouched.iter().all(|&v| v == 7.0));
}
