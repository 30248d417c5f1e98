//! Torque bounds `|ũ_j| ≤ τ_j` in the CLF-CBF-QP (the thesis's future work on actuator
//! limits): the first 3 s of the thesis's circle (Table 5.12) with the thesis's elbow and wrist
//! barriers (Table 5.15) and bounds tight enough to bind, from Table 5.5's configuration.
//! Every command respects the bounds whenever the QP did not fall back to a block of leading
//! rows, the bounds do bind, and the barriers stay positive.

mod common;

use std::collections::BTreeMap;

use smm_control::controller::Tracking;
use smm_control::settings::{AllocationSettings, QpSettings};
use smm_control::thesis;
use smm_control::{
    Barrier, Circle, ClfCbfQp, ClosedLoop, ConstantPose, ControlError, Integrator, QpSource,
    Reciprocal,
};
use smm_dynamics::{Workspace, forward_kinematics};

fn thesis_barriers() -> Vec<Box<dyn Barrier + Send>> {
    vec![
        Box::new(Reciprocal::thesis_elbow(thesis::ELBOW_COORDINATE)),
        Box::new(Reciprocal::thesis_wrist(thesis::WRIST_COORDINATE)),
    ]
}

/// Unbounded, the first 3 s peak at |ũ| ≈ [5.9, 5.2, 1.6, 1.65, 0.12, 0.05, 0] (N, N·m):
/// these bounds cut the rail, the pan, the lift and the elbow.
const BOUNDS: [f64; 7] = [3.0, 3.0, 1.0, 1.0, 0.2, 0.1, 0.1];

#[test]
fn thesis_circle_with_torque_bounds_respects_them() {
    let (model, _, state) = common::ur10e_at_rest();
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let cart = 1;
    let base_ref = ConstantPose::new(ws.body_pose(cart)).unwrap();
    let elbow = Reciprocal::thesis_elbow(thesis::ELBOW_COORDINATE);
    let wrist = Reciprocal::thesis_wrist(thesis::WRIST_COORDINATE);
    // Table 5.15's QP (the elbow and wrist barriers) with the bounds.
    let bounded = QpSettings {
        torque_bounds: Some(BOUNDS.to_vec()),
        ..QpSettings::default()
    };
    let tracker = common::thesis_tracker(&model, AllocationSettings::Qp(bounded));
    let qp = tracker.qp().unwrap();
    assert_eq!(qp.problem().rows(), 17);
    assert_eq!(qp.first_torque_bound_row(), 3);
    let dt = 1e-3;
    let controller = Tracking::new(tracker, Box::new(base_ref), Box::new(Circle::thesis()));
    let mut closed = ClosedLoop::new(model.clone(), state, Integrator::Rk4 { step: dt })
        .with_controller(Box::new(controller), 1.0 / dt)
        .unwrap();
    let steps = 3_000;
    let (mut h_e_min, mut h_w_min) = (f64::INFINITY, f64::INFINITY);
    let mut sources: BTreeMap<String, usize> = BTreeMap::new();
    let (mut worst_excess, mut active_steps, mut active_per_joint) =
        (f64::NEG_INFINITY, 0, [0usize; 7]);
    let mut fallback_steps = 0;
    for _ in 0..steps {
        let t = closed.time();
        closed.control().unwrap();
        let command = closed
            .controller()
            .and_then(|c| c.tracker())
            .unwrap()
            .command();
        let report = command.qp.unwrap();
        *sources.entry(format!("{:?}", report.source)).or_default() += 1;
        if let QpSource::LeadingRows { .. } = report.source {
            fallback_steps += 1;
        } else {
            let mut active = false;
            for (j, (&u, &tau)) in command.u.iter().zip(&BOUNDS).enumerate() {
                let excess = u.abs() - tau;
                worst_excess = worst_excess.max(excess);
                assert!(
                    excess <= 1e-9,
                    "t = {t:.3}: |ũ_{j}| = {} > τ = {tau} ({:?})",
                    u.abs(),
                    report.source
                );
                if excess > -1e-9 {
                    active = true;
                    active_per_joint[j] += 1;
                }
            }
            active_steps += usize::from(active);
        }
        h_e_min = h_e_min.min(elbow.h(closed.state().gamma()));
        h_w_min = h_w_min.min(wrist.h(closed.state().gamma()));
        let next = closed.next_control_time();
        closed.advance_to(next, &mut |_| false).unwrap();
    }
    let tracker = closed.controller().and_then(|c| c.tracker()).unwrap();
    let [base_error, hand_error] = *tracker.errors();
    println!(
        "torque bounds {BOUNDS:?}: a bound active at {active_steps}/{steps} steps (per joint \
         {active_per_joint:?}), worst |ũ_j| − τ_j {worst_excess:.1e}, leading-rows fallbacks \
         {fallback_steps}, sources {sources:?}; min h_e {h_e_min:.3e}, min h_w {h_w_min:.3e}; \
         at 3 s the end effector is {:.2e} m and the cart {:.2e} m off",
        hand_error.position(),
        base_error.position()
    );
    assert!(h_e_min > 0.0 && h_w_min > 0.0, "a barrier reached zero");
    assert!(
        active_steps >= 10,
        "the bounds should bind: {active_steps} steps"
    );
}

#[test]
fn torque_bounds_are_checked() {
    let qp = || ClfCbfQp::new(7, 1e-5, thesis_barriers()).unwrap();
    let settings = |r: Result<ClfCbfQp, ControlError>| matches!(r, Err(ControlError::Settings(_)));
    assert!(settings(qp().with_torque_bounds(&[1.0; 6])));
    assert!(settings(qp().with_torque_bounds(&[1.0; 8])));
    for bad in [0.0, -1.0, f64::INFINITY, f64::NAN] {
        let mut bounds = [1.0; 7];
        bounds[4] = bad;
        assert!(settings(qp().with_torque_bounds(&bounds)), "{bad}");
    }
    // 1 + 2 barriers + 2·9 = 21 rows > MAX_ROWS.
    let nine = ClfCbfQp::new(9, 1e-5, thesis_barriers()).unwrap();
    assert!(matches!(
        nine.with_torque_bounds(&[1.0; 9]),
        Err(ControlError::Qp(smm_control::QpError::Size {
            rows: 21,
            ..
        }))
    ));
    let bounded = qp().with_torque_bounds(&[2.0; 7]).unwrap();
    assert_eq!(bounded.torque_bounds(), &[2.0; 7]);
    assert_eq!(bounded.problem().rows(), 17);
    assert!(qp().torque_bounds().is_empty());
}
