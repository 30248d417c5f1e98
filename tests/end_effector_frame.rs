//! A named frame as the tracker's end effector: the Franka Panda's tool centre point
//! `panda_hand_tcp` (its URDF's fixed frame, 0.2104 m beyond the link frame of `panda_link7`,
//! 0.11 m from that body's frame at its lumped centre of mass, on `models/panda_on_bus.toml`). Its Jacobian is the derivative of its pose; the tracker's
//! linearization of it is the frame's true motion (the accelerations the command gives, measured
//! by finite differences of the frame's pose along the trajectory); tracking it brings the frame,
//! not its body, to the reference; and a scenario names it by `end_effector`.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use dq::{DualQuaternion, Quaternion, Vector6};
use nalgebra::{DMatrix, Vector3};
use smm::model_file::{ModelFile, load_model};
use smm::run::{initial_state, simulate};
use smm::sample::Sample;
use smm::scenario::{Controller, load_scenario};
use smm_control::settings::{AllocationSettings, TrackerSettings};
use smm_control::{Actuator, ConstantPose, PoseTracker, TrackingGains};
use smm_dynamics::{
    Input, Model, Rk4, State, Workspace, body_jacobian, forward_kinematics, frame_jacobian,
    frame_pose, state_derivative, state_from_joints,
};

/// The Panda on its bus, and its TCP frame's body and pose in it `q_{e/o_b}`.
fn panda() -> (ModelFile, usize, DualQuaternion) {
    let file = load_model(Path::new("models/panda_on_bus.toml")).unwrap();
    let tcp = file
        .frame("panda_hand_tcp")
        .expect("the Panda's TCP")
        .clone();
    assert_eq!(file.model.bodies()[tcp.body].name, "panda_link7");
    (file, tcp.body, tcp.pose)
}

/// The Panda's "ready" pose, a little off so no coordinate is special, fingers 2 cm open.
fn gamma(model: &Model) -> Vec<f64> {
    use std::f64::consts::FRAC_PI_4;
    let ready = [
        0.0,
        -FRAC_PI_4,
        0.0,
        -3.0 * FRAC_PI_4,
        0.0,
        2.0 * FRAC_PI_4,
        FRAC_PI_4,
        0.02,
        0.02,
    ];
    assert_eq!(model.dof(), ready.len());
    (0..ready.len())
        .map(|k| {
            ready[k]
                + if k < 7 {
                    0.05 * (k as f64 + 1.0).sin()
                } else {
                    0.0
                }
        })
        .collect()
}

/// The frame's inertial pose at `state`.
fn tcp_pose(model: &Model, state: &State, body: usize, offset: &DualQuaternion) -> DualQuaternion {
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, state);
    frame_pose(&ws, body, offset)
}

/// `ω = 2 q* q̇` (q̇ = ½ q ω^X, body axes) from `q̇`.
fn twist(q: &DualQuaternion, q_dot: &DualQuaternion) -> DualQuaternion {
    q.conj() * *q_dot * 2.0
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn the_frame_jacobian_is_the_derivative_of_the_frame_pose() {
    let (file, body, offset) = panda();
    let model = &file.model;
    let g = gamma(model);
    let mut state = State::new(model);
    state.gamma_mut().copy_from_slice(&g);
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, &state);
    let q = frame_pose(&ws, body, &offset);
    let mut jac = DMatrix::zeros(8, model.dof());
    frame_jacobian(model, &ws, &g, body, &offset, &mut jac);
    let mut flange = DMatrix::zeros(8, model.dof());
    body_jacobian(model, &ws, &g, body, &mut flange);
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for k in 0..model.dof() {
        let at = |s: f64| {
            let mut moved = state.clone();
            moved.gamma_mut()[k] += s;
            tcp_pose(model, &moved, body, &offset)
        };
        // The base rests at the identity: ω^e_{e/o_1} is ω^e_{e/I}.
        let column = twist(&q, &((at(h) - at(-h)) * (0.5 / h)));
        let diff: Vec<f64> = (column.to_vec8() - jac.column(k)).iter().copied().collect();
        worst = worst.max(max_abs(&diff));
    }
    println!("frame Jacobian vs finite differences: {worst:e}");
    assert!(worst < 1e-8, "{worst:e}");
    // The frame's columns are not the body's: the offset moves the linear rows.
    let apart = max_abs((&jac - &flange).as_slice());
    assert!(apart > 0.05, "{apart}");
}

#[test]
fn the_tracker_moves_the_frame_as_its_linearization_says() {
    let (file, body, offset) = panda();
    let model = &file.model;
    // Moving: the bus turns and drifts, the joints move.
    let g = gamma(model);
    let g_dot: Vec<f64> = (0..model.dof())
        .map(|k| 0.2 * (0.7 * k as f64).cos())
        .collect();
    let base_velocity = DualQuaternion::pure(
        Vector3::new(0.02, -0.03, 0.01),
        Vector3::new(0.05, 0.0, -0.02),
    );
    let state = state_from_joints(model, &DualQuaternion::IDENTITY, &base_velocity, &g, &g_dot);
    let start = tcp_pose(model, &state, body, &offset);
    // Six joints and the six thruster components: E is 12 × 12, so E ũ = b holds exactly.
    let actuators: Vec<Actuator> = [0, 1, 3, 4, 5, 6]
        .into_iter()
        .map(Actuator::Joint)
        .chain((0..6).map(Actuator::Base))
        .collect();
    let (k, p) = (3.0, 3.0);
    let settings = TrackerSettings {
        base: 0,
        end_effector: body,
        end_effector_offset: offset,
        actuators,
        base_gains: TrackingGains::new(1.0, 1.0),
        end_effector_gains: TrackingGains::new(k, p),
        allocation: AllocationSettings::Pseudoinverse,
    };
    let mut tracker = PoseTracker::from_settings(model, &settings).unwrap();
    let base_ref = ConstantPose::new(DualQuaternion::IDENTITY).unwrap();
    let target = DualQuaternion::from_rotation_translation_reference(
        Quaternion::from_axis_angle(Vector3::new(0.0, 0.6, 0.8), 0.2) * start.rotation(),
        start.translation_reference() + Vector3::new(0.05, -0.02, 0.03),
    );
    let tcp_ref = ConstantPose::new(target).unwrap();
    tracker
        .step(model, &state, 0.0, &base_ref, &tcp_ref)
        .unwrap();
    assert!(tracker.smallest_singular_value() > 1e-3);
    let mut input = Input::zero(model);
    tracker.apply(&mut input);
    // The frame's pose at −δ, 0, +δ under the held command (RK4, 100 substeps each way).
    let delta = 1e-3;
    let mut ws = Workspace::new(model);
    let mut rk4 = Rk4::new(model);
    let mut at = |s: f64| {
        let mut x = state.clone();
        let n = 100;
        for i in 0..n {
            let f = |_t: f64, x: &State, x_dot: &mut _| {
                state_derivative(model, &mut ws, x, &input, x_dot)
            };
            rk4.step(f, &mut x, i as f64 * s / n as f64, s / n as f64)
                .unwrap();
        }
        tcp_pose(model, &x, body, &offset)
    };
    let (before, after) = (at(-delta), at(delta));
    let q = start;
    let q_dot = (after - before) * (0.5 / delta);
    let q_ddot = (after - q * 2.0 + before) * (1.0 / (delta * delta));
    // ω = 2 q* q̇, so ω̇ = 2 (q̇* q̇ + q* q̈).
    let w = twist(&q, &q_dot);
    let w_dot = (q_dot.conj() * q_dot + q.conj() * q_ddot) * 2.0;
    // The tracker's frame: its pose error against the target, its velocity (the reference
    // is at rest, so ω_e is the frame's own ω^e_{e/I}).
    let error = tracker.errors()[1];
    let pose_gap = max_abs((target * error.pose - q).to_vec8().as_slice());
    let velocity_gap = max_abs((error.velocity - w).to_vec6().as_slice());
    // (3.103) with K̃ = 1: the frame's acceleration the command must give.
    let pull = (error.pose.conj() * (error.pose - DualQuaternion::IDENTITY).swap()).swap();
    let mu: Vector6 = error.velocity.to_vec6() * -k - pull.to_vec6() * p;
    let acceleration_gap = max_abs((w_dot.to_vec6() - mu).as_slice());
    println!(
        "pose {pose_gap:e}, velocity {velocity_gap:e}, acceleration {acceleration_gap:e} (|μ| = {:e})",
        max_abs(mu.as_slice())
    );
    assert!(pose_gap < 1e-14, "{pose_gap:e}");
    assert!(velocity_gap < 1e-6, "{velocity_gap:e}");
    assert!(
        acceleration_gap < 1e-5 * max_abs(mu.as_slice()),
        "{acceleration_gap:e}"
    );
    // The body carrying the frame is not what the command drives so: its acceleration is
    // another.
    let flange = |q_e: DualQuaternion| q_e * offset.conj();
    let (fb, f0, fa) = (flange(before), flange(q), flange(after));
    let (fd, fdd) = (
        (fa - fb) * (0.5 / delta),
        (fa - f0 * 2.0 + fb) * (1.0 / (delta * delta)),
    );
    let flange_dot = (fd.conj() * fd + f0.conj() * fdd) * 2.0;
    assert!(max_abs((flange_dot.to_vec6() - mu).as_slice()) > 1e-3 * max_abs(mu.as_slice()));
}

#[test]
fn tracking_the_tcp_brings_the_tcp_to_the_reference() {
    let scenario = load_scenario(Path::new("scenarios/panda_bus_tracking.toml")).unwrap();
    let (file, body, offset) = panda();
    let Some(Controller::Tracking(tracking)) = &scenario.control.as_ref().map(|c| &c.controller)
    else {
        panic!("panda_bus_tracking tracks");
    };
    assert_eq!(tracking.tracker.end_effector, body);
    assert_eq!(tracking.tracker.end_effector_offset, offset);
    // The reference: the TCP's pose at t = 0, moved by the scenario's offset, attitude held.
    let model = &file.model;
    let start = tcp_pose(model, &initial_state(&scenario), body, &offset);
    let goal = start.translation_reference() + Vector3::new(0.1, 0.0, -0.05);
    let mut last = None;
    let out = simulate(
        &scenario,
        &AtomicBool::new(false),
        &mut |s: &Sample| {
            last = Some(s.clone());
            Ok(())
        },
        &mut |_| {},
    );
    assert!(out.error.is_none(), "{:?}", out.error);
    let last = last.unwrap();
    assert_eq!(last.t, scenario.duration);
    // From the logged body pose: the TCP is on the goal, the body's frame |c| from it.
    let tcp = last.body_poses[body] * offset;
    let tcp_gap = (tcp.translation_reference() - goal).norm();
    let attitude_gap = 2.0
        * (start.rotation().conj() * tcp.rotation())
            .vector()
            .norm()
            .asin();
    let flange_gap = (last.body_poses[body].translation_reference() - goal).norm();
    println!("TCP {tcp_gap:e} m, {attitude_gap:e} rad from the goal; its body {flange_gap} m");
    assert!(
        tcp_gap < 1e-5 && attitude_gap < 1e-5,
        "{tcp_gap:e} {attitude_gap:e}"
    );
    assert!((flange_gap - offset.translation_reference().norm()).abs() < 1e-4);
    // The logged errors are the TCP's.
    let logged = last.tracking.as_ref().unwrap();
    assert!((logged.position_error[1] - tcp_gap).abs() < 1e-9);
    assert_eq!(
        out.summary.position_error_final,
        Some(logged.position_error[1])
    );
}

#[test]
fn the_offset_is_checked_and_serialized_as_an_8_array() {
    let (file, body, offset) = panda();
    let settings = TrackerSettings {
        base: 0,
        end_effector: body,
        end_effector_offset: offset,
        actuators: (0..7).map(Actuator::Joint).collect(),
        base_gains: TrackingGains::new(1.0, 1.0),
        end_effector_gains: TrackingGains::new(3.0, 3.0),
        allocation: AllocationSettings::Pseudoinverse,
    };
    let json = serde_json::to_value(&settings).unwrap();
    let written: Vec<f64> = serde_json::from_value(json["end_effector_offset"].clone()).unwrap();
    assert_eq!(written.as_slice(), offset.to_vec8().as_slice());
    assert_eq!(
        serde_json::from_value::<TrackerSettings>(json).unwrap(),
        settings
    );
    // The body's own frame is not written, and is the default.
    let own = TrackerSettings {
        end_effector_offset: DualQuaternion::IDENTITY,
        ..settings.clone()
    };
    let json = serde_json::to_value(&own).unwrap();
    assert!(json.get("end_effector_offset").is_none());
    assert_eq!(
        serde_json::from_value::<TrackerSettings>(json).unwrap(),
        own
    );
    // Not a pose: refused when the tracker is built.
    for bad in [offset * 1.1, offset * f64::NAN] {
        let e = PoseTracker::from_settings(
            &file.model,
            &TrackerSettings {
                end_effector_offset: bad,
                ..settings.clone()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("end effector offset"), "{e}");
    }
}
