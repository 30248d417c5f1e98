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

use std::error::Error;
use std::path::Path;
use std::time::Instant;

use dq::DualQuaternion;
use smm::model_file::load_model;
use smm_control::controller::Tracking;
use smm_control::settings::{
    AllocationSettings, BarrierSettings, ConditionSettings, FunctionSettings, QpSettings,
    TrackerSettings,
};
use smm_control::{Circle, ClosedLoop, Integrator};
use smm_dynamics::state_from_joints;

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let allocation = args.next().unwrap_or_else(|| "pinv".into());
    let seconds: f64 = args.next().map_or(Ok(10.0), |s| s.parse())?;
    let settings = settings(&allocation);

    // The set-up: the model, its state at Table 5.5's configuration, the tracker holding the
    // cart and following the circle, the closed loop.
    let file = load_model(&Path::new(env!("CARGO_MANIFEST_DIR")).join("models/ur10e_rail.toml"))?;
    let gamma0 = file.reference_gamma.ok_or("no reference configuration")?;
    let (model, rest) = (file.model, [0.0; 7]);
    let (at_rest, unmoved) = (DualQuaternion::ZERO, DualQuaternion::IDENTITY);
    let state = state_from_joints(&model, &unmoved, &at_rest, gamma0.as_slice(), &rest);
    let tracking = Tracking::holding_base(&model, &state, &settings, Box::new(Circle::thesis()))?;
    let mut closed = ClosedLoop::new(model, state, Integrator::Rk4 { step: 1e-3 })
        .with_controller(Box::new(tracking), 1e3)?;

    let mut times = Vec::with_capacity((seconds * 1e3) as usize + 1);
    while closed.time() < seconds - 1e-9 {
        let start = Instant::now();
        closed.control()?;
        times.push(start.elapsed().as_secs_f64() * 1e6);
        closed.advance_to(closed.next_control_time(), &mut |_| false)?;
    }
    times.sort_by(f64::total_cmp);
    let pct = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
    let tracker = closed
        .controller()
        .and_then(|c| c.tracker())
        .ok_or("no tracker")?;
    let [base_error, hand_error] = *tracker.errors();
    println!("{allocation}: {seconds} s at 1 kHz on models/ur10e_rail.toml");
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

/// The thesis's tracker (Sec. 5.5, Table 5.13) with the allocation named on the command line.
fn settings(allocation: &str) -> TrackerSettings {
    let mut qp = QpSettings::default(); // Table 5.15
    if allocation == "qp" {
        qp.barriers.push(BarrierSettings {
            name: "w_T".into(),
            function: FunctionSettings::TaskManipulability { bodies: vec![1, 7] },
            condition: ConditionSettings::Exponential {
                h_min: 5e-3,
                k1: 4.0,
                k0: 4.0,
            },
        });
    }
    TrackerSettings {
        allocation: match allocation {
            "sda" => AllocationSettings::thesis_sda(), // Table 5.14
            "qp" | "qp-thesis" => AllocationSettings::Qp(qp),
            _ => AllocationSettings::Pseudoinverse,
        },
        ..TrackerSettings::default()
    }
}
