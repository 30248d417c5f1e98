//! What the pose tracker refuses, for Rust users as for Python's: degenerate settings at
//! construction; at a step, a non-finite state, a base pose off the unit set, a reference
//! sample that is non-finite or not a unit pose; and it never returns a command with NaN.

mod common;

use dq::DualQuaternion;
use smm_control::settings::{AllocationSettings, TrackerSettings};
use smm_control::{
    Actuator, ControlError, PoseTracker, Reference, ReferenceError, ReferenceSample, TrackingGains,
};
use smm_dynamics::{DynamicsError, POSE_TOLERANCE, State, Workspace, forward_kinematics};

/// A reference that returns one fixed sample, whatever it holds.
struct Fixed(ReferenceSample);

impl Reference for Fixed {
    fn sample(&self, _t: f64) -> ReferenceSample {
        self.0
    }
}

/// A constant sample at `pose`, at rest.
fn at(pose: DualQuaternion) -> Fixed {
    Fixed(ReferenceSample {
        pose,
        velocity: DualQuaternion::ZERO,
        acceleration: DualQuaternion::ZERO,
    })
}

/// The thesis model at rest, its tracker, and the two tracked bodies' poses there.
fn setup(allocator: AllocationSettings) -> (smm_dynamics::Model, State, PoseTracker, [Fixed; 2]) {
    let (model, _, state) = common::ur10e_at_rest();
    let tracker = common::thesis_tracker(&model, allocator);
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let refs = [
        at(ws.body_pose(tracker.base())),
        at(ws.body_pose(tracker.end_effector())),
    ];
    (model, state, tracker, refs)
}

fn new_tracker(
    model: &smm_dynamics::Model,
    actuators: &[Actuator],
    bodies: (usize, usize),
    allocator: AllocationSettings,
) -> Result<PoseTracker, ControlError> {
    let gains = TrackingGains::new(1.0, 1.0);
    let settings = TrackerSettings {
        base: bodies.0,
        end_effector: bodies.1,
        end_effector_offset: DualQuaternion::IDENTITY,
        actuators: actuators.to_vec(),
        base_gains: gains.clone(),
        end_effector_gains: gains,
        allocation: allocator,
    };
    PoseTracker::from_settings(model, &settings)
}

#[test]
fn degenerate_trackers_are_refused_at_construction() {
    let (model, _, _) = common::ur10e_at_rest();
    let hand = model.n_bodies() - 1;
    let all: Vec<Actuator> = (0..7).map(Actuator::Joint).collect();
    let settings = |r: Result<PoseTracker, ControlError>| match r {
        Err(ControlError::Settings(message)) => message,
        other => panic!("expected a settings error, got {other:?}"),
    };
    let same = settings(new_tracker(
        &model,
        &all,
        (1, 1),
        AllocationSettings::Pseudoinverse,
    ));
    assert!(same.contains("different bodies"), "{same}");
    let none = settings(new_tracker(
        &model,
        &[],
        (1, hand),
        AllocationSettings::Pseudoinverse,
    ));
    assert!(none.contains("at least one actuated input"), "{none}");
    let twice = [Actuator::Joint(0), Actuator::Joint(3), Actuator::Joint(0)];
    let twice = settings(new_tracker(
        &model,
        &twice,
        (1, hand),
        AllocationSettings::Pseudoinverse,
    ));
    assert!(twice.contains("given twice"), "{twice}");
    for (alpha0, k_sigma) in [
        (f64::NAN, 10.0),
        (0.0, 10.0),
        (1e-3, -1.0),
        (1e-3, f64::INFINITY),
    ] {
        let sda = AllocationSettings::Sda { alpha0, k_sigma };
        let message = settings(new_tracker(&model, &all, (1, hand), sda));
        assert!(message.contains("SDA"), "{message}");
    }
}

#[test]
fn a_non_finite_reference_sample_is_refused() {
    for allocator in [
        AllocationSettings::Pseudoinverse,
        AllocationSettings::Sda {
            alpha0: 1e-3,
            k_sigma: 10.0,
        },
    ] {
        let (model, state, mut tracker, [base, hand]) = setup(allocator);
        let mut nan_pose = hand.0;
        nan_pose.pose.d.x = f64::NAN;
        let mut nan_velocity = hand.0;
        nan_velocity.velocity.r.z = f64::NAN;
        let mut inf_acceleration = hand.0;
        inf_acceleration.acceleration.d.w = f64::INFINITY;
        for bad in [nan_pose, nan_velocity, inf_acceleration] {
            let r = tracker.step(&model, &state, 0.0, &base, &Fixed(bad));
            assert!(
                matches!(
                    r,
                    Err(ControlError::Reference(ReferenceError::NonFinite(_)))
                ),
                "{r:?}"
            );
        }
        // The tracker is not left broken: a good reference works after the refusals.
        assert!(tracker.step(&model, &state, 0.0, &base, &hand).is_ok());
    }
}

#[test]
fn a_non_unit_reference_pose_is_refused_beyond_the_tolerance() {
    let (model, state, mut tracker, [base, hand]) = setup(AllocationSettings::Pseudoinverse);
    for scale in [2.0, 1.0 + 10.0 * POSE_TOLERANCE] {
        let r = tracker.step(&model, &state, 0.0, &base, &at(hand.0.pose * scale));
        match r {
            Err(ControlError::Reference(ReferenceError::NotUnit { deviation, .. })) => {
                assert!((deviation - (scale - 1.0)).abs() < 1e-12, "{deviation}")
            }
            other => panic!("expected NotUnit, got {other:?}"),
        }
    }
    // A dual part not orthogonal to the real part (q_r · q_d ≠ 0) is off the unit set too.
    let mut skew = hand.0.pose;
    skew.d += skew.r * 0.01;
    let r = tracker.step(&model, &state, 0.0, &at(skew), &hand);
    assert!(
        matches!(
            r,
            Err(ControlError::Reference(ReferenceError::NotUnit { .. }))
        ),
        "{r:?}"
    );
    // Within the tolerance the pose is accepted.
    let close = at(hand.0.pose * (1.0 + 0.5 * POSE_TOLERANCE));
    assert!(tracker.step(&model, &state, 0.0, &base, &close).is_ok());
}

#[test]
fn a_bad_state_is_refused() {
    let (model, state, mut tracker, [base, hand]) = setup(AllocationSettings::Pseudoinverse);
    let mut nan = state.clone();
    nan.x[10] = f64::NAN;
    let r = tracker.step(&model, &nan, 0.0, &base, &hand);
    assert!(
        matches!(
            r,
            Err(ControlError::Dynamics(DynamicsError::NonFinite { .. }))
        ),
        "{r:?}"
    );
    let mut scaled = state.clone();
    scaled.set_q_base(&(state.q_base() * 1.5));
    let r = tracker.step(&model, &scaled, 0.0, &base, &hand);
    assert!(
        matches!(
            r,
            Err(ControlError::Dynamics(DynamicsError::NotUnit { .. }))
        ),
        "{r:?}"
    );
}

#[test]
fn a_non_finite_command_is_never_returned() {
    // A reference acceleration of 1e308 is finite, but the command it asks for overflows.
    let (model, state, mut tracker, [base, hand]) = setup(AllocationSettings::Pseudoinverse);
    let mut huge = hand.0;
    huge.acceleration = DualQuaternion::from_vec8(&dq::Vector8::from_element(1e308));
    let r = tracker.step(&model, &state, 0.0, &base, &Fixed(huge));
    assert!(matches!(r, Err(ControlError::NonFiniteCommand(_))), "{r:?}");
}

#[test]
fn states_are_built_finite_and_of_the_model_length() {
    let (model, _, state) = common::ur10e_at_rest();
    assert_eq!(
        State::from_slice(&model, state.x.as_slice()),
        Ok(state.clone())
    );
    let short = &state.x.as_slice()[1..];
    assert!(matches!(
        State::from_slice(&model, short),
        Err(DynamicsError::Length { .. })
    ));
    let mut x = state.x.clone();
    x[20] = f64::INFINITY;
    assert!(matches!(
        State::from_slice(&model, x.as_slice()),
        Err(DynamicsError::NonFinite { .. })
    ));
}
