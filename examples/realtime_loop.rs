//! Closes the loop at a fixed rate: the pose tracker of (3.106) at 1 kHz, its command held
//! between samples (zero-order hold), against the simulator (RK4 at the control period), on
//! the thesis model tracking the thesis circle. Prints the tracking error and the percentiles
//! of the controller's step time.
//!
//! `cargo run --release --example realtime_loop -- [pinv|sda|qp|qp-thesis] [seconds]`
//!
//! `qp-thesis` is the CLF-CBF-QP with the thesis's elbow and wrist barriers (Table 5.15), which
//! runs the arm into a singularity near t = 4.9 s (`tests/circle_tracking.rs`); `qp` adds the
//! recommended exponential CBF on the task manipulability, `w_T ≥ 5e-3`.

use std::path::Path;
use std::time::Instant;

use smm::model_file::load_model;
use smm_control::barrier::{THESIS_ELBOW_COORDINATE, THESIS_WRIST_COORDINATE};
use smm_control::{
    Actuator, Allocator, Barrier, Circle, ClfCbfQp, ConstantPose, Exponential, PoseTracker,
    Reciprocal, TaskManipulability, TrackingGains,
};
use smm_dynamics::{Input, Rk4, Workspace, forward_kinematics, state_derivative};

fn main() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let allocation = args.next().unwrap_or_else(|| "pinv".into());
    let seconds: f64 = args
        .next()
        .map_or(Ok(10.0), |s| s.parse())
        .map_err(|e| format!("seconds: {e}"))?;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/ur10e_rail.toml");
    let file = load_model(&path).map_err(|e| e.to_string())?;
    let model = file.model;
    let gamma0 = file
        .reference_gamma
        .ok_or("the model has no reference configuration")?;
    let mut state = smm_dynamics::state_from_joints(
        &model,
        &dq::DualQuaternion::IDENTITY,
        &dq::DualQuaternion::ZERO,
        gamma0.as_slice(),
        &[0.0; 7],
    );
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let (cart, hand) = (1, model.n_bodies() - 1);
    let base_ref = ConstantPose::new(ws.body_pose(cart)).map_err(|e| e.to_string())?;
    let circle = Circle::thesis();
    let actuators: Vec<Actuator> = (0..7).map(Actuator::Joint).collect();
    let allocator = match allocation.as_str() {
        "sda" => Allocator::Sda {
            alpha0: 1e-3,
            k_sigma: 10.0,
        }, // Table 5.14
        _ => Allocator::Pseudoinverse,
    };
    let gains = (TrackingGains::new(1.0, 1.0), TrackingGains::new(3.0, 3.0)); // Table 5.13
    let mut tracker = PoseTracker::new(&model, &actuators, cart, hand, gains.0, gains.1, allocator)
        .map_err(|e| e.to_string())?;
    if allocation.starts_with("qp") {
        let mut barriers: Vec<Box<dyn Barrier + Send>> = vec![
            Box::new(Reciprocal::thesis_elbow(THESIS_ELBOW_COORDINATE)),
            Box::new(Reciprocal::thesis_wrist(THESIS_WRIST_COORDINATE)),
        ];
        if allocation == "qp" {
            let w_t = TaskManipulability::new(&model, &[cart, hand]).map_err(|e| e.to_string())?;
            let margin =
                Exponential::critically_damped(w_t, 5e-3, 2.0).map_err(|e| e.to_string())?;
            barriers.push(Box::new(margin));
        }
        tracker = tracker.with_qp(ClfCbfQp::new(7, 1e-5, barriers).map_err(|e| e.to_string())?);
    }
    let mut input = Input::zero(&model);
    let mut rk4 = Rk4::new(&model);
    let dt = 1e-3;
    let steps = (seconds / dt).round() as usize;
    let mut times = Vec::with_capacity(steps);
    for n in 0..steps {
        let t = n as f64 * dt;
        let start = Instant::now();
        let stepped = tracker
            .step(&model, &state, t, &base_ref, &circle)
            .map(|_| ());
        times.push(start.elapsed().as_secs_f64() * 1e6);
        if let Err(e) = stepped {
            return Err(format!("controller failed at t = {t:.3} s: {e}"));
        }
        tracker.apply(&mut input);
        rk4.step(
            |_, s, dx| state_derivative(&model, &mut ws, s, &input, dx),
            &mut state,
            t,
            dt,
        )
        .map_err(|e| format!("simulation failed at t = {t:.3} s: {e}"))?;
    }
    times.sort_by(f64::total_cmp);
    let pct = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
    let [base_error, hand_error] = *tracker.errors();
    println!("{allocation}: {seconds} s at 1 kHz on {}", path.display());
    println!(
        "end effector {:.2e} m / {:.2e} rad off the circle, cart {:.2e} m off its pose",
        hand_error.position(),
        hand_error.attitude(),
        base_error.position()
    );
    println!(
        "controller step [µs]: p50 {:.1}, p90 {:.1}, p99 {:.1}, max {:.1} ({} steps)",
        pct(0.5),
        pct(0.9),
        pct(0.99),
        pct(1.0),
        times.len()
    );
    Ok(())
}
