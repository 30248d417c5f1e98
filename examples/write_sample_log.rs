//! Writes a short synthetic MCAP run log (`docs/mcap.md`) of the thesis's UR10e on its rail:
//! the joints swing sinusoidally, the frames, energy, momentum, CoM and manipulability are the
//! real ones of that motion (forward kinematics of `models/ur10e_rail.toml`); tracking errors,
//! barriers, QP and phase are made-up but plausible. `tests/python/test_mcap_log.py` reads it
//! with the official `mcap` package; `tests/mcap_log.rs` uses the same samples.
//!
//! ```text
//! cargo run --release --example write_sample_log -- PATH [SECONDS [RATE_HZ]]
//! ```
//! prints one JSON line: samples, messages, bytes, write wall time [s], messages/s.

use std::path::Path;
use std::time::Instant;

use dq::DualQuaternion;
use nalgebra::{DMatrix, Vector3};
use smm::log::{LogError, LogMeta, McapLog};
use smm::model_file::load_model;
use smm::sample::{BarrierSample, QpSample, Sample, TrackingSample};
use smm::summary::Summary;
use smm_dynamics::{
    Model, State, Workspace, body_jacobian, diagnostics, manipulability, set_body_velocities,
};

/// The model the samples are of.
pub const MODEL: &str = "models/ur10e_rail.toml";

/// The model file, and Table 5.5's configuration.
pub fn model() -> (Model, Vec<f64>) {
    let file = load_model(Path::new(MODEL)).expect("the thesis model loads");
    let gamma0 = file.reference_gamma.expect("Table 5.5's configuration");
    (file.model, gamma0.as_slice().to_vec())
}

/// `seconds × rate` samples from t = 0, every field filled.
pub fn synthetic_samples(model: &Model, gamma0: &[f64], seconds: f64, rate: f64) -> Vec<Sample> {
    let n = (seconds * rate).round() as usize;
    let d = model.dof();
    let hand = model.n_bodies() - 1;
    let mut ws = Workspace::new(model);
    let mut state = State::new(model);
    let mut jac = DMatrix::zeros(8, d);
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 / rate;
        let mut gamma = vec![0.0; d];
        let mut gamma_dot = vec![0.0; d];
        for i in 0..d {
            let (a, w, phase) = (0.2 / (1.0 + i as f64), 0.5 + 0.1 * i as f64, 0.3 * i as f64);
            gamma[i] = gamma0[i] + a * (w * t + phase).sin();
            gamma_dot[i] = a * w * (w * t + phase).cos();
        }
        state.gamma_mut().copy_from_slice(&gamma);
        set_body_velocities(
            model,
            &mut ws,
            &mut state,
            &DualQuaternion::ZERO,
            &gamma_dot,
        );
        body_jacobian(model, &ws, &gamma, hand, &mut jac);
        let h = diagnostics::dual_momentum(model, &ws, &state).to_vec8();
        let com = diagnostics::center_of_mass(model, &ws);
        let w = manipulability(&jac);
        let decay = (-0.3 * t).exp();
        let pose_error = |s: f64| {
            let q = DualQuaternion::from_rotation_translation_reference(
                dq::Quaternion::from_axis_angle(Vector3::z(), 0.1 * s * decay),
                Vector3::new(0.05, -0.02, 0.01) * s * decay,
            );
            <[f64; 8]>::try_from(q.to_vec8().as_slice()).expect("8 entries")
        };
        let velocity_error = |s: f64| {
            let v = [0.0, 0.01, -0.02, 0.03, 0.0, -0.001, 0.002, 0.004];
            v.map(|x| x * s * decay * (2.0 * t).cos())
        };
        let tracking = TrackingSample {
            bodies: [1, hand],
            dual_pose_error: [pose_error(1.0), pose_error(2.0)],
            dual_velocity_error: [velocity_error(1.0), velocity_error(2.0)],
            position_error: [0.055 * decay, 0.11 * decay],
            attitude_error: [0.1 * decay, 0.2 * decay],
            lyapunov: 0.5 * decay * decay,
        };
        let barriers = vec![
            BarrierSample {
                name: "w_T".into(),
                h: w - 5e-3,
                value: 1.0 / (w - 5e-3),
            },
            BarrierSample {
                name: "elbow".into(),
                h: 2.5 - gamma[3].abs(),
                value: 2.4 - gamma[3].abs(),
            },
        ];
        out.push(Sample {
            t,
            joint_actuation: (0..d)
                .map(|i| 10.0 * (t + i as f64).sin() * decay)
                .collect(),
            base_wrench: [0.0, 0.0, 0.0, 0.0, 0.0, 1e-3 * t],
            reactions: (0..model.n_reactions())
                .map(|i| (i as f64 - 10.0) * (0.7 * t).cos())
                .collect(),
            body_poses: (0..model.n_bodies()).map(|i| ws.body_pose(i)).collect(),
            joint_frame_poses: (0..model.n_joints())
                .map(|j| ws.joint_frame_pose(j))
                .collect(),
            kinetic_energy: diagnostics::kinetic_energy(model, &state),
            dual_momentum: <[f64; 8]>::try_from(h.as_slice()).expect("8 entries"),
            center_of_mass: [com.x, com.y, com.z],
            manipulability: w,
            tracking: Some(tracking),
            barriers,
            qp: Some(QpSample {
                status: "Solved".into(),
                source: if k % 50 == 0 {
                    "Raw".into()
                } else {
                    "Polished".into()
                },
                iterations: 7 + (k % 4) as u32,
                delta: if k % 10 == 0 { 1e-4 * decay } else { 0.0 },
                solve_time_us: 40.0 + (k % 7) as f64,
            }),
            phase: Some(match t {
                t if t < 0.5 * seconds => "Relocating",
                t if t < 0.75 * seconds => "Settling",
                _ => "Tracking",
            }),
            task_sigma_min: Some(0.03 + 0.01 * decay),
            monitors: Vec::new(),
            gamma,
            gamma_dot,
        });
    }
    out
}

/// A summary of the samples.
pub fn summary(samples: &[Sample]) -> Summary {
    let last = samples.last();
    let d = samples.first().map_or(0, |s| s.joint_actuation.len());
    Summary {
        scenario: "synthetic".into(),
        outcome: "completed".into(),
        simulated_time: last.map_or(0.0, |s| s.t),
        steps: samples.len() as u64 * 10,
        wall_time: 0.25,
        real_time_factor: last.map_or(0.0, |s| s.t) / 0.25,
        position_error_max: Some(0.11),
        position_error_final: last
            .and_then(|s| s.tracking.as_ref())
            .map(|tr| tr.position_error[1]),
        attitude_error_max: Some(0.2),
        attitude_error_final: last
            .and_then(|s| s.tracking.as_ref())
            .map(|tr| tr.attitude_error[1]),
        manipulability_min: samples.iter().map(|s| s.manipulability).reduce(f64::min),
        task_sigma_min: samples
            .iter()
            .filter_map(|s| s.task_sigma_min)
            .reduce(f64::min),
        barrier_min: vec![("w_T".into(), 1e-3), ("elbow".into(), 0.5)],
        monitor_min: Vec::new(),
        actuation_max: (0..d)
            .map(|i| {
                samples
                    .iter()
                    .map(|s| s.joint_actuation[i].abs())
                    .fold(0.0, f64::max)
            })
            .collect(),
        energy_drift: None,
        momentum_drift: None,
        qp_fallbacks: 0,
        qp_clarabel: 3,
        qp_relaxed: samples
            .iter()
            .filter(|s| s.qp.as_ref().is_some_and(|q| q.delta > 0.0))
            .count() as u64,
        non_finite: Vec::new(),
    }
}

/// The scenario text stored in the synthetic log's metadata.
pub const SCENARIO_TEXT: &str =
    "# synthetic\nname = \"synthetic\"\nmodel = \"models/ur10e_rail.toml\"\n";

/// Writes `samples` to `path` on `channels` (empty: all) and finishes with their summary.
pub fn write_log(
    path: &Path,
    model: &Model,
    samples: &[Sample],
    channels: &[String],
) -> Result<McapLog, LogError> {
    let meta = LogMeta {
        scenario_name: "synthetic",
        scenario_origin: "examples/write_sample_log.rs",
        scenario_text: SCENARIO_TEXT,
        model,
        visuals: &[],
        smm_version: env!("CARGO_PKG_VERSION"),
    };
    let mut log = McapLog::create(path, &meta, channels)?;
    for s in samples {
        log.write(s)?;
    }
    log.finish(&summary(samples))?;
    Ok(log)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: write_sample_log PATH [SECONDS [RATE_HZ]]");
        std::process::exit(2);
    };
    let arg = |i: usize, default: f64| {
        args.get(i)
            .map_or(default, |a| a.parse().expect("a number"))
    };
    let (seconds, rate) = (arg(1, 2.0), arg(2, 50.0));
    let (model, gamma0) = model();
    let samples = synthetic_samples(&model, &gamma0, seconds, rate);
    let start = Instant::now();
    let log = match write_log(Path::new(path), &model, &samples, &[]) {
        Ok(log) => log,
        Err(e) => {
            eprintln!("write_sample_log: {e}");
            std::process::exit(1);
        }
    };
    let wall = start.elapsed().as_secs_f64();
    let messages = log.message_count();
    drop(log);
    let bytes = std::fs::metadata(path).map_or(0, |m| m.len());
    println!(
        "{{\"samples\": {}, \"messages\": {messages}, \"bytes\": {bytes}, \"wall_time\": {wall}, \
         \"messages_per_second\": {}}}",
        samples.len(),
        messages as f64 / wall
    );
}
