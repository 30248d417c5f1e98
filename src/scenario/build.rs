//! From the parsed file to a validated [`Scenario`]: the model loaded, names resolved to
//! indices, degrees turned into radians, and every rule of `docs/scenarios.md` checked with the
//! position of the offending value. The controllers' settings are read by
//! `crate::named_settings` and checked by the controllers themselves, each built once here.
//!
//! One module per section of the file (`initial`, `integrator`, `log`, `disturbance`,
//! `monitor`, `plant`, `control` with its `reference`s and `controller_model`), and `values`
//! for the numbers, coordinates and poses they share; this module holds the imports they share
//! and the model's context.

mod control;
mod controller_model;
mod disturbance;
mod initial;
mod integrator;
mod log;
mod monitor;
mod plant;
mod reference;
mod values;

use core::ops::Range;
use std::path::Path;

use dq::{DualQuaternion, Quaternion};
use nalgebra::{DVector, Matrix3, Vector3};
use smm_control::Circle;
use smm_control::disturbance::Disturbance;
use smm_control::settings::TrackerSettings;
use smm_dynamics::{
    JointType, MassProperties, Model, State, Workspace, forward_kinematics, frame_pose,
};
use toml::Spanned;

use self::{
    control::*, controller_model::*, disturbance::*, initial::*, integrator::*, log::*, monitor::*,
    plant::*, reference::*, values::*,
};
use super::error::{ScenarioError, Source};
use super::schema::{
    BodySelector, ControlToml, ControllerKind, DisturbanceKind, DisturbanceToml, InitialToml,
    IntegratorToml, LogToml, Method, MonitorToml, PlantToml, Quat, ReferenceKind, ReferenceToml,
    ScenarioToml, Vector,
};
use super::spec::{
    Control, Controller, Initial, Integrator, LogSettings, Monitor, Plant, ReferenceSpec, Scenario,
    Tracking,
};
use crate::model_file::{ModelFile, PackagePath, parse_model_at};
use crate::named_settings::{not_in_model, quoted};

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
/// How far from unit a quaternion may be (it is then normalized): the tolerance of every pose
/// the library requires unit, `smm_dynamics::POSE_TOLERANCE`.
pub const QUATERNION_TOLERANCE: f64 = smm_dynamics::POSE_TOLERANCE;

type Result<T> = core::result::Result<T, ScenarioError>;

/// The validated scenario of `file` with `model`, or with the model its `model` names,
/// resolved against `dir`.
pub(super) fn build(
    file: ScenarioToml,
    src: Source<'_>,
    dir: &Path,
    model: Option<ModelFile>,
) -> Result<Scenario> {
    let model = match model {
        Some(model) => model,
        None => load_model(&file.model, src, dir)?,
    };
    let duration = positive(&file.duration, "duration", src)?;
    let initial = initial(file.initial.as_ref(), &model, src)?;
    let integrator = integrator(file.integrator.as_ref(), src)?;
    let ctx = Context {
        src,
        file: &model,
        initial: &initial,
    };
    let control = match &file.control {
        None => None,
        Some(c) => {
            let own = c
                .get_ref()
                .model
                .as_ref()
                .map(|path| controller_model(path, &model.model, src, dir))
                .transpose()?;
            let mut control = control(c, &ctx, own.as_ref().unwrap_or(&model))?;
            control.model = own;
            Some(control)
        }
    };
    let plant = plant(file.plant.as_ref(), &model, src)?;
    let disturbances = file
        .disturbance
        .iter()
        .map(|d| disturbance(d, &ctx))
        .collect::<Result<Vec<_>>>()?;
    let monitors = monitors(&file.monitor, &ctx)?;
    let log = log(file.log.as_ref(), src)?;
    let scenario = Scenario {
        name: file.name,
        description: file.description,
        source: src.text.to_owned(),
        origin: src.origin.to_owned(),
        dir: dir.to_path_buf(),
        model,
        initial,
        duration,
        integrator,
        control,
        plant,
        disturbances,
        monitors,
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
    /// The model file: its model, the names of bodies, joints and frames, joint limits.
    file: &'a ModelFile,
    initial: &'a Initial,
}

impl Context<'_> {
    /// The body named `name`, or an error at its span that lists the model's bodies.
    fn body(&self, name: &Spanned<String>, key: &str) -> Result<usize> {
        self.file.model.body_index(name.get_ref()).ok_or_else(|| {
            self.src.invalid_about(
                &name.span(),
                key,
                not_in_model(
                    ("body", "bodies"),
                    name.get_ref(),
                    body_names(&self.file.model),
                ),
            )
        })
    }

    /// The pose at t = 0, from the initial state, of the frame at `offset = q_{e/o_b}` on
    /// `body` (the body's own frame for the identity).
    fn pose_at_start(&self, (body, offset): (usize, DualQuaternion)) -> DualQuaternion {
        let mut ws = Workspace::new(&self.file.model);
        forward_kinematics(&self.file.model, &mut ws, &self.initial_state());
        frame_pose(&ws, body, &offset)
    }

    /// The configuration at t = 0 (`Γ(0)` and the base's pose), at rest.
    fn initial_state(&self) -> State {
        let mut state = State::new(&self.file.model);
        state
            .gamma_mut()
            .copy_from_slice(self.initial.gamma.as_slice());
        state.set_q_base(&self.initial.base_pose);
        state
    }
}

pub(super) fn body_names(model: &Model) -> Vec<&str> {
    model.bodies().iter().map(|b| b.name.as_str()).collect()
}

pub(super) fn joint_names(model: &Model) -> Vec<&str> {
    model.joints().iter().map(|j| j.name.as_str()).collect()
}

/// Reads and validates the model file `model` names, relative to `dir`.
pub(super) fn load_model(
    model: &Spanned<String>,
    src: Source<'_>,
    dir: &Path,
) -> Result<ModelFile> {
    let path = dir.join(model.get_ref());
    let tried = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|error| ScenarioError::ModelRead {
        at: src.at(&model.span()),
        model: model.get_ref().clone(),
        tried: tried.clone(),
        error,
    })?;
    parse_model_at(&text, &path, &PackagePath::from_env()).map_err(|error| ScenarioError::Model {
        at: src.at(&model.span()),
        error: Box::new(error),
    })
}
