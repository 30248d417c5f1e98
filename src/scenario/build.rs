//! From the parsed file to a validated [`Scenario`]: the model loaded, names resolved to
//! indices, degrees turned into radians, defaults filled in from the thesis's tables, and every
//! rule of `docs/scenarios.md` checked with the position of the offending value.

use core::ops::Range;
use std::path::Path;

use dq::{DualQuaternion, Quaternion};
use nalgebra::{DVector, Vector3};
use smm_control::disturbance::Disturbance;
use smm_control::maneuver::ManeuverSettings;
use smm_control::settings::{
    AllocationSettings, BarrierSettings, ConditionSettings, FunctionSettings, QpSettings,
    StabilizerSettings, TrackerSettings,
};
use smm_control::{
    Actuator, THESIS_BASE_GAINS, THESIS_END_EFFECTOR_GAINS, THESIS_P_DELTA, THESIS_SDA_ALPHA0,
    THESIS_SDA_K_SIGMA, TrackingGains,
};
use smm_dynamics::{JointType, Model, State, Workspace, forward_kinematics};
use toml::Spanned;

use super::error::{ScenarioError, Source};
use super::schema::{
    AllocatorKind, BarrierToml, ConditionKind, ControlToml, ControllerKind, DisturbanceKind,
    DisturbanceToml, FunctionKind, GainsToml, IndexOrName, InitialToml, IntegratorToml, LogToml,
    Method, Names, Quat, ReferenceKind, ReferenceToml, ScenarioToml, Vector,
};
use super::spec::{
    Control, Controller, Initial, Integrator, LogSettings, ReferenceSpec, Scenario, Tracking,
};
use crate::model_file::{ModelFile, parse_model};

/// The log's channel groups (`docs/mcap.md`), in the order they are written: the names of
/// [`crate::log::Channel::ALL`].
pub const CHANNELS: [&str; crate::log::Channel::ALL.len()] = {
    let mut names = [""; crate::log::Channel::ALL.len()];
    let mut k = 0;
    while k < names.len() {
        names[k] = crate::log::Channel::ALL[k].name();
        k += 1;
    }
    names
};

/// Default RK4 step \[s\].
pub const DEFAULT_STEP: f64 = 1e-3;
/// Default Dormand–Prince tolerances.
pub const DEFAULT_RTOL: f64 = 1e-9;
/// See [`DEFAULT_RTOL`].
pub const DEFAULT_ATOL: f64 = 1e-12;
/// Default control rate \[Hz\].
pub const DEFAULT_CONTROL_RATE: f64 = 1000.0;
/// Default log rate \[Hz\].
pub const DEFAULT_LOG_RATE: f64 = 100.0;
/// Table 5.12's circle centre \[m\].
pub const TABLE_5_12_CENTER: Vector = [0.5, 1.0, -0.08];
/// How far from unit a quaternion may be (it is then normalized): the tolerance of every pose
/// the library requires unit, `smm_dynamics::POSE_TOLERANCE`.
pub const QUATERNION_TOLERANCE: f64 = smm_dynamics::POSE_TOLERANCE;

/// The base wrench components `Actuator::Base(k)`, in the base's tilde layout.
const BASE_COMPONENTS: [&str; 6] = ["fx", "fy", "fz", "tx", "ty", "tz"];

type Result<T> = core::result::Result<T, ScenarioError>;

/// The validated scenario of `file`, whose `model` is resolved against `dir`.
pub(super) fn build(file: ScenarioToml, src: Source<'_>, dir: &Path) -> Result<Scenario> {
    let model = load_model(&file.model, src, dir)?;
    let duration = positive(&file.duration, "duration", src)?;
    let initial = initial(file.initial.as_ref(), &model, src)?;
    let integrator = integrator(file.integrator.as_ref(), src)?;
    let ctx = Context {
        src,
        model: &model.model,
        initial: &initial,
    };
    let control = file
        .control
        .as_ref()
        .map(|c| control(c, &ctx))
        .transpose()?;
    let disturbances = file
        .disturbance
        .iter()
        .map(|d| disturbance(d, &ctx))
        .collect::<Result<Vec<_>>>()?;
    let log = log(file.log.as_ref(), src)?;
    let scenario = Scenario {
        name: file.name,
        description: file.description,
        source: src.text.to_owned(),
        origin: src.origin.to_owned(),
        model,
        initial,
        duration,
        integrator,
        control,
        disturbances,
        log,
        limits: super::limits::limits(file.limits.as_ref(), src)?,
    };
    // Located at `duration`: the budget is what the duration multiplies. Checked first, so a
    // step of 5e-324 s is refused for its cost, not for its ratio to the control period.
    scenario
        .check_limits()
        .map_err(|e| src.invalid(&file.duration.span(), e))?;
    if let Integrator::Rk4 { step } = scenario.integrator {
        let step_at = file
            .integrator
            .as_ref()
            .and_then(|i| i.step.as_ref())
            .map(Spanned::span);
        if let (Some(c), Some(toml)) = (&scenario.control, &file.control) {
            let at = toml.get_ref().rate.as_ref().map(Spanned::span);
            multiple_of_step(1.0 / c.rate, step, "control", at.or(step_at.clone()), src)?;
        }
        let at = file
            .log
            .as_ref()
            .and_then(|l| l.rate.as_ref())
            .map(Spanned::span);
        multiple_of_step(1.0 / scenario.log.rate, step, "log", at.or(step_at), src)?;
    }
    Ok(scenario)
}

/// What the checks of the control and the disturbances need.
struct Context<'a> {
    src: Source<'a>,
    model: &'a Model,
    initial: &'a Initial,
}

impl Context<'_> {
    /// The body named `name`, or an error at its span that lists the model's bodies.
    fn body(&self, name: &Spanned<String>, key: &str) -> Result<usize> {
        self.model.body_index(name.get_ref()).ok_or_else(|| {
            let names: Vec<&str> = self
                .model
                .bodies()
                .iter()
                .map(|b| b.name.as_str())
                .collect();
            self.src.invalid(
                &name.span(),
                format!(
                    "`{key}`: the model has no body `{}`; its bodies are {}",
                    name.get_ref(),
                    quoted(&names)
                ),
            )
        })
    }

    /// The joint named `name`, or an error at `span` that lists the model's joints.
    fn joint(&self, name: &str, span: &Range<usize>, key: &str) -> Result<usize> {
        self.model.joint_index(name).ok_or_else(|| {
            self.src.invalid(
                span,
                format!(
                    "`{key}`: the model has no joint `{name}`; its joints are {}",
                    quoted(&joint_names(self.model))
                ),
            )
        })
    }

    /// The pose of `body` at t = 0, from the initial state.
    fn pose_at_start(&self, body: usize) -> DualQuaternion {
        let mut state = State::new(self.model);
        state
            .gamma_mut()
            .copy_from_slice(self.initial.gamma.as_slice());
        state.set_q_base(&self.initial.base_pose);
        let mut ws = Workspace::new(self.model);
        forward_kinematics(self.model, &mut ws, &state);
        ws.body_pose(body)
    }
}

fn joint_names(model: &Model) -> Vec<&str> {
    model.joints().iter().map(|j| j.name.as_str()).collect()
}

fn quoted(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    quoted.join(", ")
}

/// Reads and validates the model file `model` names, relative to `dir`.
fn load_model(model: &Spanned<String>, src: Source<'_>, dir: &Path) -> Result<ModelFile> {
    let path = dir.join(model.get_ref());
    let tried = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|error| ScenarioError::ModelRead {
        at: src.at(&model.span()),
        model: model.get_ref().clone(),
        tried: tried.clone(),
        error,
    })?;
    parse_model(&text, &tried).map_err(|error| ScenarioError::Model {
        at: src.at(&model.span()),
        error: Box::new(error),
    })
}

// ---------------------------------------------------------------------------------------------
// Numbers.

fn finite(v: &Spanned<f64>, key: &str, src: Source<'_>) -> Result<f64> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(src.invalid(
            &v.span(),
            format!("`{key}` must be a finite number, got {x}"),
        ))
    }
}

fn positive(v: &Spanned<f64>, key: &str, src: Source<'_>) -> Result<f64> {
    let x = finite(v, key, src)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(src.invalid(&v.span(), format!("`{key}` must be positive, got {x}")))
    }
}

fn non_negative(v: &Spanned<f64>, key: &str, src: Source<'_>) -> Result<f64> {
    let x = finite(v, key, src)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(src.invalid(&v.span(), format!("`{key}` must not be negative, got {x}")))
    }
}

fn opt_positive(v: &Option<Spanned<f64>>, key: &str, default: f64, src: Source<'_>) -> Result<f64> {
    v.as_ref().map_or(Ok(default), |v| positive(v, key, src))
}

fn vector3<const N: usize>(v: &Spanned<[f64; N]>, key: &str, src: Source<'_>) -> Result<[f64; N]> {
    let a = *v.get_ref();
    if a.iter().all(|x| x.is_finite()) {
        Ok(a)
    } else {
        Err(src.invalid(&v.span(), format!("`{key}` must hold finite numbers")))
    }
}

fn to_vector(a: Vector) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// `period` must be a whole number (≥ 1) of RK4 steps.
fn multiple_of_step(
    period: f64,
    step: f64,
    what: &str,
    at: Option<Range<usize>>,
    src: Source<'_>,
) -> Result<()> {
    let n = period / step;
    let whole = n.round();
    if whole >= 1.0 && (n - whole).abs() <= 1e-9 * whole {
        return Ok(());
    }
    Err(src.invalid(
        &at.unwrap_or(0..0),
        format!(
            "the {what} period 1/rate = {period:e} s is not a multiple of the RK4 step {step:e} s \
             ({n} steps); choose a rate whose period is a whole number of steps"
        ),
    ))
}

/// Refuses keys that do not belong to the choice `choice` (e.g. "allocator `pinv`").
fn refuse(keys: &[(&str, Option<Range<usize>>)], choice: &str, src: Source<'_>) -> Result<()> {
    match keys.iter().find_map(|(k, s)| s.clone().map(|s| (k, s))) {
        Some((key, span)) => Err(src.invalid(&span, format!("`{key}` does not apply to {choice}"))),
        None => Ok(()),
    }
}

fn span<T>(v: &Option<Spanned<T>>) -> Option<Range<usize>> {
    v.as_ref().map(Spanned::span)
}

/// At most one of two alternative keys.
fn one_of<'a, T>(
    a: (&str, &'a Option<Spanned<T>>),
    b: (&str, &'a Option<Spanned<T>>),
    src: Source<'_>,
) -> Result<Option<(&'a Spanned<T>, bool)>> {
    match (a.1, b.1) {
        (Some(_), Some(second)) => Err(src.invalid(
            &second.span(),
            format!("give `{}` or `{}`, not both", a.0, b.0),
        )),
        (Some(x), None) => Ok(Some((x, false))),
        (None, Some(x)) => Ok(Some((x, true))),
        (None, None) => Ok(None),
    }
}

// ---------------------------------------------------------------------------------------------
// Coordinates, poses.

/// For each coordinate of Γ, whether it is an angle (R, S, the θ of C) or a length (P, U, the
/// z of C).
fn angular(model: &Model) -> Vec<bool> {
    let mut flags = vec![false; model.dof()];
    for j in model.joints() {
        let kinds: &[bool] = match j.kind {
            JointType::Revolute => &[true],
            JointType::Prismatic => &[false],
            JointType::Spherical => &[true, true, true],
            JointType::Cylindrical => &[true, false],
            JointType::Cartesian => &[false, false, false],
        };
        flags[j.gamma_offset..j.gamma_offset + kinds.len()].copy_from_slice(kinds);
    }
    flags
}

/// D coordinates (or rates) in SI from `values`; `degrees`: the angular ones are in degrees.
fn coordinates(
    values: &Spanned<Vec<f64>>,
    key: &str,
    degrees: bool,
    model: &Model,
    src: Source<'_>,
) -> Result<DVector<f64>> {
    let v = values.get_ref();
    let d = model.dof();
    if v.len() != d {
        return Err(src.invalid(
            &values.span(),
            format!(
                "`{key}` has {} value(s), but the model has D = {d} coordinates (joints in Γ \
                 order: {})",
                v.len(),
                quoted(&joint_names(model))
            ),
        ));
    }
    if !v.iter().all(|x| x.is_finite()) {
        return Err(src.invalid(&values.span(), format!("`{key}` must hold finite numbers")));
    }
    let flags = angular(model);
    Ok(DVector::from_iterator(
        d,
        v.iter()
            .zip(flags)
            .map(|(&x, a)| if degrees && a { x.to_radians() } else { x }),
    ))
}

/// Roll, pitch, yaw [deg] → `q = q_z(yaw) q_y(pitch) q_x(roll)` (the 3-2-1 sequence of the S
/// joint, Table 2.6).
fn from_rpy_deg(rpy: Vector) -> Quaternion {
    let [roll, pitch, yaw] = rpy.map(f64::to_radians);
    Quaternion::from_axis_angle(Vector3::z(), yaw)
        * Quaternion::from_axis_angle(Vector3::y(), pitch)
        * Quaternion::from_axis_angle(Vector3::x(), roll)
}

/// A unit quaternion `[w, x, y, z]` (normalized when within [`QUATERNION_TOLERANCE`]).
fn unit_quaternion(q: &Spanned<Quat>, key: &str, src: Source<'_>) -> Result<Quaternion> {
    let [w, x, y, z] = vector3(q, key, src)?;
    let q_ = Quaternion::new(w, x, y, z);
    let norm = q_.norm();
    if (norm - 1.0).abs() > QUATERNION_TOLERANCE {
        return Err(src.invalid(
            &q.span(),
            format!(
                "`{key}` must be a unit quaternion [w, x, y, z] (|q| = {norm}, off by more than \
                 {QUATERNION_TOLERANCE:e}); write it in full precision, e.g. 0.7071067811865476"
            ),
        ));
    }
    Ok(q_.normalize())
}

/// An attitude from `attitude` or `rpy_deg`, if either is given.
fn attitude(
    quaternion: &Option<Spanned<Quat>>,
    q_key: &str,
    rpy: &Option<Spanned<Vector>>,
    rpy_key: &str,
    src: Source<'_>,
) -> Result<Option<Quaternion>> {
    if let (Some(_), Some(r)) = (quaternion, rpy) {
        return Err(src.invalid(
            &r.span(),
            format!("give `{q_key}` or `{rpy_key}`, not both"),
        ));
    }
    if let Some(q) = quaternion {
        return unit_quaternion(q, q_key, src).map(Some);
    }
    rpy.as_ref()
        .map(|r| vector3(r, rpy_key, src).map(from_rpy_deg))
        .transpose()
}

// ---------------------------------------------------------------------------------------------
// Sections.

fn initial(t: Option<&InitialToml>, file: &ModelFile, src: Source<'_>) -> Result<Initial> {
    let empty = InitialToml::default();
    let t = t.unwrap_or(&empty);
    let model = &file.model;
    let d = model.dof();
    let gamma = match one_of(("gamma", &t.gamma), ("gamma_deg", &t.gamma_deg), src)? {
        Some((v, deg)) => coordinates(v, if deg { "gamma_deg" } else { "gamma" }, deg, model, src)?,
        None => file
            .reference_gamma
            .clone()
            .unwrap_or_else(|| DVector::zeros(d)),
    };
    let gamma_dot = match one_of(
        ("gamma_dot", &t.gamma_dot),
        ("gamma_dot_deg", &t.gamma_dot_deg),
        src,
    )? {
        Some((v, deg)) => coordinates(
            v,
            if deg { "gamma_dot_deg" } else { "gamma_dot" },
            deg,
            model,
            src,
        )?,
        None => DVector::zeros(d),
    };
    let q = attitude(
        &t.base_attitude,
        "base_attitude",
        &t.base_rpy_deg,
        "base_rpy_deg",
        src,
    )?
    .unwrap_or(Quaternion::IDENTITY);
    let vec = |v: &Option<Spanned<Vector>>, key: &str| -> Result<Vector3<f64>> {
        v.as_ref().map_or(Ok(Vector3::zeros()), |v| {
            vector3(v, key, src).map(to_vector)
        })
    };
    let position = vec(&t.base_position, "base_position")?;
    let omega = vec(&t.base_omega, "base_omega")?;
    let velocity = vec(&t.base_velocity, "base_velocity")?;
    Ok(Initial {
        gamma,
        gamma_dot,
        base_pose: DualQuaternion::from_rotation_translation_reference(q, position),
        base_velocity: DualQuaternion::pure(omega, velocity),
    })
}

fn integrator(t: Option<&IntegratorToml>, src: Source<'_>) -> Result<Integrator> {
    let Some(t) = t else {
        return Ok(Integrator::Rk4 { step: DEFAULT_STEP });
    };
    let method = t.method.as_ref().map_or(Method::Rk4, |m| *m.get_ref());
    match method {
        Method::Rk4 => {
            refuse(
                &[("rtol", span(&t.rtol)), ("atol", span(&t.atol))],
                "method `rk4` (a fixed step: give `step`)",
                src,
            )?;
            Ok(Integrator::Rk4 {
                step: opt_positive(&t.step, "step", DEFAULT_STEP, src)?,
            })
        }
        Method::Dopri => {
            refuse(
                &[("step", span(&t.step))],
                "method `dopri` (an adaptive step: give `rtol` and `atol`)",
                src,
            )?;
            let rtol = opt_positive(&t.rtol, "rtol", DEFAULT_RTOL, src)?;
            let atol = t
                .atol
                .as_ref()
                .map_or(Ok(DEFAULT_ATOL), |a| non_negative(a, "atol", src))?;
            Ok(Integrator::DormandPrince { rtol, atol })
        }
    }
}

fn log(t: Option<&LogToml>, src: Source<'_>) -> Result<LogSettings> {
    let rate = t
        .and_then(|t| t.rate.as_ref())
        .map_or(Ok(DEFAULT_LOG_RATE), |r| positive(r, "rate", src))?;
    // No `channels`, or an empty list, selects them all (docs/mcap.md).
    let channels = match t.and_then(|t| t.channels.as_ref()) {
        Some(list) if !list.get_ref().is_empty() => {
            let mut names: Vec<String> = Vec::new();
            for c in list.get_ref() {
                let name = c.get_ref();
                if !CHANNELS.contains(&name.as_str()) {
                    return Err(src.invalid(
                        &c.span(),
                        format!(
                            "unknown channel group `{name}`, expected one of {}",
                            quoted(&CHANNELS)
                        ),
                    ));
                }
                if names.contains(name) {
                    return Err(
                        src.invalid(&c.span(), format!("channel group `{name}` is named twice"))
                    );
                }
                names.push(name.clone());
            }
            names
        }
        _ => CHANNELS.iter().map(|c| (*c).to_owned()).collect(),
    };
    Ok(LogSettings { rate, channels })
}

fn disturbance(d: &Spanned<DisturbanceToml>, ctx: &Context<'_>) -> Result<Disturbance> {
    let src = ctx.src;
    let t = d.get_ref();
    let body = ctx.body(&t.body, "body")?;
    let vec = |v: &Option<Spanned<Vector>>, key: &str| -> Result<Option<Vector3<f64>>> {
        v.as_ref()
            .map(|v| vector3(v, key, src).map(to_vector))
            .transpose()
    };
    let required = |v: &Option<Spanned<f64>>, key: &str| -> Result<f64> {
        match v {
            Some(v) => finite(v, key, src),
            None => Err(src.invalid(
                &t.kind.span(),
                format!("a `sinusoid` disturbance needs `{key}`"),
            )),
        }
    };
    let built = match t.kind.get_ref() {
        DisturbanceKind::Sinusoid => {
            refuse(
                &[("force", span(&t.force)), ("torque", span(&t.torque))],
                "a `sinusoid` disturbance (A sin(ω t + φ) along `axis`)",
                src,
            )?;
            let Some(axis) = vec(&t.axis, "axis")? else {
                return Err(src.invalid(
                    &t.kind.span(),
                    "a `sinusoid` disturbance needs `axis`, its direction in inertial axes",
                ));
            };
            let amplitude = required(&t.amplitude, "amplitude")?;
            let omega = required(&t.omega, "omega")?;
            let phase = t
                .phase
                .as_ref()
                .map_or(Ok(0.0), |p| finite(p, "phase", src))?;
            Disturbance::sinusoid(ctx.model, body, axis, amplitude, omega, phase)
        }
        DisturbanceKind::Constant => {
            refuse(
                &[
                    ("axis", span(&t.axis)),
                    ("amplitude", span(&t.amplitude)),
                    ("omega", span(&t.omega)),
                    ("phase", span(&t.phase)),
                ],
                "a `constant` disturbance (`force` and `torque`)",
                src,
            )?;
            let force = vec(&t.force, "force")?.unwrap_or_else(Vector3::zeros);
            let torque = vec(&t.torque, "torque")?.unwrap_or_else(Vector3::zeros);
            Disturbance::constant(ctx.model, body, force, torque)
        }
    };
    let at = span(&t.axis).unwrap_or_else(|| d.span());
    built.map_err(|e| src.invalid(&at, format!("disturbance: {e}")))
}

// ---------------------------------------------------------------------------------------------
// Control.

fn control(c: &Spanned<ControlToml>, ctx: &Context<'_>) -> Result<Control> {
    let src = ctx.src;
    let t = c.get_ref();
    let rate = opt_positive(&t.rate, "rate", DEFAULT_CONTROL_RATE, src)?;
    let tracking_keys = [
        ("base", span(&t.base)),
        ("end_effector", span(&t.end_effector)),
        ("actuated_base", span(&t.actuated_base)),
        ("base_gains", span(&t.base_gains)),
        ("end_effector_gains", span(&t.end_effector_gains)),
        ("allocator", span(&t.allocator)),
        ("alpha0", span(&t.alpha0)),
        ("k_sigma", span(&t.k_sigma)),
        ("p_delta", span(&t.p_delta)),
        ("reuse_active_set", span(&t.reuse_active_set)),
        ("torque_bounds", span(&t.torque_bounds)),
        ("barrier", t.barrier.first().map(Spanned::span)),
    ];
    let references = [
        ("base_reference", span(&t.base_reference)),
        ("end_effector_reference", span(&t.end_effector_reference)),
    ];
    let stabilization_keys = [
        ("target", span(&t.target)),
        ("target_deg", span(&t.target_deg)),
    ];
    let holding_gains = [
        ("kp", span(&t.kp)),
        ("kv", span(&t.kv)),
        ("ks", span(&t.ks)),
    ];
    let relocation_keys = [
        ("center", span(&t.center)),
        ("delta", span(&t.delta)),
        ("margin", span(&t.margin)),
        ("rest", span(&t.rest)),
        ("relocation_gains", span(&t.relocation_gains)),
    ];
    let controller = match t.controller.get_ref() {
        ControllerKind::Tracking => {
            let choice = "controller `tracking`";
            refuse(&stabilization_keys, choice, src)?;
            refuse(&holding_gains, choice, src)?;
            refuse(&relocation_keys, choice, src)?;
            Controller::Tracking(tracking(t, ctx, None)?)
        }
        ControllerKind::JointStabilization => {
            let choice = "controller `joint_stabilization` (it takes `actuated`, `target` or \
                          `target_deg`, `kp`, `kv`, `ks`)";
            refuse(&tracking_keys, choice, src)?;
            refuse(&references, choice, src)?;
            refuse(&relocation_keys, choice, src)?;
            joint_stabilization(t, ctx)?
        }
        ControllerKind::RelocateAndTrack => {
            refuse(
                &stabilization_keys,
                "controller `relocate_and_track` (it holds the initial Γ while relocating)",
                src,
            )?;
            refuse(
                &references,
                "controller `relocate_and_track` (the base reference is (5.13)'s, the end \
                 effector's the thesis's circle at `center`)",
                src,
            )?;
            relocate_and_track(t, ctx)?
        }
    };
    Ok(Control { rate, controller })
}

/// The joint coordinates named by `actuated` (default: all of them), in the order the names are listed.
fn actuated_coordinates(t: &ControlToml, ctx: &Context<'_>) -> Result<Vec<usize>> {
    let Some(names) = &t.actuated else {
        return Ok((0..ctx.model.dof()).collect());
    };
    let list = match names.get_ref() {
        Names::All => return Ok((0..ctx.model.dof()).collect()),
        Names::List(list) => list,
    };
    let mut coordinates = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    for name in list {
        let j = ctx.joint(name.get_ref(), &name.span(), "actuated")?;
        if seen.contains(&name.get_ref().as_str()) {
            return Err(ctx.src.invalid(
                &name.span(),
                format!("`actuated`: joint `{}` is named twice", name.get_ref()),
            ));
        }
        seen.push(name.get_ref());
        let joint = &ctx.model.joints()[j];
        coordinates.extend(joint.gamma_offset..joint.gamma_offset + joint.dof());
    }
    Ok(coordinates)
}

/// The base wrench components of `actuated_base` (default none).
fn base_actuators(t: &ControlToml, ctx: &Context<'_>) -> Result<Vec<Actuator>> {
    let Some(names) = &t.actuated_base else {
        return Ok(Vec::new());
    };
    let list = match names.get_ref() {
        Names::All => return Ok((0..6).map(Actuator::Base).collect()),
        Names::List(list) => list,
    };
    let mut actuators = Vec::new();
    for name in list {
        let Some(k) = BASE_COMPONENTS.iter().position(|c| c == name.get_ref()) else {
            return Err(ctx.src.invalid(
                &name.span(),
                format!(
                    "`actuated_base`: unknown component `{}`, expected one of {} (force and \
                     torque on the base, body axes) or \"all\"",
                    name.get_ref(),
                    quoted(&BASE_COMPONENTS)
                ),
            ));
        };
        if actuators.contains(&Actuator::Base(k)) {
            return Err(ctx.src.invalid(
                &name.span(),
                format!("`actuated_base`: `{}` is named twice", name.get_ref()),
            ));
        }
        actuators.push(Actuator::Base(k));
    }
    Ok(actuators)
}

fn gains(
    g: &Option<Spanned<GainsToml>>,
    key: &str,
    default: (f64, f64),
    src: Source<'_>,
) -> Result<TrackingGains> {
    let Some(g) = g else {
        return Ok(TrackingGains::new(default.0, default.1));
    };
    let t = g.get_ref();
    let k = opt_positive(&t.k, &format!("{key}.k"), default.0, src)?;
    let p = opt_positive(&t.p, &format!("{key}.p"), default.1, src)?;
    let mut gains = TrackingGains::new(k, p);
    if let Some(kt) = &t.k_tilde {
        let v = vector3(kt, &format!("{key}.k_tilde"), src)?;
        if !v.iter().all(|&x| x > 0.0) {
            return Err(src.invalid(
                &kt.span(),
                format!("`{key}.k_tilde` must hold six positive numbers"),
            ));
        }
        gains.k_tilde = dq::Vector6::from_row_slice(&v);
    }
    Ok(gains)
}

/// The tracker's configuration; `circle_center` is `Some` for the tracking phase of
/// relocate-and-track, whose references are fixed.
fn tracking(
    t: &ControlToml,
    ctx: &Context<'_>,
    circle_center: Option<Vector3<f64>>,
) -> Result<Tracking> {
    let src = ctx.src;
    let body = |v: &Option<Spanned<String>>, key: &str| -> Result<usize> {
        match v {
            Some(name) => ctx.body(name, key),
            None => Err(src.invalid(
                &t.controller.span(),
                format!(
                    "this controller needs `{key}`, the name of the tracked body (the thesis: \
                     base = \"cart\", end_effector = \"wrist_3\")"
                ),
            )),
        }
    };
    let base = body(&t.base, "base")?;
    let end_effector = body(&t.end_effector, "end_effector")?;
    if base == end_effector
        && let Some(e) = &t.end_effector
    {
        return Err(src.invalid(&e.span(), "`end_effector` must be another body than `base`"));
    }
    let mut actuators: Vec<Actuator> = actuated_coordinates(t, ctx)?
        .into_iter()
        .map(Actuator::Joint)
        .collect();
    actuators.extend(base_actuators(t, ctx)?);
    if actuators.is_empty() {
        let at = span(&t.actuated).unwrap_or_else(|| t.controller.span());
        return Err(src.invalid(&at, "the tracker needs at least one actuated input"));
    }
    // Table 5.13.
    let base_gains = gains(&t.base_gains, "base_gains", THESIS_BASE_GAINS, src)?;
    let end_effector_gains = gains(
        &t.end_effector_gains,
        "end_effector_gains",
        THESIS_END_EFFECTOR_GAINS,
        src,
    )?;
    let allocation = allocation(t, ctx, (base, end_effector), actuators.len())?;
    // E of (3.104) is 12 × m: with more inputs than rows EᵀE is singular, which the
    // pseudoinverse refuses and SDA's single regularized direction does not repair.
    if actuators.len() > 12 && !matches!(allocation, AllocationSettings::Qp(_)) {
        let at = span(&t.actuated_base)
            .or_else(|| span(&t.actuated))
            .unwrap_or_else(|| t.controller.span());
        return Err(src.invalid(
            &at,
            format!(
                "{} actuated inputs, but the pseudoinverse and SDA need at most 12 (two tracked \
                 poses): E of (3.104) is 12 × m and must keep full column rank",
                actuators.len()
            ),
        ));
    }
    let (base_reference, end_effector_reference) = match circle_center {
        Some(center) => (ReferenceSpec::Hold, ReferenceSpec::Circle { center }),
        None => (
            reference(&t.base_reference, "base_reference", base, ctx)?,
            reference(
                &t.end_effector_reference,
                "end_effector_reference",
                end_effector,
                ctx,
            )?,
        ),
    };
    Ok(Tracking {
        tracker: TrackerSettings {
            base,
            end_effector,
            actuators,
            base_gains,
            end_effector_gains,
            allocation,
        },
        base_reference,
        end_effector_reference,
    })
}

fn allocation(
    t: &ControlToml,
    ctx: &Context<'_>,
    tracked: (usize, usize),
    n_actuators: usize,
) -> Result<AllocationSettings> {
    let src = ctx.src;
    let kind = t
        .allocator
        .as_ref()
        .map_or(AllocatorKind::Pinv, |a| *a.get_ref());
    let sda_keys = [("alpha0", span(&t.alpha0)), ("k_sigma", span(&t.k_sigma))];
    let qp_keys = [
        ("p_delta", span(&t.p_delta)),
        ("reuse_active_set", span(&t.reuse_active_set)),
        ("torque_bounds", span(&t.torque_bounds)),
        ("barrier", t.barrier.first().map(Spanned::span)),
    ];
    match kind {
        AllocatorKind::Pinv => {
            refuse(
                &sda_keys,
                "allocator `pinv` (`alpha0`, `k_sigma` are SDA's)",
                src,
            )?;
            refuse(
                &qp_keys,
                "allocator `pinv` (`p_delta`, `reuse_active_set`, `torque_bounds`, barriers are the QP's)",
                src,
            )?;
            Ok(AllocationSettings::Pseudoinverse)
        }
        AllocatorKind::Sda => {
            refuse(
                &qp_keys,
                "allocator `sda` (`p_delta`, `reuse_active_set`, `torque_bounds`, barriers are the QP's)",
                src,
            )?;
            // Table 5.14.
            let alpha0 = opt_positive(&t.alpha0, "alpha0", THESIS_SDA_ALPHA0, src)?;
            let k_sigma = t
                .k_sigma
                .as_ref()
                .map_or(Ok(THESIS_SDA_K_SIGMA), |k| non_negative(k, "k_sigma", src))?;
            Ok(AllocationSettings::Sda { alpha0, k_sigma })
        }
        AllocatorKind::Qp => {
            refuse(
                &sda_keys,
                "allocator `qp` (`alpha0`, `k_sigma` are SDA's)",
                src,
            )?;
            // Table 5.15's H_δ.
            let p_delta = opt_positive(&t.p_delta, "p_delta", THESIS_P_DELTA, src)?;
            let reuse_active_set = t.reuse_active_set.as_ref().is_none_or(|r| *r.get_ref());
            let mut barriers: Vec<BarrierSettings> = Vec::with_capacity(t.barrier.len());
            for b in &t.barrier {
                let spec = barrier(b, ctx, tracked)?;
                if barriers.iter().any(|other| other.name == spec.name) {
                    return Err(src.invalid(
                        &b.get_ref().name.span(),
                        format!("barrier name `{}` is used twice", spec.name),
                    ));
                }
                barriers.push(spec);
            }
            let torque_bounds = match &t.torque_bounds {
                None => None,
                Some(bounds) => {
                    let v = bounds.get_ref();
                    if v.len() != n_actuators {
                        return Err(src.invalid(
                            &bounds.span(),
                            format!(
                                "`torque_bounds` has {} value(s), but the tracker has {n_actuators} \
                                 actuated inputs",
                                v.len()
                            ),
                        ));
                    }
                    if !v.iter().all(|&x| x.is_finite() && x > 0.0) {
                        return Err(src.invalid(
                            &bounds.span(),
                            "`torque_bounds` must hold positive finite numbers [N m or N]",
                        ));
                    }
                    Some(v.clone())
                }
            };
            // The QP (4.53) has the CLF row, one row per barrier and 2m torque-bound rows.
            let rows = 1 + barriers.len() + torque_bounds.as_ref().map_or(0, |b| 2 * b.len());
            if rows > smm_control::qp::MAX_ROWS {
                let at = span(&t.torque_bounds)
                    .or_else(|| span(&t.allocator))
                    .unwrap_or_else(|| t.controller.span());
                return Err(src.invalid(
                    &at,
                    format!(
                        "the QP would have {rows} rows (the CLF, {} barrier(s){}), more than the \
                         {} its exact fallback handles",
                        barriers.len(),
                        if torque_bounds.is_some() {
                            format!(", {} torque bounds", 2 * n_actuators)
                        } else {
                            String::new()
                        },
                        smm_control::qp::MAX_ROWS
                    ),
                ));
            }
            Ok(AllocationSettings::Qp(QpSettings {
                p_delta,
                barriers,
                torque_bounds,
                reuse_active_set,
            }))
        }
    }
}

fn barrier(
    b: &Spanned<BarrierToml>,
    ctx: &Context<'_>,
    tracked: (usize, usize),
) -> Result<BarrierSettings> {
    let src = ctx.src;
    let t = b.get_ref();
    let name = t.name.get_ref().trim().to_owned();
    if name.is_empty() {
        return Err(src.invalid(&t.name.span(), "a barrier's `name` must not be empty"));
    }
    let kind = *t.function.get_ref();
    let index = || -> Result<usize> {
        let Some(index) = &t.index else {
            return Err(src.invalid(
                &t.function.span(),
                format!(
                    "barrier `{name}`: this function needs `index`, a coordinate of Γ (from 0) or \
                     the name of a one-coordinate joint"
                ),
            ));
        };
        let d = ctx.model.dof();
        match index.get_ref() {
            IndexOrName::Index(k) => usize::try_from(*k).ok().filter(|&k| k < d).ok_or_else(|| {
                src.invalid(
                    &index.span(),
                    format!(
                        "barrier `{name}`: `index` {k} is not a coordinate (0 to {})",
                        d - 1
                    ),
                )
            }),
            IndexOrName::Name(joint) => {
                let j = ctx.joint(joint, &index.span(), "index")?;
                let joint = &ctx.model.joints()[j];
                if joint.dof() != 1 {
                    return Err(src.invalid(
                        &index.span(),
                        format!(
                            "barrier `{name}`: joint `{}` has {} coordinates; give the coordinate's \
                             index in Γ instead",
                            joint.name,
                            joint.dof()
                        ),
                    ));
                }
                Ok(joint.gamma_offset)
            }
        }
    };
    let function = match kind {
        FunctionKind::TaskManipulability => {
            refuse(
                &[
                    ("index", span(&t.index)),
                    ("min", span(&t.min)),
                    ("max", span(&t.max)),
                ],
                &format!("barrier `{name}`: function `task_manipulability` (it takes `bodies`)"),
                src,
            )?;
            let bodies = match &t.bodies {
                None => vec![tracked.0, tracked.1],
                Some(list) => {
                    if list.get_ref().is_empty() {
                        return Err(src.invalid(
                            &list.span(),
                            format!("barrier `{name}`: `bodies` must name at least one body"),
                        ));
                    }
                    list.get_ref()
                        .iter()
                        .map(|n| ctx.body(n, "bodies"))
                        .collect::<Result<Vec<_>>>()?
                }
            };
            FunctionSettings::TaskManipulability { bodies }
        }
        FunctionKind::Limits => {
            refuse(
                &[("bodies", span(&t.bodies))],
                &format!("barrier `{name}`: function `limits` (it takes `index`, `min`, `max`)"),
                src,
            )?;
            let index = index()?;
            let bound = |v: &Option<Spanned<f64>>, key: &str| -> Result<f64> {
                match v {
                    Some(v) => finite(v, key, src),
                    None => Err(src.invalid(
                        &t.function.span(),
                        format!("barrier `{name}`: function `limits` needs `{key}` [rad or m]"),
                    )),
                }
            };
            let (min, max) = (bound(&t.min, "min")?, bound(&t.max, "max")?);
            if min >= max
                && let Some(m) = &t.max
            {
                return Err(src.invalid(
                    &m.span(),
                    format!("barrier `{name}`: `max` ({max}) must exceed `min` ({min})"),
                ));
            }
            FunctionSettings::Limits { index, min, max }
        }
        FunctionKind::Elbow | FunctionKind::ThesisWrist | FunctionKind::Wrist => {
            refuse(
                &[
                    ("bodies", span(&t.bodies)),
                    ("min", span(&t.min)),
                    ("max", span(&t.max)),
                ],
                &format!("barrier `{name}`: a joint function (it takes `index`)"),
                src,
            )?;
            let index = index()?;
            match kind {
                FunctionKind::Elbow => FunctionSettings::Elbow { index },
                FunctionKind::ThesisWrist => FunctionSettings::ThesisWrist { index },
                _ => FunctionSettings::Wrist { index },
            }
        }
    };
    let condition = match t.condition.get_ref() {
        ConditionKind::Reciprocal => {
            refuse(
                &[
                    ("h_min", span(&t.h_min)),
                    ("lambda", span(&t.lambda)),
                    ("k1", span(&t.k1)),
                    ("k0", span(&t.k0)),
                ],
                &format!("barrier `{name}`: condition `reciprocal` (it takes `a`, `b`, `c`)"),
                src,
            )?;
            // Table 5.15: elbow a = b = c = 1; wrist a = 150, b = 50, c = 10.
            let defaults = match kind {
                FunctionKind::Elbow => Some((1.0, 1.0, 1.0)),
                FunctionKind::ThesisWrist | FunctionKind::Wrist => Some((150.0, 50.0, 10.0)),
                FunctionKind::Limits | FunctionKind::TaskManipulability => None,
            };
            let value =
                |v: &Option<Spanned<f64>>, key: &str, default: Option<f64>| match (v, default) {
                    (Some(v), _) => positive(v, key, src),
                    (None, Some(d)) => Ok(d),
                    (None, None) => Err(src.invalid(
                        &t.condition.span(),
                        format!(
                            "barrier `{name}`: the reciprocal condition on this function needs \
                             `{key}` (Table 5.15 gives values for the elbow and wrist only)"
                        ),
                    )),
                };
            ConditionSettings::Reciprocal {
                alpha: value(&t.a, "a", defaults.map(|d| d.0))?,
                b: value(&t.b, "b", defaults.map(|d| d.1))?,
                gamma: value(&t.c, "c", defaults.map(|d| d.2))?,
            }
        }
        ConditionKind::Exponential => {
            refuse(
                &[("a", span(&t.a)), ("b", span(&t.b)), ("c", span(&t.c))],
                &format!(
                    "barrier `{name}`: condition `exponential` (it takes `h_min` and `lambda`, or \
                     `k1` and `k0`)"
                ),
                src,
            )?;
            let Some(h_min) = &t.h_min else {
                return Err(src.invalid(
                    &t.condition.span(),
                    format!("barrier `{name}`: the exponential condition needs `h_min`"),
                ));
            };
            let h_min = finite(h_min, "h_min", src)?;
            let (k1, k0) = match (&t.lambda, &t.k1, &t.k0) {
                (Some(l), None, None) => {
                    let l = positive(l, "lambda", src)?;
                    (2.0 * l, l * l)
                }
                (None, Some(k1), Some(k0)) => (positive(k1, "k1", src)?, positive(k0, "k0", src)?),
                (Some(_), Some(k), _) | (Some(_), None, Some(k)) => {
                    return Err(src.invalid(
                        &k.span(),
                        format!(
                            "barrier `{name}`: give `lambda` (k1 = 2λ, k0 = λ²) or `k1` and `k0`, \
                             not both"
                        ),
                    ));
                }
                _ => {
                    return Err(src.invalid(
                        &t.condition.span(),
                        format!(
                            "barrier `{name}`: the exponential condition needs `lambda` \
                             (critically damped: k1 = 2λ, k0 = λ²) or both `k1` and `k0`"
                        ),
                    ));
                }
            };
            ConditionSettings::Exponential { h_min, k1, k0 }
        }
    };
    Ok(BarrierSettings {
        name,
        function,
        condition,
    })
}

fn reference(
    r: &Option<Spanned<ReferenceToml>>,
    key: &str,
    body: usize,
    ctx: &Context<'_>,
) -> Result<ReferenceSpec> {
    let src = ctx.src;
    let Some(r) = r else {
        return Ok(ReferenceSpec::Hold);
    };
    let t = r.get_ref();
    let kind = *t.kind.get_ref();
    let pose_keys = [
        ("position", span(&t.position)),
        ("offset", span(&t.offset)),
        ("attitude", span(&t.attitude)),
        ("rpy_deg", span(&t.rpy_deg)),
    ];
    let motion_keys = [("start", span(&t.start)), ("duration", span(&t.duration))];
    let center_key = [("center", span(&t.center))];
    let pose = || -> Result<DualQuaternion> {
        let start = ctx.pose_at_start(body);
        let position = match one_of(("position", &t.position), ("offset", &t.offset), src)? {
            Some((p, false)) => to_vector(vector3(p, "position", src)?),
            Some((o, true)) => {
                start.translation_reference() + to_vector(vector3(o, "offset", src)?)
            }
            None if kind == ReferenceKind::PointToPoint => {
                return Err(src.invalid(
                    &t.kind.span(),
                    format!(
                        "`{key}`: a `point_to_point` move needs `position` (inertial) or `offset` \
                         (from the body's position at t = 0) [m]"
                    ),
                ));
            }
            None => start.translation_reference(),
        };
        let q = attitude(&t.attitude, "attitude", &t.rpy_deg, "rpy_deg", src)?
            .unwrap_or_else(|| start.rotation());
        Ok(DualQuaternion::from_rotation_translation_reference(
            q, position,
        ))
    };
    match kind {
        ReferenceKind::Hold => {
            let choice = format!("`{key}` of type `hold` (the body's pose at t = 0)");
            refuse(&pose_keys, &choice, src)?;
            refuse(&motion_keys, &choice, src)?;
            refuse(&center_key, &choice, src)?;
            Ok(ReferenceSpec::Hold)
        }
        ReferenceKind::Circle => {
            let choice = format!(
                "`{key}` of type `circle` (Table 5.12's radius 0.2 m and rate 0.2 rad/s; it takes \
                 `center`)"
            );
            refuse(&pose_keys, &choice, src)?;
            refuse(&motion_keys, &choice, src)?;
            let center = t
                .center
                .as_ref()
                .map_or(Ok(TABLE_5_12_CENTER), |c| vector3(c, "center", src))?;
            Ok(ReferenceSpec::Circle {
                center: to_vector(center),
            })
        }
        ReferenceKind::Constant => {
            let choice = format!("`{key}` of type `constant`");
            refuse(&motion_keys, &choice, src)?;
            refuse(&center_key, &choice, src)?;
            Ok(ReferenceSpec::Constant { pose: pose()? })
        }
        ReferenceKind::PointToPoint => {
            refuse(
                &center_key,
                &format!("`{key}` of type `point_to_point`"),
                src,
            )?;
            let start = t
                .start
                .as_ref()
                .map_or(Ok(0.0), |s| non_negative(s, "start", src))?;
            let Some(duration) = &t.duration else {
                return Err(src.invalid(
                    &t.kind.span(),
                    format!("`{key}`: a `point_to_point` move needs `duration` [s]"),
                ));
            };
            let duration = positive(duration, "duration", src)?;
            Ok(ReferenceSpec::PointToPoint {
                pose: pose()?,
                start,
                duration,
            })
        }
    }
}

fn joint_stabilization(t: &ControlToml, ctx: &Context<'_>) -> Result<Controller> {
    let src = ctx.src;
    let actuated = actuated_coordinates(t, ctx)?;
    if actuated.is_empty() {
        let at = span(&t.actuated).unwrap_or_else(|| t.controller.span());
        return Err(src.invalid(&at, "`actuated` must name at least one joint"));
    }
    let target = match one_of(("target", &t.target), ("target_deg", &t.target_deg), src)? {
        None => DVector::from_iterator(
            actuated.len(),
            actuated.iter().map(|&k| ctx.initial.gamma[k]),
        ),
        Some((v, deg)) => {
            let key = if deg { "target_deg" } else { "target" };
            let d = ctx.model.dof();
            let n = v.get_ref().len();
            if n == d {
                let full = coordinates(v, key, deg, ctx.model, src)?;
                DVector::from_iterator(actuated.len(), actuated.iter().map(|&k| full[k]))
            } else if n == actuated.len() {
                let flags = angular(ctx.model);
                let values = v.get_ref();
                if !values.iter().all(|x| x.is_finite()) {
                    return Err(src.invalid(&v.span(), format!("`{key}` must hold finite numbers")));
                }
                DVector::from_iterator(
                    n,
                    actuated
                        .iter()
                        .zip(values)
                        .map(|(&k, &x)| if deg && flags[k] { x.to_radians() } else { x }),
                )
            } else {
                return Err(src.invalid(
                    &v.span(),
                    format!(
                        "`{key}` has {n} value(s): give all D = {d} coordinates, or one per \
                         actuated coordinate ({})",
                        actuated.len()
                    ),
                ));
            }
        }
    };
    // Table 5.17's K_p = K_v = K_s = 5.
    Ok(Controller::JointStabilization(StabilizerSettings {
        actuated,
        target: target.as_slice().to_vec(),
        // Table 5.17's K_p = K_v = K_s.
        kp: opt_positive(&t.kp, "kp", ManeuverSettings::thesis().arm_kp, src)?,
        kv: opt_positive(&t.kv, "kv", ManeuverSettings::thesis().arm_kv, src)?,
        ks: opt_positive(&t.ks, "ks", ManeuverSettings::thesis().arm_ks, src)?,
    }))
}

fn relocate_and_track(t: &ControlToml, ctx: &Context<'_>) -> Result<Controller> {
    let src = ctx.src;
    let thesis = ManeuverSettings::thesis();
    let center = match &t.center {
        Some(c) => to_vector(vector3(c, "center", src)?),
        None => {
            return Err(src.invalid(
                &t.controller.span(),
                "controller `relocate_and_track` needs `center`, the centre of the circle to \
                 track [m] (Table 5.16: [2, 1, -0.08])",
            ));
        }
    };
    if let Some(at) = span(&t.actuated_base) {
        return Err(src.invalid(
            &at,
            "controller `relocate_and_track` takes joint actuators only: its relocation phase \
             is the joint-space stabilization (3.82), which has no base inputs",
        ));
    }
    let tracking = tracking(t, ctx, Some(center))?;
    let rest = opt_positive(&t.rest, "rest", thesis.rest, src)?;
    let nonneg = |v: &Option<Spanned<f64>>, key: &str, default: f64| {
        v.as_ref()
            .map_or(Ok(default), |v| non_negative(v, key, src))
    };
    let settings = ManeuverSettings {
        delta: nonneg(&t.delta, "delta", thesis.delta)?,
        margin: nonneg(&t.margin, "margin", thesis.margin)?,
        rest,
        arm_kp: opt_positive(&t.kp, "kp", thesis.arm_kp, src)?,
        arm_kv: opt_positive(&t.kv, "kv", thesis.arm_kv, src)?,
        arm_ks: opt_positive(&t.ks, "ks", thesis.arm_ks, src)?,
        base: gains(
            &t.relocation_gains,
            "relocation_gains",
            (thesis.base.k, thesis.base.p),
            src,
        )?,
    };
    Ok(Controller::RelocateAndTrack {
        tracking,
        hold: ctx.initial.gamma.clone(),
        center,
        settings,
    })
}
