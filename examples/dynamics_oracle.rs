//! Prints a model and random states, inputs and our forward dynamics as JSON, for an independent
//! rigid-body library (Pinocchio, `tests/python/test_pinocchio_oracle.py`) to check.
//!
//! ```sh
//! cargo run --release --example dynamics_oracle -- models/ur10e_rail.toml --samples 20 --seed 1
//! cargo run --release --example dynamics_oracle -- --random-tree 9 --seed 3   # all joint types
//! cargo run --release --example dynamics_oracle -- models/scu_chain.toml --rest
//! ```
//!
//! Each sample is a consistent state: a random base pose and base dual velocity, `Γ` in ±1.2
//! (so the S joints' pitch stays 0.37 rad away from gimbal lock), `Γ̇` in ±1, and every body's
//! dual velocity set from them by [`set_body_velocities`]; random joint actuation (Table 2.11
//! order, in joint axes), base wrench and exogenous body wrenches. `--rest` zeroes velocities,
//! actuation and wrenches, so both libraries must answer zero accelerations. Dual quaternions
//! are printed as their parts: a pose as its rotation `[w, x, y, z]` and its translation in the
//! reference frame's axes, a dual velocity `ω + ε v` as `angular` and `linear`, a wrench
//! `f + ε τ` as `force` and `torque`.

use std::process::ExitCode;

use dq::{DualQuaternion, Quaternion};
use nalgebra::{DVector, Matrix3, Vector3};
use serde::Serialize;
use smm_dynamics::{
    Body, Input, JointSpec, JointType, Model, ModelBuilder, State, Workspace, forward_dynamics,
    set_body_velocities,
};

const USAGE: &str = "usage: dynamics_oracle (MODEL.toml | --random-tree BODIES) \
                     [--samples N] [--seed S] [--rest]";

/// Random test data from the shared seeded generator (`smm_testkit::SplitMix64`).
struct Rng(smm_testkit::SplitMix64);

impl Rng {
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        self.0.unit()
    }

    /// Uniform in [−a, a).
    fn sym(&mut self, a: f64) -> f64 {
        a * (2.0 * self.unit() - 1.0)
    }

    fn vec3(&mut self, a: f64) -> Vector3<f64> {
        Vector3::new(self.sym(a), self.sym(a), self.sym(a))
    }

    fn below(&mut self, n: usize) -> usize {
        (self.unit() * n as f64) as usize % n
    }

    /// A uniformly distributed unit quaternion (Shoemake 1992).
    fn rotation(&mut self) -> Quaternion {
        let (u1, u2, u3) = (self.unit(), self.unit(), self.unit());
        let tau = std::f64::consts::TAU;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        Quaternion::new(
            a * (tau * u2).sin(),
            a * (tau * u2).cos(),
            b * (tau * u3).sin(),
            b * (tau * u3).cos(),
        )
        .normalize()
    }
}

#[derive(Serialize)]
struct Output {
    name: String,
    model: ModelOut,
    samples: Vec<Sample>,
}

#[derive(Serialize)]
struct ModelOut {
    dof: usize,
    bodies: Vec<BodyOut>,
    joints: Vec<JointOut>,
}

#[derive(Serialize)]
struct BodyOut {
    name: String,
    mass: f64,
    inertia: [[f64; 3]; 3],
}

#[derive(Serialize)]
struct JointOut {
    name: String,
    #[serde(rename = "type")]
    kind: &'static str,
    parent: usize,
    child: usize,
    gamma_offset: usize,
    pose_joint_parent: PoseOut,
    pose_child_joint: PoseOut,
}

/// A pose `q_{Y/X}`: `rotation` `[w, x, y, z]` and `translation` `r^X_{Y/X}` in X axes.
#[derive(Serialize)]
struct PoseOut {
    rotation: [f64; 4],
    translation: [f64; 3],
}

impl From<DualQuaternion> for PoseOut {
    fn from(q: DualQuaternion) -> Self {
        let (r, t) = (q.rotation(), q.translation_reference());
        Self {
            rotation: [r.w, r.x, r.y, r.z],
            translation: [t.x, t.y, t.z],
        }
    }
}

/// A dual velocity or acceleration `ω + ε v` in body axes.
#[derive(Serialize)]
struct TwistOut {
    angular: [f64; 3],
    linear: [f64; 3],
}

impl From<DualQuaternion> for TwistOut {
    fn from(w: DualQuaternion) -> Self {
        Self {
            angular: w.r.vector().into(),
            linear: w.d.vector().into(),
        }
    }
}

/// A wrench `f + ε τ` about a body's CoM, in body axes.
#[derive(Serialize)]
struct WrenchOut {
    force: [f64; 3],
    torque: [f64; 3],
}

impl From<DualQuaternion> for WrenchOut {
    fn from(w: DualQuaternion) -> Self {
        Self {
            force: w.r.vector().into(),
            torque: w.d.vector().into(),
        }
    }
}

#[derive(Serialize)]
struct Sample {
    base_pose: PoseOut,
    base_velocity: TwistOut,
    gamma: Vec<f64>,
    /// `Γ̇` as read back from the body velocities (2.58).
    gamma_dot: Vec<f64>,
    joint_actuation: Vec<f64>,
    base_wrench: WrenchOut,
    /// Exogenous wrenches on bodies 1.. (the base's is zero; its wrench is `base_wrench`).
    body_wrenches: Vec<WrenchOut>,
    gamma_ddot: Vec<f64>,
    base_acceleration: TwistOut,
}

struct Args {
    model: ModelSource,
    samples: usize,
    seed: u64,
    rest: bool,
}

enum ModelSource {
    File(String),
    RandomTree(usize),
}

fn parse_args() -> Result<Args, String> {
    let mut args = std::env::args().skip(1);
    let (mut model, mut samples, mut seed, mut rest) = (None, 10, 0, false);
    let number = |flag: &str, v: Option<String>| {
        v.and_then(|s| s.parse::<u64>().ok())
            .ok_or_else(|| format!("{flag} needs a non-negative integer"))
    };
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--samples" => samples = number("--samples", args.next())? as usize,
            "--seed" => seed = number("--seed", args.next())?,
            "--rest" => rest = true,
            "--random-tree" => {
                let n = number("--random-tree", args.next())? as usize;
                if n == 0 {
                    return Err("--random-tree needs at least one body".into());
                }
                model = Some(ModelSource::RandomTree(n));
            }
            "-h" | "--help" => return Err(USAGE.into()),
            flag if flag.starts_with('-') => return Err(format!("unknown option `{flag}`")),
            path => model = Some(ModelSource::File(path.to_owned())),
        }
    }
    let model = model.ok_or_else(|| USAGE.to_owned())?;
    Ok(Args {
        model,
        samples,
        seed,
        rest,
    })
}

/// A random symmetric positive definite inertia whose principal moments obey the triangle
/// inequality, in axes rotated at random from the principal ones.
fn random_inertia(rng: &mut Rng, mass: f64) -> Matrix3<f64> {
    let half = Vector3::new(0.05, 0.05, 0.05) + rng.vec3(0.3).abs();
    let (a, b, c) = (half.x * half.x, half.y * half.y, half.z * half.z);
    // A solid box of half-widths `half`, scaled by `mass / 3`.
    let principal = Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * (mass / 3.0);
    let r = rng.rotation().to_rotation_matrix();
    let i = r * principal * r.transpose();
    (i + i.transpose()) * 0.5
}

/// A random tree of `n` bodies with every joint type, parents drawn among the bodies declared
/// before, so that [`ModelBuilder`] has to reorder it depth-first.
fn random_tree(rng: &mut Rng, n: usize) -> Result<Model, String> {
    const KINDS: [JointType; 5] = [
        JointType::Revolute,
        JointType::Prismatic,
        JointType::Spherical,
        JointType::Cylindrical,
        JointType::Cartesian,
    ];
    let mut builder = ModelBuilder::new();
    for b in 0..n {
        let mass = if b == 0 {
            500.0
        } else {
            1.0 + 20.0 * rng.unit()
        };
        builder.body(Body {
            name: format!("body{b}"),
            mass,
            inertia: random_inertia(rng, mass),
        });
    }
    for b in 1..n {
        // Every type appears once before the draw turns random.
        let kind = if b <= KINDS.len() {
            KINDS[b - 1]
        } else {
            KINDS[rng.below(KINDS.len())]
        };
        builder.joint(JointSpec {
            name: format!("joint{b}"),
            kind,
            parent: format!("body{}", rng.below(b)),
            child: format!("body{b}"),
            q_joint_parent: rng.rotation(),
            r_joint_parent: rng.vec3(0.5),
            q_child_joint: rng.rotation(),
            r_child_joint: rng.vec3(0.3),
        });
    }
    builder.build().map_err(|e| e.to_string())
}

fn random_sample(
    model: &Model,
    ws: &mut Workspace,
    rng: &mut Rng,
    rest: bool,
) -> Result<Sample, String> {
    let dof = model.dof();
    let mut state = State::new(model);
    let base_pose =
        DualQuaternion::from_rotation_translation_reference(rng.rotation(), rng.vec3(2.0));
    state.set_q_base(&base_pose);
    for g in state.gamma_mut() {
        *g = rng.sym(1.2);
    }
    let scale = if rest { 0.0 } else { 1.0 };
    let w_base = DualQuaternion::pure(rng.vec3(scale), rng.vec3(scale));
    let gamma_dot: Vec<f64> = (0..dof).map(|_| rng.sym(scale)).collect();
    set_body_velocities(model, ws, &mut state, &w_base, &gamma_dot);

    let mut input = Input::zero(model);
    input.joint_actuation = DVector::from_fn(dof, |_, _| rng.sym(10.0 * scale));
    input.base_wrench = DualQuaternion::pure(rng.vec3(10.0 * scale), rng.vec3(10.0 * scale));
    for w in input.body_wrenches.iter_mut().skip(1) {
        *w = DualQuaternion::pure(rng.vec3(2.0 * scale), rng.vec3(2.0 * scale));
    }
    forward_dynamics(model, ws, &state, &input).map_err(|e| e.to_string())?;

    Ok(Sample {
        base_pose: base_pose.into(),
        base_velocity: state.y(0).into(),
        gamma: state.gamma().to_vec(),
        gamma_dot: ws.gamma_dot().as_slice().to_vec(),
        joint_actuation: input.joint_actuation.as_slice().to_vec(),
        base_wrench: input.base_wrench.into(),
        body_wrenches: input.body_wrenches[1..].iter().map(|&w| w.into()).collect(),
        gamma_ddot: ws.gamma_ddot().as_slice().to_vec(),
        base_acceleration: ws.y_dot(0).into(),
    })
}

fn describe(model: &Model) -> ModelOut {
    ModelOut {
        dof: model.dof(),
        bodies: model
            .bodies()
            .iter()
            .map(|b| BodyOut {
                name: b.name.clone(),
                mass: b.mass,
                inertia: b.inertia.transpose().into(),
            })
            .collect(),
        joints: model
            .joints()
            .iter()
            .map(|j| JointOut {
                name: j.name.clone(),
                kind: j.kind.letter(),
                parent: j.parent,
                child: j.child,
                gamma_offset: j.gamma_offset,
                pose_joint_parent: j.pose_joint_parent.into(),
                pose_child_joint: j.pose_child_joint.into(),
            })
            .collect(),
    }
}

fn run() -> Result<(), String> {
    let args = parse_args()?;
    let mut rng = Rng(smm_testkit::SplitMix64::new(args.seed));
    let (name, model) = match &args.model {
        ModelSource::File(path) => {
            let file = smm::model_file::load_model(std::path::Path::new(path))
                .map_err(|e| format!("{path}: {e}"))?;
            (file.name, file.model)
        }
        ModelSource::RandomTree(n) => (format!("random-tree-{n}"), random_tree(&mut rng, *n)?),
    };
    let mut ws = Workspace::new(&model);
    let samples = (0..args.samples)
        .map(|_| random_sample(&model, &mut ws, &mut rng, args.rest))
        .collect::<Result<_, _>>()?;
    let out = Output {
        name,
        model: describe(&model),
        samples,
    };
    let json = serde_json::to_string(&out).map_err(|e| e.to_string())?;
    println!("{json}");
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("dynamics_oracle: {e}");
            ExitCode::FAILURE
        }
    }
}
