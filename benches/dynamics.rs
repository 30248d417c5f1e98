//! One evaluation of the dynamics, tree-structured solver against the dense Algorithm 1 in the
//! same run, on the thesis's UR10e-on-rail model and on serial chains of 8 to 128 bodies; one
//! RK4 step. Ratios go to
//! `docs/PERFORMANCE.md`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dq::{DualQuaternion, Quaternion};
use nalgebra::{DVector, Matrix3, Vector3};
use smm_dynamics::dense::{DenseWorkspace, forward_dynamics_dense};
use smm_dynamics::{
    Body, Input, JointSpec, JointType, Model, ModelBuilder, Rk4, State, Workspace,
    forward_dynamics, set_body_velocities, state_derivative,
};

/// A serial chain of `n` bodies on a 1000 kg base: revolute joints whose axes turn by 90° from
/// one joint to the next, links 0.3 m long.
fn chain(n: usize) -> Model {
    let mut b = ModelBuilder::new();
    b.body(Body {
        name: "b0".into(),
        mass: 1000.0,
        inertia: Matrix3::identity() * 300.0,
    });
    for k in 1..n {
        b.body(Body {
            name: format!("b{k}"),
            mass: 2.0,
            inertia: Matrix3::from_diagonal(&Vector3::new(0.02, 0.015, 0.01)),
        });
        let axis = if k % 2 == 0 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        b.joint(JointSpec {
            name: format!("j{k}"),
            kind: JointType::Revolute,
            parent: format!("b{}", k - 1),
            child: format!("b{k}"),
            q_joint_parent: Quaternion::from_axis_angle(axis, std::f64::consts::FRAC_PI_2),
            r_joint_parent: Vector3::new(0.0, 0.0, 0.15),
            q_child_joint: Quaternion::IDENTITY,
            r_child_joint: Vector3::new(0.0, 0.0, 0.15),
        });
    }
    b.build().expect("the benchmark chain is valid")
}

/// A moving state and a nonzero input for `model`.
fn moving(model: &Model) -> (State, Input) {
    let mut ws = Workspace::new(model);
    let mut state = State::new(model);
    for (k, g) in state.gamma_mut().iter_mut().enumerate() {
        *g = 0.3 * (k as f64).sin();
    }
    let rates: Vec<f64> = (0..model.dof()).map(|k| 0.2 * (k as f64).cos()).collect();
    let w_base = DualQuaternion::pure(
        Vector3::new(0.01, -0.02, 0.03),
        Vector3::new(0.1, 0.0, -0.1),
    );
    set_body_velocities(model, &mut ws, &mut state, &w_base, &rates);
    let mut input = Input::zero(model);
    input.joint_actuation = DVector::from_fn(model.dof(), |k, _| (k as f64).cos());
    (state, input)
}

fn solvers(c: &mut Criterion) {
    let mut g = c.benchmark_group("dynamics_chain");
    for n in [8, 16, 32, 64, 128] {
        let model = chain(n);
        let (state, input) = moving(&model);
        let mut ws = Workspace::new(&model);
        g.bench_with_input(BenchmarkId::new("tree", n), &n, |bench, _| {
            bench.iter(|| forward_dynamics(&model, &mut ws, black_box(&state), &input))
        });
        if n <= 32 {
            let mut dense = DenseWorkspace::new(&model);
            g.bench_with_input(BenchmarkId::new("dense", n), &n, |bench, _| {
                bench.iter(|| {
                    forward_dynamics_dense(&model, &mut ws, &mut dense, black_box(&state), &input)
                })
            });
        }
    }
    g.finish();
}

/// The thesis testbed, dense against tree, at Table 5.5's configuration moving as Table 5.11.
fn ur10e(c: &mut Criterion) {
    let file = smm::model_file::load_model(std::path::Path::new("models/ur10e_rail.toml"))
        .expect("models/ur10e_rail.toml loads");
    let model = file.model;
    let (mut state, input) = moving(&model);
    if let Some(g) = file.reference_gamma {
        state.gamma_mut().copy_from_slice(g.as_slice());
    }
    let mut ws = Workspace::new(&model);
    let rates = [0.0, 0.3, 0.0, 0.3, -0.1, -0.2, 0.0];
    set_body_velocities(&model, &mut ws, &mut state, &DualQuaternion::ZERO, &rates);
    let mut dense = DenseWorkspace::new(&model);
    let mut g = c.benchmark_group("dynamics_ur10e_rail");
    g.bench_function("tree", |bench| {
        bench.iter(|| forward_dynamics(&model, &mut ws, black_box(&state), &input))
    });
    g.bench_function("dense", |bench| {
        bench
            .iter(|| forward_dynamics_dense(&model, &mut ws, &mut dense, black_box(&state), &input))
    });
    g.bench_function("rk4_step", |bench| rk4_from(bench, &model, &state, &input));
    g.finish();
}

/// One RK4 step of 1 ms from `start`, the state reset before each.
fn rk4_from(bench: &mut criterion::Bencher, model: &Model, start: &State, input: &Input) {
    let (mut ws, mut rk4, mut state) = (Workspace::new(model), Rk4::new(model), start.clone());
    bench.iter(|| {
        state.x.copy_from(&start.x);
        rk4.step(
            |_, s, dx| state_derivative(model, &mut ws, s, input, dx),
            &mut state,
            0.0,
            1e-3,
        )
    })
}

fn rk4_step(c: &mut Criterion) {
    let model = chain(8);
    let (start, input) = moving(&model);
    c.bench_function("rk4_step_chain8", |bench| {
        rk4_from(bench, &model, &start, &input)
    });
}

criterion_group!(benches, ur10e, solvers, rk4_step);
criterion_main!(benches);
