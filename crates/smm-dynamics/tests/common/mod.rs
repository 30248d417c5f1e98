//! Models and states made up for tests: random trees of every joint type, seeded.
#![allow(dead_code)] // each test binary uses a different part

use dq::{DualQuaternion, Quaternion};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use smm_dynamics::{
    Body, Input, JointSpec, JointType, Model, ModelBuilder, State, Terms, UnitInput, Workspace,
    factorize, forward_dynamics, inverse_dynamics, joint_reactions, set_body_velocities, solve,
    solve_unit, solve_unit_into, solve_units_into,
};
use smm_testkit::{SplitMix64, relative_gap};

/// Random test data from the shared seeded generator.
pub struct Rng(SplitMix64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(SplitMix64::new(seed))
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.range(lo, hi)
    }

    pub fn vector(&mut self, scale: f64) -> Vector3<f64> {
        Vector3::new(
            self.uniform(-scale, scale),
            self.uniform(-scale, scale),
            self.uniform(-scale, scale),
        )
    }

    pub fn rotation(&mut self) -> Quaternion {
        loop {
            let q = Quaternion::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            if q.norm() > 0.2 {
                return q.normalize();
            }
        }
    }

    /// The inertia of a rigid body with principal moments in [lo, hi), randomly turned: the
    /// moments `I_x = b + c`, `I_y = a + c`, `I_z = a + b` of second moments `a, b, c` of the
    /// mass drawn in [lo/2, hi/2), so that they satisfy the triangle inequality.
    pub fn inertia(&mut self, lo: f64, hi: f64) -> Matrix3<f64> {
        let r = self.rotation().to_rotation_matrix();
        let (a, b, c) = (
            self.uniform(lo / 2.0, hi / 2.0),
            self.uniform(lo / 2.0, hi / 2.0),
            self.uniform(lo / 2.0, hi / 2.0),
        );
        let d = Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b));
        let i = r * d * r.transpose();
        (i + i.transpose()) * 0.5
    }
}

/// A random tree of `n` bodies: each new body hangs from a random earlier one through a joint
/// whose type cycles through `kinds`.
pub fn random_tree(rng: &mut Rng, n: usize, kinds: &[JointType], base_mass: f64) -> Model {
    random_model(rng, n, kinds, base_mass, false)
}

/// A random serial chain of `n` bodies, joint types cycling through `kinds`.
pub fn random_chain(rng: &mut Rng, n: usize, kinds: &[JointType], base_mass: f64) -> Model {
    random_model(rng, n, kinds, base_mass, true)
}

fn random_model(
    rng: &mut Rng,
    n: usize,
    kinds: &[JointType],
    base_mass: f64,
    chain: bool,
) -> Model {
    random_builder(rng, n, kinds, base_mass, chain)
        .build()
        .expect("random tree is valid")
}

/// A random tree as [`random_tree`]'s, with joint `j{k}` of type `kinds[(k − 1) % len]`, not yet
/// built.
pub fn random_builder(
    rng: &mut Rng,
    n: usize,
    kinds: &[JointType],
    base_mass: f64,
    chain: bool,
) -> ModelBuilder {
    let mut b = ModelBuilder::new();
    b.body(Body {
        name: "base".into(),
        mass: base_mass,
        inertia: rng.inertia(0.5, 2.0) * base_mass,
    });
    for k in 1..n {
        let parent = if chain || k == 1 {
            k - 1
        } else {
            (rng.next_u64() % k as u64) as usize
        };
        b.body(Body {
            name: format!("b{k}"),
            mass: rng.uniform(0.5, 5.0),
            inertia: rng.inertia(0.01, 0.2),
        });
        b.joint(JointSpec {
            name: format!("j{k}"),
            kind: kinds[(k - 1) % kinds.len()],
            parent: if parent == 0 {
                "base".into()
            } else {
                format!("b{parent}")
            },
            child: format!("b{k}"),
            q_joint_parent: rng.rotation(),
            r_joint_parent: rng.vector(0.5),
            q_child_joint: rng.rotation(),
            r_child_joint: rng.vector(0.5),
        });
    }
    b
}

/// A consistent random state: random base pose and velocity, coordinates and rates.
pub fn random_state(rng: &mut Rng, model: &Model, ws: &mut Workspace) -> State {
    let mut s = State::new(model);
    s.set_q_base(&DualQuaternion::from_rotation_translation_reference(
        rng.rotation(),
        rng.vector(1.0),
    ));
    for g in s.gamma_mut() {
        *g = rng.uniform(-1.2, 1.2);
    }
    let w_base = DualQuaternion::pure(rng.vector(0.3), rng.vector(0.3));
    let rates: Vec<f64> = (0..model.dof()).map(|_| rng.uniform(-1.0, 1.0)).collect();
    set_body_velocities(model, ws, &mut s, &w_base, &rates);
    s
}

/// Random actuation on every joint and the base, and random exogenous wrenches.
pub fn random_input(rng: &mut Rng, model: &Model) -> Input {
    let mut u = Input::zero(model);
    u.base_wrench = DualQuaternion::pure(rng.vector(5.0), rng.vector(5.0));
    u.joint_actuation = DVector::from_fn(model.dof(), |_, _| rng.uniform(-3.0, 3.0));
    for w in &mut u.body_wrenches {
        *w = DualQuaternion::pure(rng.vector(2.0), rng.vector(2.0));
    }
    u
}

pub const ALL_KINDS: [JointType; 5] = [
    JointType::Revolute,
    JointType::Prismatic,
    JointType::Spherical,
    JointType::Cylindrical,
    JointType::Cartesian,
];

/// After a forward dynamics of `state` under `input` in `ws`: inverse dynamics of its
/// accelerations gives back `actuation` and `input`'s base wrench, and its reactions are the
/// forward solve's, each to 1e-10 relative (`what` names the case).
pub fn assert_inverse_dynamics_inverts(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    input: &Input,
    actuation: &[f64],
    what: &str,
) {
    let (base_acc, gamma_ddot) = (ws.y_dot(0), ws.gamma_ddot().clone());
    let mut t_forward = vec![0.0; model.n_reactions()];
    joint_reactions(model, ws, &mut t_forward).unwrap();
    let mut tau = vec![0.0; model.dof()];
    let base_wrench = inverse_dynamics(
        model,
        ws,
        state,
        &base_acc,
        gamma_ddot.as_slice(),
        &input.body_wrenches,
        &mut tau,
    )
    .unwrap();
    assert!(relative_gap(&tau, actuation) < 1e-10, "{what}: actuation");
    let (ours, given) = (base_wrench.to_vec8(), input.base_wrench.to_vec8());
    assert!(
        relative_gap(ours.as_slice(), given.as_slice()) < 1e-10,
        "{what}: base wrench"
    );
    let mut t_inverse = vec![0.0; model.n_reactions()];
    joint_reactions(model, ws, &mut t_inverse).unwrap();
    assert!(
        relative_gap(&t_inverse, &t_forward) < 1e-10,
        "{what}: reactions"
    );
}

/// `ν̇ = [v̇_b, ω̇_b, Γ̈]` of the last dynamics evaluation in `ws`.
pub fn generalized_acceleration(model: &Model, ws: &Workspace) -> DVector<f64> {
    let a = ws.y_dot(0);
    let mut nu_dot = DVector::zeros(6 + model.dof());
    nu_dot.fixed_rows_mut::<3>(0).copy_from(&a.d.vector());
    nu_dot.fixed_rows_mut::<3>(3).copy_from(&a.r.vector());
    nu_dot.rows_mut(6, model.dof()).copy_from(ws.gamma_ddot());
    nu_dot
}

/// How far `Φ + Ψ u` over one factorization is from the full solve of `input` at `state`:
/// the relative gap between every body's `𝒴̇` and `Γ̈` of [`forward_dynamics`] and those of
/// the drift (the exogenous wrenches, no actuation) plus the input-only response to each
/// joint's actuation and to the base wrench.
pub fn superposition_gap(model: &Model, ws: &mut Workspace, state: &State, input: &Input) -> f64 {
    let n = model.n_bodies();
    let flat = |ws: &Workspace| -> Vec<f64> {
        let mut v: Vec<f64> = (0..n)
            .flat_map(|i| ws.y_dot(i).to_vec8().as_slice().to_vec())
            .collect();
        v.extend_from_slice(ws.gamma_ddot().as_slice());
        v
    };
    forward_dynamics(model, ws, state, input).unwrap();
    let full = flat(ws);
    let mut drift_input = input.clone();
    drift_input.base_wrench = DualQuaternion::ZERO;
    drift_input.joint_actuation.fill(0.0);
    factorize(model, ws, state).unwrap();
    solve(model, ws, state, &drift_input, Terms::DriftAndInput).unwrap();
    let mut sum = flat(ws);
    let mut unit = Input::zero(model);
    for k in 0..model.dof() {
        unit.joint_actuation.fill(0.0);
        unit.joint_actuation[k] = 1.0;
        solve(model, ws, state, &unit, Terms::InputOnly).unwrap();
        for (s, r) in sum.iter_mut().zip(flat(ws)) {
            *s += input.joint_actuation[k] * r;
        }
    }
    let mut base = Input::zero(model);
    base.base_wrench = input.base_wrench;
    solve(model, ws, state, &base, Terms::InputOnly).unwrap();
    for (s, r) in sum.iter_mut().zip(flat(ws)) {
        *s += r;
    }
    relative_gap(&full, &sum)
}

/// Asserts that [`solve_unit`] of every unit input — each coordinate's actuation, each base
/// wrench component — gives exactly (`==`, so up to the sign of a zero) the [`Terms::InputOnly`]
/// solve of the input built with that entry at 1: every body's `𝒴̇`, `Γ̈` and the reactions;
/// that [`solve_unit_into`] writes the same `Γ̈` and `𝒴̇` into its slices, and
/// [`solve_units_into`] into the columns of its matrices, all the units at once.
pub fn assert_unit_solves_are_input_only_solves(model: &Model, state: &State, what: &str) {
    let (mut ws, mut reference) = (Workspace::new(model), Workspace::new(model));
    let mut into = Workspace::new(model);
    factorize(model, &mut ws, state).unwrap();
    factorize(model, &mut reference, state).unwrap();
    factorize(model, &mut into, state).unwrap();
    let units: Vec<UnitInput> = (0..model.dof())
        .map(UnitInput::Actuation)
        .chain((0..6).map(UnitInput::BaseWrench))
        .collect();
    let (d, n6) = (model.dof(), 6 * model.n_bodies());
    let mut batched_gamma_ddot = DMatrix::from_element(d, units.len(), f64::NAN);
    let mut batched_y_dot = DMatrix::from_element(n6, units.len(), f64::NAN);
    solve_units_into(
        model,
        &mut into,
        state,
        &units,
        &mut batched_gamma_ddot,
        &mut batched_y_dot,
    )
    .unwrap();
    let outputs = |ws: &Workspace| {
        let mut reactions = vec![0.0; model.n_reactions()];
        joint_reactions(model, ws, &mut reactions).unwrap();
        let y_dot: Vec<DualQuaternion> = (0..model.n_bodies()).map(|i| ws.y_dot(i)).collect();
        (y_dot, ws.gamma_ddot().clone(), reactions)
    };
    for (c, &unit) in units.iter().enumerate() {
        let mut input = Input::zero(model);
        match unit {
            UnitInput::Actuation(k) => input.joint_actuation[k] = 1.0,
            UnitInput::BaseWrench(k) => {
                let mut tilde = dq::Vector6::zeros();
                tilde[k] = 1.0;
                input.base_wrench = DualQuaternion::from_vec6(&tilde);
            }
        }
        solve(model, &mut reference, state, &input, Terms::InputOnly).unwrap();
        solve_unit(model, &mut ws, state, unit).unwrap();
        assert!(
            outputs(&ws) == outputs(&reference),
            "{what}: {unit:?} differs from its input-only solve"
        );
        let mut gamma_ddot = vec![f64::NAN; model.dof()];
        let mut y_dot = vec![f64::NAN; 6 * model.n_bodies()];
        solve_unit_into(model, &mut into, state, unit, &mut gamma_ddot, &mut y_dot).unwrap();
        let expected: Vec<f64> = (0..model.n_bodies())
            .flat_map(|i| reference.y_dot(i).to_vec6().as_slice().to_vec())
            .collect();
        assert!(
            gamma_ddot == reference.gamma_ddot().as_slice() && y_dot == expected,
            "{what}: {unit:?} written into slices differs from its input-only solve"
        );
        assert!(
            batched_gamma_ddot.column(c).as_slice() == gamma_ddot.as_slice()
                && batched_y_dot.column(c).as_slice() == y_dot.as_slice(),
            "{what}: {unit:?} solved with the others differs from its own solve"
        );
    }
}
