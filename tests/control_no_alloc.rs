//! A controller step allocates nothing once the controller is built: a counting global
//! allocator (thread-local count) proves it on the thesis model.

use smm_testkit::allocations_in;
mod common;

use dq::{DualQuaternion, Quaternion};
use nalgebra::Vector3;
use smm_control::settings::{AllocationSettings, StabilizerSettings, TrackerSettings};
use smm_control::{ConstantPose, JointStabilizer, PoseTracker};
use smm_dynamics::{Input, Workspace, forward_kinematics};

#[global_allocator]
static GLOBAL: smm_testkit::Counting = smm_testkit::Counting;

#[test]
fn joint_stabilizer_step_does_not_allocate() {
    let (model, gamma0, state) = common::ur10e_at_rest();
    let arm: Vec<usize> = (1..7).collect();
    let settings = StabilizerSettings {
        target: arm.iter().map(|&k| gamma0[k] + 0.1).collect(),
        actuated: arm,
        kp: 5.0,
        kv: 5.0,
        ks: 5.0,
    };
    let mut controller = JointStabilizer::from_settings(&model, &settings).unwrap();
    let mut input = Input::zero(&model);
    assert!(
        allocations_in(|| drop(vec![0u8; 64])) > 0,
        "the counter counts"
    );
    let n = allocations_in(|| {
        for _ in 0..10 {
            controller.step(&model, &state).unwrap();
            controller.apply(&mut input);
        }
    });
    assert_eq!(
        n, 0,
        "JointStabilizer::step allocated {n} times in 10 steps"
    );
}

#[test]
fn pose_tracker_step_does_not_allocate() {
    let (model, _, state) = common::ur10e_at_rest();
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let (cart, hand) = (1, model.n_bodies() - 1);
    let base_ref = ConstantPose::new(ws.body_pose(cart)).unwrap();
    let hand_ref = ConstantPose::new(ws.body_pose(hand)).unwrap();
    let mut input = Input::zero(&model);
    for allocator in [
        AllocationSettings::Pseudoinverse,
        AllocationSettings::Sda {
            alpha0: 1e-3,
            k_sigma: 10.0, // Table 5.14
        },
    ] {
        // The hand's own frame, and a tool centre point 0.2 m beyond it, turned.
        let tcp = DualQuaternion::from_rotation_translation_reference(
            Quaternion::from_axis_angle(Vector3::new(0.0, 0.6, 0.8), 0.4),
            Vector3::new(0.05, 0.0, 0.2),
        );
        for offset in [DualQuaternion::IDENTITY, tcp] {
            let settings = TrackerSettings {
                end_effector_offset: offset,
                ..common::thesis_settings(&model, allocator.clone())
            };
            let mut tracker = PoseTracker::from_settings(&model, &settings).unwrap();
            let n = allocations_in(|| {
                for k in 0..10 {
                    tracker
                        .step(&model, &state, k as f64 * 1e-3, &base_ref, &hand_ref)
                        .unwrap();
                    tracker.apply(&mut input);
                }
            });
            assert_eq!(
                n, 0,
                "PoseTracker::step with {allocator:?}, end effector offset {offset:?}, \
                 allocated {n} times in 10 steps"
            );
        }
    }
}

#[test]
fn relocate_and_track_step_does_not_allocate() {
    use smm_control::{Circle, ManeuverSettings, Phase, RelocateAndTrack};

    let (model, gamma0, state) = common::ur10e_at_rest();
    let mut input = Input::zero(&model);
    // Table 5.16's centre needs relocation; Table 5.12's (0.49 m from the cart along X, within
    // δ/2 + margin) does not, and from rest the first step switches to tracking.
    for (center, phase) in [
        (Vector3::new(2.0, 1.0, -0.08), Phase::Relocating),
        (Vector3::new(0.5, 1.0, -0.08), Phase::Tracking),
    ] {
        let circle = Circle::thesis_at(center).unwrap();
        let tracker = common::thesis_settings(&model, AllocationSettings::Pseudoinverse);
        let mut maneuver = RelocateAndTrack::from_settings(
            &model,
            &state,
            &tracker,
            gamma0.as_slice(),
            center,
            ManeuverSettings::thesis(),
        )
        .unwrap();
        let n = allocations_in(|| {
            for k in 0..10 {
                maneuver
                    .step(&model, &state, k as f64 * 1e-3, &circle)
                    .unwrap();
                maneuver.apply(&mut input);
            }
        });
        assert_eq!(maneuver.phase(), phase);
        assert_eq!(
            n, 0,
            "RelocateAndTrack::step ({phase:?}) allocated {n} times in 10 steps"
        );
    }
}
