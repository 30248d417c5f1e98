//! The weight β of a tracked body's task (`[control.tracker] base_gains.weight`,
//! `TrackingGains::weight`): the allocation solves the weighted rows of `E ũ = b` (3.104), so a
//! tall `E` (the thesis's arm without its rail, 12 × 6) is solved in the weighted least-squares
//! sense, checked against a QR solve of the weighted rows; a square `E` solved exactly is
//! unchanged; and on the thesis circle with a wrist margin that binds, a lighter cart lets the
//! hand track: the hand's error falls and the cart's grows as β falls. The figure
//! `task_sigma_min` is the σ_min of the unweighted `E`, checked against the pseudoinverse's own
//! SVD.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use nalgebra::DMatrix;
use smm::run::simulate;
use smm::scenario::{Controller, Override, Scenario, load_scenario};
use smm_control::settings::TrackerSettings;
use smm_control::{ConstantPose, PoseTracker, Reference};
use smm_dynamics::{State, forward_kinematics};

fn load(name: &str) -> Scenario {
    load_scenario(Path::new(&format!("scenarios/{name}"))).expect("a bundled scenario")
}

fn with(s: &Scenario, overrides: &[(&str, toml::Value)]) -> Scenario {
    let o: Vec<Override> = overrides
        .iter()
        .map(|(k, v)| Override::new(*k, v.clone()))
        .collect();
    s.with_overrides(&o).expect("valid overrides")
}

fn tracker_settings(s: &Scenario) -> TrackerSettings {
    match &s.control.as_ref().unwrap().controller {
        Controller::Tracking(t) => t.tracker.clone(),
        other => panic!("{other:?}"),
    }
}

/// One step of the tracker of `settings` at `state`, both bodies asked to be `offset` from
/// their poses there (so that b ≠ 0).
fn stepped(s: &Scenario, settings: &TrackerSettings, state: &State) -> PoseTracker {
    let model = &s.model.model;
    let mut ws = smm_dynamics::Workspace::new(model);
    forward_kinematics(model, &mut ws, state);
    let moved = |body: usize| {
        let shift = dq::DualQuaternion::from_rotation_translation_reference(
            dq::Quaternion::from_axis_angle(
                nalgebra::Vector3::new(0.3, -0.2, 0.9).normalize(),
                0.05,
            ),
            nalgebra::Vector3::new(0.01, -0.02, 0.015),
        );
        ConstantPose::new(shift * ws.body_pose(body)).unwrap()
    };
    let (base, hand) = (moved(settings.base), moved(settings.end_effector));
    let mut tracker = PoseTracker::from_settings(model, settings).expect("valid settings");
    tracker
        .step(model, state, 0.0, &base as &dyn Reference, &hand)
        .expect("a step");
    tracker
}

/// The accuracy of the pseudoinverse, which solves through the eigen-decomposition of `EᵀE`:
/// relative errors up to about `cond(E)² ε` (the factor 10 for the sums).
fn through_the_gram_matrix(e: &DMatrix<f64>) -> f64 {
    let sigma = e.clone().singular_values();
    10.0 * (sigma.max() / sigma.min()).powi(2) * f64::EPSILON
}

fn initial(s: &Scenario) -> State {
    smm::run::initial_state(s)
}

#[test]
fn a_tall_e_is_solved_in_the_weighted_least_squares_sense() {
    // The six arm joints without the rail: the cart's one free direction (along the rail)
    // and the hand's six compete for six inputs (with the rail, E is 12 × 7 but its rank-7
    // rows can all be met, and the weight changes nothing).
    let s = load("tracking_pinv.toml");
    let state = initial(&s);
    let mut unit = tracker_settings(&s);
    unit.actuators.remove(0);
    let one = stepped(&s, &unit, &state);
    let (e, b) = (one.task_matrix().clone(), one.task_rhs().clone());
    assert_eq!(e.shape(), (12, 6), "E is tall");
    for beta in [0.3, 0.05] {
        let mut settings = unit.clone();
        settings.base_gains.weight = beta;
        let weighted = stepped(&s, &settings, &state);
        // min |W (E ũ − b)| by the QR factorization of W E (not the eigen-decomposition of
        // EᵀE that the pseudoinverse uses).
        let w = DMatrix::from_fn(12, 12, |i, j| match (i == j, i < 6) {
            (false, _) => 0.0,
            (true, true) => beta,
            (true, false) => 1.0,
        });
        let qr = (&w * &e).qr();
        let expected = qr
            .r()
            .solve_upper_triangular(&(qr.q().transpose() * &w * &b))
            .expect("W E has full column rank");
        let u = &weighted.command().u;
        let gap = (u - &expected).norm() / expected.norm();
        let tolerance = through_the_gram_matrix(weighted.task_matrix());
        assert!(
            gap < tolerance,
            "β = {beta}: ũ off the weighted solution by {gap:e} (tolerance {tolerance:e})"
        );
        // A different answer from the unweighted one: the weight is not ignored.
        let moved = (u - &one.command().u).norm() / expected.norm();
        assert!(moved > 1e-3, "β = {beta}: ũ moved by {moved:e} only");
    }
}

#[test]
fn a_square_e_solved_exactly_is_unchanged_by_the_weight() {
    let s = load("two_arm_tracking.toml");
    let state = initial(&s);
    let unit = tracker_settings(&s);
    let one = stepped(&s, &unit, &state);
    assert_eq!(one.task_matrix().shape(), (12, 12));
    let mut settings = unit.clone();
    settings.base_gains.weight = 0.1;
    settings.end_effector_gains.weight = 3.0;
    let weighted = stepped(&s, &settings, &state);
    let gap = (&weighted.command().u - &one.command().u).norm() / one.command().u.norm();
    let tolerance = through_the_gram_matrix(one.task_matrix())
        .max(through_the_gram_matrix(weighted.task_matrix()));
    assert!(
        gap < tolerance,
        "ũ changed by {gap:e} (tolerance {tolerance:e})"
    );
    // Both solve E ũ = b exactly: the CLF row (4.47) is met with equality, weighted or not.
    for t in [&one, &weighted] {
        assert!(t.clf_margin().abs() < 1e-9 * t.lyapunov().max(1.0));
    }
}

#[test]
fn task_sigma_min_is_the_unweighted_e_s() {
    let s = with(
        &load("tracking_pinv.toml"),
        &[
            ("duration", 0.02.into()),
            ("control.tracker.base_gains.weight", 0.2.into()),
        ],
    );
    let mut samples = Vec::new();
    let out = simulate(
        &s,
        &AtomicBool::new(false),
        &mut |sample| {
            samples.push(sample.task_sigma_min.expect("a tracker runs"));
            Ok(())
        },
        &mut |_| {},
    );
    assert_eq!(out.summary.outcome, "completed");
    let min = samples.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(out.summary.task_sigma_min, Some(min));
    // At t = 0, the unweighted tracker's own SVD (the pseudoinverse's) at the same state.
    let mut settings = tracker_settings(&s);
    settings.base_gains.weight = 1.0;
    let own = stepped(&s, &settings, &initial(&s)).smallest_singular_value();
    let gap = (samples[0] - own).abs() / own;
    assert!(gap < 1e-10, "σ_min {} against {own} ({gap:e})", samples[0]);
}

#[test]
fn a_lighter_cart_lets_the_hand_keep_to_the_circle_at_a_binding_wrist_margin() {
    // Issue 17's case: the thesis's wrist barrier replaced by an exponential one on sin²Γ6
    // with h_min = sin²(0.1); at β = 1 the margin holds the hand off the circle.
    // λ = 2 /s: k1 = 2λ, k0 = λ².
    let wrist = toml::toml! {
        name = "wrist"
        function = { type = "wrist", index = "wrist_2" }
        condition = { type = "exponential", h_min = 0.009966711079379185, k1 = 4.0, k0 = 4.0 }
    };
    let base = with(
        &load("tracking_cbf.toml"),
        &[(
            "control.tracker.allocation.barriers",
            toml::Value::Array(vec![toml::Value::Table(wrist)]),
        )],
    );
    let mut last: Option<(f64, f64)> = None;
    for beta in [1.0, 0.1, 0.01] {
        let s = with(&base, &[("control.tracker.base_gains.weight", beta.into())]);
        let mut cart_error: f64 = 0.0;
        let out = simulate(
            &s,
            &AtomicBool::new(false),
            &mut |sample| {
                cart_error = sample.tracking.as_ref().unwrap().position_error[0];
                Ok(())
            },
            &mut |_| {},
        );
        assert_eq!(out.summary.outcome, "completed", "β = {beta}");
        let h_min = out.summary.barrier_min[0].1;
        assert!(
            h_min >= 0.009966711079379185 * (1.0 - 1e-5),
            "β = {beta}: h {h_min}"
        );
        let hand = out.summary.position_error_final.unwrap();
        if let Some((hand_before, cart_before)) = last {
            assert!(
                hand < 0.5 * hand_before,
                "β = {beta}: hand {hand} after {hand_before}"
            );
            assert!(
                cart_error > cart_before,
                "β = {beta}: cart {cart_error} after {cart_before}"
            );
        }
        last = Some((hand, cart_error));
    }
}

#[test]
fn a_weight_must_be_positive_and_belongs_to_the_tracked_bodies() {
    let refused = |name: &str, key: &str, value: f64| {
        load(name)
            .with_overrides(&[Override::new(key, value)])
            .unwrap_err()
            .to_string()
    };
    let m = refused(
        "tracking_cbf.toml",
        "control.tracker.base_gains.weight",
        0.0,
    );
    assert!(
        m.contains("base_gains: tracking gains") && m.contains("weight = 0)"),
        "{m}"
    );
    let m = refused(
        "tracking_cbf.toml",
        "control.tracker.end_effector_gains.weight",
        f64::NAN,
    );
    assert!(m.contains("end_effector_gains.weight"), "{m}");
    let m = refused(
        "relocate_and_track_cbf.toml",
        "control.maneuver.base.weight",
        0.5,
    );
    assert!(m.contains("belongs to the tracked bodies"), "{m}");
}
