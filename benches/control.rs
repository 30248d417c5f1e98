//! One control step, `PoseTracker::step` (the feedback-linearization terms, the tracking
//! errors (3.103)–(3.105) and the allocation), on the thesis's `ur10e_rail` model along the
//! states of the thesis's circle run (Table 5.12, Table 5.5's start, 1 kHz, 3 s of the
//! closed loop with the CLF-CBF-QP), for the pseudoinverse, SDA (Table 5.14) and the
//! CLF-CBF-QP (Table 5.15's barriers and p_δ), also with the torque bounds of
//! `tests/torque_bounds.rs` (17 rows), and the recommended QP (the thesis's barriers plus the
//! exponential CBF `w_T ≥ 5e-3` of `tests/circle_tracking.rs`), the QP steps also with the
//! reuse of the previous active set off (`_no_reuse`: Clarabel at every step); beside them, in
//! the same run, the forward dynamics alone and the QP's Clarabel update + solve alone on the
//! same problems.
//!
//! criterion reports medians; for p50 / p99 the bench also times every step one by one
//! (`Instant` around each call, all recorded states, several passes) and prints the
//! percentiles at the end (only under `cargo bench`, not `cargo test --benches`). Ratios go
//! to `docs/PERFORMANCE.md`.

use std::hint::black_box;
use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use smm::model_file::load_model;
use smm_control::settings::{
    AllocationSettings, BarrierSettings, ConditionSettings, FunctionSettings, QpSettings,
    TrackerSettings,
};
use smm_control::{Circle, ClarabelSolver, ConstantPose, DenseQp, PoseTracker};
use smm_dynamics::{
    Input, Model, Rk4, State, Workspace, forward_dynamics, forward_kinematics, state_derivative,
};

const DT: f64 = 1e-3;
const STEPS: usize = 3_000;
/// Passes over the recorded states for the percentiles.
const PASSES: usize = 5;

/// What the bench runs on: the model, the references and the recorded closed loop.
struct Run {
    model: Model,
    base_ref: ConstantPose,
    circle: Circle,
    /// (t, state, the input the QP tracker applied there).
    samples: Vec<(f64, State, Input)>,
    /// The QP (4.53) of each step, as the tracker built it.
    problems: Vec<DenseQp>,
}

fn tracker(model: &Model, name: &str) -> PoseTracker {
    // Table 5.15's QP: the elbow and wrist barriers, p_δ = 10⁻⁵.
    let mut qp = QpSettings {
        reuse_active_set: !name.ends_with("_no_reuse"),
        ..QpSettings::default()
    };
    if name.starts_with("qp_recommended") {
        // w_T ≥ 5e-3, critically damped at λ = 2/s: k₁ = 2λ, k₀ = λ².
        qp.barriers.push(BarrierSettings {
            name: "w_T".into(),
            function: FunctionSettings::TaskManipulability {
                bodies: vec![1, model.n_bodies() - 1],
            },
            condition: ConditionSettings::Exponential {
                h_min: 5e-3,
                k1: 4.0,
                k0: 4.0,
            },
        });
    }
    if name == "qp_torque_bounds" {
        // The bounds of tests/torque_bounds.rs: 17 rows, some binding along the run.
        qp.torque_bounds = Some(vec![3.0, 3.0, 1.0, 1.0, 0.2, 0.1, 0.1]);
    }
    let allocation = match name {
        "sda" => AllocationSettings::thesis_sda(), // Table 5.14
        "pinv" => AllocationSettings::Pseudoinverse,
        _ => AllocationSettings::Qp(qp),
    };
    // Sec. 5.5: the cart and the hand, the seven joints, Table 5.13's gains.
    let settings = TrackerSettings {
        end_effector: model.n_bodies() - 1,
        end_effector_offset: dq::DualQuaternion::IDENTITY,
        allocation,
        ..TrackerSettings::default()
    };
    PoseTracker::from_settings(model, &settings).expect("the thesis tracker is valid")
}

/// The first 3 s of the thesis's circle with the CLF-CBF-QP, recorded step by step.
fn record() -> Run {
    let file =
        load_model(Path::new("models/ur10e_rail.toml")).expect("models/ur10e_rail.toml loads");
    let model = file.model;
    let gamma0 = file.reference_gamma.expect("Table 5.5's configuration");
    let mut state = smm_dynamics::state_from_joints(
        &model,
        &dq::DualQuaternion::IDENTITY,
        &dq::DualQuaternion::ZERO,
        gamma0.as_slice(),
        &[0.0; 7],
    );
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let base_ref = ConstantPose::new(ws.body_pose(1)).expect("a unit pose");
    let circle = Circle::thesis();
    let mut qp = tracker(&model, "qp");
    let (mut input, mut rk4) = (Input::zero(&model), Rk4::new(&model));
    let (mut samples, mut problems) = (Vec::with_capacity(STEPS), Vec::with_capacity(STEPS));
    for n in 0..STEPS {
        let t = n as f64 * DT;
        qp.step(&model, &state, t, &base_ref, &circle)
            .expect("the QP step");
        qp.apply(&mut input);
        samples.push((t, state.clone(), input.clone()));
        problems.push(qp.qp().expect("with the QP").problem().clone());
        rk4.step(
            |_, s, dx| state_derivative(&model, &mut ws, s, &input, dx),
            &mut state,
            t,
            DT,
        )
        .expect("the thesis circle's first 3 s");
    }
    Run {
        model,
        base_ref,
        circle,
        samples,
        problems,
    }
}

/// Percentile lines printed at the end.
static REPORT: Mutex<Vec<String>> = Mutex::new(Vec::new());

fn measuring() -> bool {
    std::env::args().any(|a| a == "--bench")
}

/// Times `f(k)` once per recorded step k, `PASSES` times over, and records p50 / p90 / p99 /
/// max of all the calls, and the p99 and max of each step's fastest pass (what the state
/// costs, without the machine's interruptions) with the step where that max is.
fn percentiles(name: &str, mut f: impl FnMut(usize)) {
    if !measuring() {
        return;
    }
    let mut times = Vec::with_capacity(STEPS * PASSES);
    let mut best = vec![f64::INFINITY; STEPS];
    for _ in 0..PASSES {
        for (k, best) in best.iter_mut().enumerate() {
            let start = Instant::now();
            f(k);
            let us = start.elapsed().as_secs_f64() * 1e6;
            times.push(us);
            *best = best.min(us);
        }
    }
    let worst_state = (0..STEPS)
        .max_by(|&a, &b| best[a].total_cmp(&best[b]))
        .unwrap_or(0);
    let worst_best = best[worst_state];
    times.sort_by(f64::total_cmp);
    best.sort_by(f64::total_cmp);
    let pct = |v: &[f64], p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    REPORT.lock().unwrap().push(format!(
        "{name:<24} p50 {:6.2} µs  p90 {:6.2}  p99 {:6.2}  max {:7.1}  ({} calls) | best of \
         {PASSES} per state: p99 {:6.2}, max {:6.1} at step {worst_state}",
        pct(&times, 0.5),
        pct(&times, 0.9),
        pct(&times, 0.99),
        pct(&times, 1.0),
        times.len(),
        pct(&best, 0.99),
        worst_best,
    ));
}

/// criterion's loop over the recorded steps in turn.
fn cycling(bench: &mut criterion::Bencher, mut f: impl FnMut(usize)) {
    let mut k = 0;
    bench.iter_custom(|iters| {
        let start = Instant::now();
        for _ in 0..iters {
            f(k);
            k = (k + 1) % STEPS;
        }
        start.elapsed()
    });
}

fn control(c: &mut Criterion) {
    let run = record();
    let Run {
        model,
        base_ref,
        circle,
        samples,
        problems,
    } = &run;
    let mut g = c.benchmark_group("control_step_ur10e_rail");
    g.measurement_time(Duration::from_secs(5));

    let mut ws = Workspace::new(model);
    let mut dynamics = |k: usize| {
        let (_, state, input) = &samples[k];
        forward_dynamics(model, &mut ws, black_box(state), input).expect("dynamics");
    };
    percentiles("forward_dynamics", &mut dynamics);
    g.bench_function("forward_dynamics", |b| cycling(b, &mut dynamics));

    let mut solver = ClarabelSolver::new(8, 3)
        .expect("3 rows")
        .with_active_set_reuse(false);
    let mut qp_alone = |k: usize| {
        black_box(
            solver
                .solve(black_box(&problems[k]))
                .expect("the recorded QP"),
        );
    };
    percentiles("qp_solve_alone", &mut qp_alone);
    g.bench_function("qp_solve_alone", |b| cycling(b, &mut qp_alone));

    for name in [
        "pinv",
        "sda",
        "qp",
        "qp_no_reuse",
        "qp_torque_bounds",
        "qp_recommended",
        "qp_recommended_no_reuse",
    ] {
        let mut tracker = tracker(model, name);
        let mut step = |k: usize| {
            let (t, state, _) = &samples[k];
            black_box(
                tracker
                    .step(model, black_box(state), *t, base_ref, circle)
                    .expect("the step"),
            );
        };
        percentiles(&format!("step_{name}"), &mut step);
        g.bench_function(format!("step_{name}"), |b| cycling(b, &mut step));
    }
    g.finish();
    let report = REPORT.lock().unwrap();
    if !report.is_empty() {
        println!("\nPer-call times over the {STEPS} recorded states × {PASSES} passes:");
        for line in report.iter() {
            println!("  {line}");
        }
    }
}

criterion_group!(benches, control);
criterion_main!(benches);
