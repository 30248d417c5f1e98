//! Heap allocations of a `PoseTracker::step` with the CLF-CBF-QP on the thesis model: our code
//! makes none, Clarabel's update + solve makes its own; a counting global allocator
//! (thread-local count) counts them. (`control_no_alloc.rs` proves the steps without a QP make
//! none.)

mod common;

use smm_control::ConstantPose;
use smm_control::settings::AllocationSettings;
use smm_dynamics::{Workspace, forward_kinematics};
use smm_testkit::allocations_in;

#[global_allocator]
static GLOBAL: smm_testkit::Counting = smm_testkit::Counting;

/// With the CLF-CBF-QP, our code still allocates nothing; Clarabel's update + solve makes its
/// own (its timers): counted here along 200 steps of the thesis circle, with and without
/// torque bounds, against 0 for the pseudoinverse on the same states. With the reuse of the
/// previous active set (the default) Clarabel runs only where the set changes; without it,
/// at every step: exactly one allocation per step.
#[test]
fn pose_tracker_step_with_the_qp_allocates_at_most_once() {
    use smm_control::controller::Tracking;
    use smm_control::settings::QpSettings;
    use smm_control::{Circle, ClosedLoop, Integrator};

    let (model, _, start) = common::ur10e_at_rest();
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &start);
    let cart = ws.body_pose(1);
    // Table 5.15's QP: the elbow and wrist barriers, p_δ = 10⁻⁵.
    let qp = QpSettings::default();
    let no_reuse = QpSettings {
        reuse_active_set: false,
        ..QpSettings::default()
    };
    let bounded = QpSettings {
        torque_bounds: Some(vec![3.0, 3.0, 1.0, 1.0, 0.2, 0.1, 0.1]),
        ..QpSettings::default()
    };
    let steps = 200;
    let mut counts = Vec::new();
    for (name, allocation) in [
        ("pinv", AllocationSettings::Pseudoinverse),
        ("qp", AllocationSettings::Qp(qp)),
        ("qp, reuse off", AllocationSettings::Qp(no_reuse)),
        ("qp + torque bounds", AllocationSettings::Qp(bounded)),
    ] {
        let tracker = common::thesis_tracker(&model, allocation);
        let references = (ConstantPose::new(cart).unwrap(), Circle::thesis());
        let controller = Tracking::new(tracker, Box::new(references.0), Box::new(references.1));
        let dt = 1e-3;
        let mut closed =
            ClosedLoop::new(model.clone(), start.clone(), Integrator::Rk4 { step: dt })
                .with_controller(Box::new(controller), 1.0 / dt)
                .unwrap();
        // The first period sets up whatever a solver sets up lazily.
        closed.step(dt).unwrap();
        let (mut total, mut worst) = (0, 0);
        for _ in 0..steps {
            // The controller's step and its command held: `ClosedLoop::control`.
            let k = allocations_in(|| assert!(closed.control().unwrap()));
            total += k;
            worst = worst.max(k);
            let next = closed.next_control_time();
            closed.advance_to(next, &mut |_| false).unwrap();
        }
        println!("{name}: {total} allocations in {steps} steps (at most {worst} in one)");
        counts.push((name, total, worst));
    }
    assert_eq!(counts[0].1, 0, "pinv allocated");
    for (name, _, worst) in &counts[1..] {
        assert!(*worst <= 1, "{name}: {worst} allocations in one step");
    }
    assert_eq!(
        counts[2].1, steps,
        "reuse off: Clarabel's one allocation at every step"
    );
    assert!(
        counts[1].1 < steps / 10,
        "reuse on: Clarabel should run at few steps"
    );
}
