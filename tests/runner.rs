//! The scenario runner (`smm::run`) against independent computations: the free response of
//! `smm::free_response`, a hand-written closed loop of the pose tracker, the impulse of a
//! disturbance; and its interruption.

mod common;

use std::path::Path;
use std::sync::atomic::AtomicBool;

use dq::DualQuaternion;
use nalgebra::{DVector, Vector3};
use smm::free_response::{TABLE_5_10, free_response};
use smm::model_file::load_model;
use smm::run::{RunOutput, simulate};
use smm::sample::Sample;
use smm::scenario::{
    Control, Controller, Initial, Integrator, Limits, LogSettings, ReferenceSpec, Scenario,
    Tracking,
};
use smm_control::disturbance::Disturbance;
use smm_control::settings::{AllocationSettings, TrackerSettings};
use smm_control::{Actuator, Circle, ConstantPose, TrackingGains};
use smm_dynamics::{Input, Rk4, Workspace, forward_kinematics, state_derivative};

/// A scenario on `model` from Γ₀ at rest, with nothing else.
fn scenario(model: &str, duration: f64) -> Scenario {
    let file = load_model(Path::new(model)).unwrap();
    let d = file.model.dof();
    let gamma = file
        .reference_gamma
        .clone()
        .unwrap_or_else(|| DVector::zeros(d));
    Scenario {
        name: "test".into(),
        description: String::new(),
        source: String::new(),
        origin: "test".into(),
        dir: ".".into(),
        initial: Initial {
            gamma,
            gamma_dot: DVector::zeros(d),
            base_pose: DualQuaternion::IDENTITY,
            base_velocity: DualQuaternion::ZERO,
        },
        model: file,
        duration,
        integrator: Integrator::Rk4 { step: 1e-3 },
        control: None,
        plant: None,
        disturbances: Vec::new(),
        monitors: Vec::new(),
        log: LogSettings {
            rate: 100.0,
            channels: Vec::new(),
        },
        limits: Limits::default(),
    }
}

fn run(s: &Scenario) -> (RunOutput, Vec<Sample>) {
    let mut samples = Vec::new();
    let out = simulate(
        s,
        &AtomicBool::new(false),
        &mut |x| {
            samples.push(x.clone());
            Ok(())
        },
        &mut |_| {},
    );
    (out, samples)
}

#[test]
fn free_response_matches_the_free_response_module() {
    let mut s = scenario("models/ur10e_rail.toml", 5.0);
    s.initial.gamma_dot = DVector::from_column_slice(&TABLE_5_10);
    s.integrator = Integrator::DormandPrince {
        rtol: 1e-12,
        atol: 1e-20,
    };
    let (out, samples) = run(&s);
    assert!(out.error.is_none(), "{:?}", out.error);
    let reference = free_response(
        &s.model.model,
        smm_dynamics::state_from_joints(
            &s.model.model,
            &dq::DualQuaternion::IDENTITY,
            &dq::DualQuaternion::ZERO,
            s.initial.gamma.as_slice(),
            &TABLE_5_10,
        ),
        5.0,
    )
    .unwrap();
    let e0 = samples[0].kinetic_energy;
    let summary = &out.summary;
    println!(
        "{} samples, E0 {e0:.9} J (free_response {:.9}), drifts {:?} {:?}",
        samples.len(),
        reference.energy,
        summary.energy_drift,
        summary.momentum_drift
    );
    assert_eq!(samples.len(), 501);
    assert!((samples[500].t - 5.0).abs() < 1e-12);
    assert!((e0 - reference.energy).abs() < 1e-14 * e0);
    assert!(summary.energy_drift.unwrap() < 1e-11);
    assert!(summary.momentum_drift.unwrap() < 1e-11);
    assert_eq!(summary.outcome, "completed");
}

#[test]
fn pinv_tracking_matches_a_hand_written_loop() {
    let seconds = 2.0;
    let mut s = scenario("models/ur10e_rail.toml", seconds);
    let (cart, hand) = (1, s.model.model.n_bodies() - 1);
    let center = Vector3::new(0.5, 1.0, -0.08);
    s.control = Some(Control {
        rate: 1000.0,
        model: None,
        controller: Controller::Tracking(Tracking {
            tracker: TrackerSettings {
                base: cart,
                end_effector: hand,
                end_effector_offset: DualQuaternion::IDENTITY,
                actuators: (0..7).map(Actuator::Joint).collect(),
                base_gains: TrackingGains::new(1.0, 1.0),
                end_effector_gains: TrackingGains::new(3.0, 3.0),
                allocation: AllocationSettings::Pseudoinverse,
            },
            base_reference: ReferenceSpec::Hold,
            end_effector_reference: ReferenceSpec::Circle {
                center,
                radius: 0.2,
                rate: 0.2,
                plane: dq::Quaternion::IDENTITY,
                attitude: dq::Quaternion::IDENTITY,
            },
        }),
    });
    let (out, samples) = run(&s);
    assert!(out.error.is_none(), "{:?}", out.error);

    // The same loop by hand: RK4 at 1 ms, the command held between 1 kHz samples.
    let (model, _, mut state) = common::ur10e_at_rest();
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let base_ref = ConstantPose::new(ws.body_pose(cart)).unwrap();
    let circle = Circle::thesis_at(center).unwrap();
    let mut tracker = common::thesis_tracker(&model, AllocationSettings::Pseudoinverse);
    let (mut input, mut rk4) = (Input::zero(&model), Rk4::new(&model));
    for n in 0..(seconds * 1e3) as usize {
        let t = n as f64 * 1e-3;
        tracker.step(&model, &state, t, &base_ref, &circle).unwrap();
        tracker.apply(&mut input);
        let f = |_: f64, x: &_, dx: &mut _| state_derivative(&model, &mut ws, x, &input, dx);
        rk4.step(f, &mut state, t, 1e-3).unwrap();
    }
    let last = samples.last().unwrap();
    let worst = last
        .gamma
        .iter()
        .zip(state.gamma())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let tracking = last.tracking.as_ref().unwrap();
    println!(
        "runner vs hand loop at {seconds} s: max |ΔΓ| {worst:.1e}; end-effector error {:.3e} m, \
         {} control steps",
        tracking.position_error[1], out.summary.steps
    );
    assert!(worst < 1e-12, "{worst:e}");
    // A control instant at every millisecond, the final one included (it measures the errors).
    assert_eq!(out.summary.steps, 2001);
    assert_eq!(samples.len(), 201);
}

#[test]
fn a_constant_disturbance_changes_the_momentum_by_its_impulse() {
    let mut s = scenario("models/two_arm_spacecraft.toml", 1.0);
    let force = Vector3::new(0.3, -0.2, 0.1);
    let body = s.model.model.n_bodies() - 1;
    s.disturbances =
        vec![Disturbance::constant(&s.model.model, body, force, Vector3::zeros()).unwrap()];
    s.integrator = Integrator::DormandPrince {
        rtol: 1e-12,
        atol: 1e-14,
    };
    let (out, samples) = run(&s);
    assert!(out.error.is_none(), "{:?}", out.error);
    // The dual momentum's real part holds the linear momentum P (2.71).
    let p = |x: &Sample| Vector3::new(x.dual_momentum[1], x.dual_momentum[2], x.dual_momentum[3]);
    let dp = p(samples.last().unwrap()) - p(&samples[0]);
    println!("ΔP {dp:?} against F·T {force:?}");
    assert!((dp - force).norm() < 1e-9 * force.norm(), "{dp:?}");
    assert!(
        out.summary.energy_drift.is_none(),
        "disturbed: no drift reported"
    );
}

#[test]
fn an_interrupted_run_says_so() {
    let s = scenario("models/ur10e_rail.toml", 1.0);
    let mut samples = 0;
    let out = simulate(
        &s,
        &AtomicBool::new(true),
        &mut |_| {
            samples += 1;
            Ok(())
        },
        &mut |_| {},
    );
    assert!(out.error.is_none());
    assert_eq!(out.summary.outcome, "interrupted");
    assert_eq!(samples, 1, "the first instant is logged");
}
