//! Prints a model, as the Pinocchio twin needs it, and random states and inputs as JSON, for
//! an independent rigid-body library (Pinocchio, `tests/python/test_pinocchio_oracle.py`) to
//! check our dynamics, which that test evaluates through the Python wheel `pydq`.
//!
//! ```sh
//! cargo run --release --example dynamics_oracle -- models/ur10e_rail.toml --samples 20 --seed 1
//! cargo run --release --example dynamics_oracle -- --random-tree 9 --seed 3   # all joint types
//! ```
//!
//! `model` is the loaded model in our depth-first order: each body's mass and inertia in body
//! axes, each joint's type, bodies, `Γ` offset and fixed poses. A random tree (`--random-tree`)
//! is drawn as a model file (`docs/models.md`), printed as `toml`, and `model` is what
//! `smm::model_file::parse_model` makes of that text, so `pydq.Model.from_toml(toml)` loads
//! the same model.
//!
//! Each sample (`--samples`, default 0) is a state and an input: a random base pose and base
//! dual velocity, `Γ` in ±1.2 (so the S joints' pitch stays 0.37 rad away from gimbal lock),
//! `Γ̇` in ±1, random joint actuation (Table 2.11 order, in joint axes), base wrench and
//! exogenous body wrenches (`benches/pinocchio_aba.py` times Pinocchio on one). Dual
//! quaternions are printed as their parts: a pose as its rotation `[w, x, y, z]` and its
//! translation in the reference frame's axes, a dual velocity `ω + ε v` as `angular` and
//! `linear`, a wrench `f + ε τ` as `force` and `torque`.

use std::fmt::Write as _;
use std::process::ExitCode;

use dq::{DualQuaternion, Quaternion};
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use smm::model_file::{ModelFile, load_model, parse_model};
use smm_dynamics::{JointType, Model};

const USAGE: &str = "usage: dynamics_oracle (MODEL.toml | --random-tree BODIES) \
                     [--samples N] [--seed S]";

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
    /// The random tree's model file; absent for a model read from a file.
    #[serde(skip_serializing_if = "Option::is_none")]
    toml: Option<String>,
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
    gamma_dot: Vec<f64>,
    joint_actuation: Vec<f64>,
    base_wrench: WrenchOut,
    /// Exogenous wrenches on bodies 1.. (the base's is zero; its wrench is `base_wrench`).
    body_wrenches: Vec<WrenchOut>,
}

struct Args {
    model: ModelSource,
    samples: usize,
    seed: u64,
}

enum ModelSource {
    File(String),
    RandomTree(usize),
}

fn parse_args() -> Result<Args, String> {
    let mut args = std::env::args().skip(1);
    let (mut model, mut samples, mut seed) = (None, 0, 0);
    let number = |flag: &str, v: Option<String>| {
        v.and_then(|s| s.parse::<u64>().ok())
            .ok_or_else(|| format!("{flag} needs a non-negative integer"))
    };
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--samples" => samples = number("--samples", args.next())? as usize,
            "--seed" => seed = number("--seed", args.next())?,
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

/// A TOML array of numbers, each printed so that it reads back to the same `f64`.
fn array(values: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = values.into_iter().map(|v| format!("{v:?}")).collect();
    format!("[{}]", items.join(", "))
}

fn quaternion(q: Quaternion) -> String {
    array([q.w, q.x, q.y, q.z])
}

fn vector(v: Vector3<f64>) -> String {
    array([v.x, v.y, v.z])
}

/// A random tree of `n` bodies with every joint type, as a model file (body axes, `docs/
/// models.md`). Parents are drawn among the bodies declared before, in random order of
/// declaration, so that the loader has to reorder the tree depth-first.
fn random_tree(rng: &mut Rng, n: usize) -> String {
    const KINDS: [JointType; 5] = [
        JointType::Revolute,
        JointType::Prismatic,
        JointType::Spherical,
        JointType::Cylindrical,
        JointType::Cartesian,
    ];
    let mut toml = format!(
        "name = \"random-tree-{n}\"\ndescription = \"a random tree with every joint type\"\n"
    );
    for b in 0..n {
        let mass = if b == 0 {
            500.0
        } else {
            1.0 + 20.0 * rng.unit()
        };
        let inertia = random_inertia(rng, mass);
        let rows: Vec<String> = inertia
            .row_iter()
            .map(|r| array(r.iter().copied()))
            .collect();
        let _ = write!(
            toml,
            "\n[[body]]\nname = \"body{b}\"\nmass = {mass:?}\ninertia = [{}]\n",
            rows.join(", ")
        );
    }
    for b in 1..n {
        // Every type appears once before the draw turns random.
        let kind = if b <= KINDS.len() {
            KINDS[b - 1]
        } else {
            KINDS[rng.below(KINDS.len())]
        };
        let parent = rng.below(b);
        let (q_joint_parent, r_joint_parent) = (rng.rotation(), rng.vec3(0.5));
        let (q_child_joint, r_child_joint) = (rng.rotation(), rng.vec3(0.3));
        let _ = write!(
            toml,
            "\n[[joint]]\nname = \"joint{b}\"\ntype = \"{}\"\nparent = \"body{parent}\"\n\
             child = \"body{b}\"\nq_joint_parent = {}\nr_joint_parent = {}\n\
             q_child_joint = {}\nr_child_joint = {}\n",
            kind.letter(),
            quaternion(q_joint_parent),
            vector(r_joint_parent),
            quaternion(q_child_joint),
            vector(r_child_joint),
        );
    }
    toml
}

fn random_sample(model: &Model, rng: &mut Rng) -> Sample {
    let pose = DualQuaternion::from_rotation_translation_reference(rng.rotation(), rng.vec3(2.0));
    let velocity = DualQuaternion::pure(rng.vec3(1.0), rng.vec3(1.0));
    let gamma = (0..model.dof()).map(|_| rng.sym(1.2)).collect();
    let gamma_dot = (0..model.dof()).map(|_| rng.sym(1.0)).collect();
    let joint_actuation = (0..model.dof()).map(|_| rng.sym(10.0)).collect();
    let base_wrench = DualQuaternion::pure(rng.vec3(10.0), rng.vec3(10.0));
    let body_wrenches = (1..model.n_bodies())
        .map(|_| DualQuaternion::pure(rng.vec3(2.0), rng.vec3(2.0)).into())
        .collect();
    Sample {
        base_pose: pose.into(),
        base_velocity: velocity.into(),
        gamma,
        gamma_dot,
        joint_actuation,
        base_wrench: base_wrench.into(),
        body_wrenches,
    }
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
    let (file, toml): (ModelFile, _) = match &args.model {
        ModelSource::File(path) => (
            load_model(std::path::Path::new(path)).map_err(|e| format!("{path}: {e}"))?,
            None,
        ),
        ModelSource::RandomTree(n) => {
            let text = random_tree(&mut rng, *n);
            let file = parse_model(&text, "random tree").map_err(|e| e.to_string())?;
            (file, Some(text))
        }
    };
    let samples = (0..args.samples)
        .map(|_| random_sample(&file.model, &mut rng))
        .collect();
    let out = Output {
        name: file.name,
        model: describe(&file.model),
        toml,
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
