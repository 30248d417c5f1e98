//! Pose tracking (3.83)–(3.106) on the thesis model: the cart holds its pose and the end
//! effector reaches a constant pose offset from where it starts, with Table 5.13's gains and
//! each allocator; the CLF (3.92) falls.

mod common;

use dq::{DualQuaternion, Quaternion};
use nalgebra::Vector3;
use smm_control::controller::Tracking;
use smm_control::settings::AllocationSettings;
use smm_control::{ClosedLoop, ConstantPose, Integrator};
use smm_dynamics::{Workspace, forward_kinematics};

fn run(allocator: AllocationSettings) -> (f64, f64, f64, f64) {
    let (model, _, state) = common::ur10e_at_rest();
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let (cart, hand) = (1, model.n_bodies() - 1);
    let base_ref = ConstantPose::new(ws.body_pose(cart)).unwrap();
    let offset = DualQuaternion::from_rotation_translation_reference(
        Quaternion::from_axis_angle(Vector3::new(0.0, 0.6, 0.8), 0.1),
        Vector3::new(0.03, -0.02, 0.02),
    );
    let target = offset * ws.body_pose(hand);
    let hand_ref = ConstantPose::new(target.normalize()).unwrap();
    let tracking = Tracking::new(
        common::thesis_tracker(&model, allocator),
        Box::new(base_ref),
        Box::new(hand_ref),
    );
    // The tracker at 1 kHz, its command held, RK4 at the control period.
    let mut closed = ClosedLoop::new(model, state, Integrator::Rk4 { step: 1e-3 })
        .with_controller(Box::new(tracking), 1e3)
        .unwrap();
    let (mut v0, mut v_end, mut start_error) = (0.0, 0.0, 0.0);
    for n in 0..25_000 {
        closed.step(1e-3).unwrap();
        let tracker = closed.controller().and_then(|c| c.tracker()).unwrap();
        if n == 0 {
            v0 = tracker.lyapunov();
            start_error = tracker.errors()[1].position();
        }
        v_end = tracker.lyapunov();
    }
    let tracker = closed.controller().and_then(|c| c.tracker()).unwrap();
    let [base_error, hand_error] = *tracker.errors();
    (
        start_error,
        hand_error.position().max(hand_error.attitude()),
        base_error.position(),
        v_end / v0,
    )
}

#[test]
fn end_effector_reaches_a_constant_pose() {
    // SDA damps the least singular direction of E (α ≈ α₀ there, (4.29)–(4.30)), so it
    // converges more slowly along it than the pseudoinverse: looser bounds on the cart and V.
    let cases = [
        (AllocationSettings::Pseudoinverse, 1e-6, 1e-10),
        (
            AllocationSettings::Sda {
                alpha0: 1e-3,
                k_sigma: 10.0,
            },
            1e-5,
            1e-8,
        ), // Table 5.14
    ];
    for (allocator, base_bound, v_bound) in cases {
        let (start, hand, base, v_ratio) = run(allocator.clone());
        println!(
            "{allocator:?}: end-effector error {start:.3} m → {hand:.1e} (m or rad), cart {base:.1e} m, V(end)/V(0) {v_ratio:.1e}"
        );
        assert!(
            hand < 1e-6,
            "{allocator:?}: end effector {hand:e} off its target"
        );
        assert!(
            base < base_bound,
            "{allocator:?}: cart {base:e} m off its pose"
        );
        assert!(
            v_ratio < v_bound,
            "{allocator:?}: V fell only by {v_ratio:e}"
        );
    }
}
