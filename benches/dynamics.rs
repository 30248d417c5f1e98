//! One evaluation of the dynamics in the same run: the articulated-body solver (the default),
//! the tree elimination of (2.79) and the dense Algorithm 1, on the thesis's UR10e-on-rail
//! model, the two-arm spacecraft and serial chains of 8 to 128 bodies; the reactions on
//! request; the controller's linearization (one factorization and `1 + m` solves against
//! `1 + m` full evaluations); one RK4 step. Ratios go to `docs/PERFORMANCE.md`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dq::{DualQuaternion, Quaternion};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use smm_dynamics::dense::{DenseWorkspace, forward_dynamics_dense};
use smm_dynamics::tree::{TreeWorkspace, forward_dynamics_tree};
use smm_dynamics::{
    Body, Input, JointSpec, JointType, Model, ModelBuilder, Rk4, State, Terms, UnitInput,
    Workspace, factorize, forward_dynamics, joint_reactions, set_body_velocities, solve,
    solve_units_into, state_derivative,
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
        g.bench_with_input(BenchmarkId::new("aba", n), &n, |bench, _| {
            bench.iter(|| forward_dynamics(&model, &mut ws, black_box(&state), &input))
        });
        let mut tree = TreeWorkspace::new(&model);
        g.bench_with_input(BenchmarkId::new("tree", n), &n, |bench, _| {
            bench.iter(|| {
                forward_dynamics_tree(&model, &mut ws, &mut tree, black_box(&state), &input)
            })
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

/// A bundled model at its reference configuration, moving.
fn bundled(path: &str) -> (Model, State, Input) {
    let file = smm::model_file::load_model(std::path::Path::new(path)).expect("the model loads");
    let model = file.model;
    let (mut state, input) = moving(&model);
    if let Some(g) = file.reference_gamma {
        state.gamma_mut().copy_from_slice(g.as_slice());
    }
    let mut ws = Workspace::new(&model);
    let rates: Vec<f64> = (0..model.dof())
        .map(|k| 0.3 * (k as f64 + 1.0).sin())
        .collect();
    set_body_velocities(&model, &mut ws, &mut state, &DualQuaternion::ZERO, &rates);
    (model, state, input)
}

/// The thesis testbed at Table 5.5's configuration, and the two-arm spacecraft: every solver,
/// the reactions, the linearization, an RK4 step.
fn bundled_models(c: &mut Criterion) {
    for (name, path) in [
        ("ur10e_rail", "models/ur10e_rail.toml"),
        ("two_arm_spacecraft", "models/two_arm_spacecraft.toml"),
    ] {
        let (model, state, input) = bundled(path);
        let mut ws = Workspace::new(&model);
        let mut tree = TreeWorkspace::new(&model);
        let mut dense = DenseWorkspace::new(&model);
        let mut reactions = vec![0.0; model.n_reactions()];
        let mut g = c.benchmark_group(format!("dynamics_{name}"));
        g.bench_function("aba", |bench| {
            bench.iter(|| forward_dynamics(&model, &mut ws, black_box(&state), &input))
        });
        g.bench_function("aba_with_reactions", |bench| {
            bench.iter(|| {
                forward_dynamics(&model, &mut ws, black_box(&state), &input).unwrap();
                joint_reactions(&model, &ws, &mut reactions)
            })
        });
        g.bench_function("tree", |bench| {
            bench.iter(|| {
                forward_dynamics_tree(&model, &mut ws, &mut tree, black_box(&state), &input)
            })
        });
        g.bench_function("dense", |bench| {
            bench.iter(|| {
                forward_dynamics_dense(&model, &mut ws, &mut dense, black_box(&state), &input)
            })
        });
        // The linearization's 1 + m right-hand sides, m = D: one factorization, the drift's
        // solve and the D unit solves at once (as `Linearization::update`), against 1 + D
        // full evaluations.
        let mut unit = Input::zero(&model);
        let units: Vec<UnitInput> = (0..model.dof()).map(UnitInput::Actuation).collect();
        let mut h = DMatrix::zeros(model.dof(), units.len());
        let mut psi = DMatrix::zeros(6 * model.n_bodies(), units.len());
        g.bench_function("linearization_factorized", |bench| {
            bench.iter(|| {
                factorize(&model, &mut ws, black_box(&state)).unwrap();
                solve(&model, &mut ws, &state, &input, Terms::DriftAndInput).unwrap();
                solve_units_into(&model, &mut ws, &state, &units, &mut h, &mut psi).unwrap();
            })
        });
        g.bench_function("linearization_full_evaluations", |bench| {
            bench.iter(|| {
                forward_dynamics(&model, &mut ws, black_box(&state), &input).unwrap();
                for k in 0..model.dof() {
                    unit.joint_actuation.fill(0.0);
                    unit.joint_actuation[k] = 1.0;
                    forward_dynamics(&model, &mut ws, &state, &unit).unwrap();
                }
            })
        });
        g.bench_function("rk4_step", |bench| rk4_from(bench, &model, &state, &input));
        g.finish();
    }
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

criterion_group!(benches, bundled_models, solvers, rk4_step);
criterion_main!(benches);
