//! `ClosedLoop`: the zero-order hold at the control rate, the two integrators between the
//! control instants, and the caller's `stop` before every step.

use dq::{DualQuaternion, Quaternion};
use nalgebra::{Matrix3, Vector3};
use smm_control::controller::Tracking;
use smm_control::settings::{AllocationSettings, TrackerSettings};
use smm_control::{Actuator, Advance, ClosedLoop, ConstantPose, Integrator, PoseTracker};
use smm_control::{ControlError, TrackingGains};
use smm_dynamics::{Body, JointSpec, JointType, Model, ModelBuilder, State};

/// A base carrying a hand on a Cartesian joint.
fn model() -> Model {
    let body = |name: &str, mass: f64| Body {
        name: name.into(),
        mass,
        inertia: Matrix3::identity() * mass * 0.05,
    };
    ModelBuilder::new()
        .body(body("base", 20.0))
        .body(body("hand", 1.0))
        .joint(JointSpec {
            name: "slide".into(),
            kind: JointType::Cartesian,
            parent: "base".into(),
            child: "hand".into(),
            q_joint_parent: Quaternion::IDENTITY,
            r_joint_parent: Vector3::new(0.5, 0.0, 0.0),
            q_child_joint: Quaternion::IDENTITY,
            r_child_joint: Vector3::zeros(),
        })
        .build()
        .unwrap()
}

/// The hand moved 0.1 m along Y by the slide's three inputs alone (the base is free), the
/// tracker at `rate`.
fn closed_loop(integrator: Integrator, rate: f64) -> ClosedLoop {
    let model = model();
    let settings = TrackerSettings {
        base: 0,
        end_effector: 1,
        end_effector_offset: DualQuaternion::IDENTITY,
        actuators: (0..6)
            .map(Actuator::Base)
            .chain((0..3).map(Actuator::Joint))
            .collect(),
        base_gains: TrackingGains::new(2.0, 2.0),
        end_effector_gains: TrackingGains::new(2.0, 2.0),
        allocation: AllocationSettings::Pseudoinverse,
    };
    let target = DualQuaternion::from_rotation_translation_reference(
        Quaternion::IDENTITY,
        Vector3::new(0.5, 0.1, 0.0),
    );
    let tracking = Tracking::new(
        PoseTracker::from_settings(&model, &settings).unwrap(),
        Box::new(ConstantPose::new(DualQuaternion::IDENTITY).unwrap()),
        Box::new(ConstantPose::new(target).unwrap()),
    );
    let state = State::new(&model);
    ClosedLoop::new(model, state, integrator)
        .with_controller(Box::new(tracking), rate)
        .unwrap()
}

#[test]
fn rk4_and_dormand_prince_integrate_the_same_held_commands() {
    let mut rk4 = closed_loop(Integrator::Rk4 { step: 1e-3 }, 20.0);
    let mut dopri = closed_loop(
        Integrator::DormandPrince {
            rtol: 1e-11,
            atol: 1e-13,
        },
        20.0,
    );
    rk4.run_until(2.0).unwrap();
    dopri.run_until(2.0).unwrap();
    assert_eq!((rk4.time(), dopri.time()), (2.0, 2.0));
    let gap = (&rk4.state().x - &dopri.state().x).amax();
    assert!(gap < 1e-9, "{gap}");
    // The hand moved: the comparison is not of two states at rest.
    let moved = rk4.state().gamma()[1];
    assert!(moved > 0.05, "{moved}");
    // At 20 Hz the command is held for 50 ms: the same loop at 1 kHz ends elsewhere.
    let mut fast = closed_loop(Integrator::Rk4 { step: 1e-3 }, 1000.0);
    fast.run_until(2.0).unwrap();
    assert!((&fast.state().x - &rk4.state().x).amax() > 1e-6);
}

#[test]
fn the_controller_steps_only_at_its_instants() {
    let mut closed = closed_loop(Integrator::Rk4 { step: 1e-3 }, 100.0);
    assert!(closed.control().unwrap(), "t = 0 is a control instant");
    assert!(!closed.control().unwrap(), "the next one is 10 ms later");
    assert_eq!(closed.next_control_time(), 0.01);
    let held = closed.held().joint_actuation.clone();
    closed.advance_to(0.005, &mut |_| false).unwrap();
    assert!(!closed.control().unwrap());
    assert_eq!(
        closed.held().joint_actuation,
        held,
        "held between the instants"
    );
    closed.advance_to(0.01, &mut |_| false).unwrap();
    assert!(closed.control().unwrap());
}

#[test]
fn stop_ends_an_interval_before_a_step() {
    let mut closed = closed_loop(Integrator::Rk4 { step: 1e-3 }, 100.0);
    closed.control().unwrap();
    let start = closed.state().x.clone();
    assert_eq!(
        closed.advance_to(0.01, &mut |_| true).unwrap(),
        Advance::Stopped(0.0)
    );
    assert_eq!((closed.time(), &closed.state().x), (0.0, &start));
    let mut calls = 0;
    let stopped = closed
        .advance_to(0.01, &mut |_| {
            calls += 1;
            calls > 3
        })
        .unwrap();
    assert_eq!(stopped, Advance::Stopped(0.003));
    assert_eq!(closed.time(), 0.003);
}

#[test]
fn a_control_rate_must_be_positive_and_finite() {
    for rate in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let model = model();
        let state = State::new(&model);
        let stay = ConstantPose::new(DualQuaternion::IDENTITY).unwrap();
        let tracker = PoseTracker::from_settings(
            &model,
            &TrackerSettings {
                base: 0,
                end_effector: 1,
                end_effector_offset: DualQuaternion::IDENTITY,
                actuators: (0..3).map(Actuator::Joint).collect(),
                allocation: AllocationSettings::Pseudoinverse,
                ..TrackerSettings::default()
            },
        )
        .unwrap();
        let tracking = Tracking::new(tracker, Box::new(stay), Box::new(stay));
        let refused = ClosedLoop::new(model, state, Integrator::Rk4 { step: 1e-3 })
            .with_controller(Box::new(tracking), rate);
        assert!(matches!(refused, Err(ControlError::Settings(m)) if m.contains("control rate")));
    }
}
