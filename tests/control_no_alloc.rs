//! A controller step allocates nothing once the controller is built: a counting global
//! allocator (thread-local count) proves it on the thesis model.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

use nalgebra::DVector;
use smm::model_file::load_model;
use smm_control::{
    Actuator, Allocator, ConstantPose, JointStabilizer, PoseTracker, StabilizationGains,
    TrackingGains,
};
use smm_dynamics::{Input, State, Workspace, forward_kinematics};

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn joint_stabilizer_step_does_not_allocate() {
    let file = load_model(Path::new("models/ur10e_rail.toml")).expect("the thesis model loads");
    let model = file.model;
    let gamma0 = file.reference_gamma.expect("Table 5.5's configuration");
    let arm: Vec<usize> = (1..7).collect();
    let actuators: Vec<Actuator> = arm.iter().map(|&k| Actuator::Joint(k)).collect();
    let target = DVector::from_iterator(6, arm.iter().map(|&k| gamma0[k] + 0.1));
    let gains = StabilizationGains::uniform(6, 5.0, 5.0, 5.0);
    let mut controller = JointStabilizer::new(&model, &actuators, &arm, target, gains).unwrap();
    let mut state = State::new(&model);
    state.gamma_mut().copy_from_slice(gamma0.as_slice());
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
    let file = load_model(Path::new("models/ur10e_rail.toml")).expect("the thesis model loads");
    let model = file.model;
    let mut state = State::new(&model);
    state
        .gamma_mut()
        .copy_from_slice(file.reference_gamma.expect("Table 5.5").as_slice());
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let (cart, hand) = (1, model.n_bodies() - 1);
    let base_ref = ConstantPose::new(ws.body_pose(cart)).unwrap();
    let hand_ref = ConstantPose::new(ws.body_pose(hand)).unwrap();
    let actuators: Vec<Actuator> = (0..7).map(Actuator::Joint).collect();
    let mut input = Input::zero(&model);
    for allocator in [
        Allocator::Pseudoinverse,
        Allocator::Sda {
            alpha0: 1e-3,
            k_sigma: 100.0,
        },
    ] {
        let gains = (TrackingGains::new(1.0, 1.0), TrackingGains::new(3.0, 3.0));
        let mut tracker =
            PoseTracker::new(&model, &actuators, cart, hand, gains.0, gains.1, allocator).unwrap();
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
            "PoseTracker::step with {allocator:?} allocated {n} times in 10 steps"
        );
    }
}
