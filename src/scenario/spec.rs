//! A validated scenario: everything the runner needs, in SI units and radians, with indices
//! resolved against the model. Built from TOML by [`super::parse_scenario`].

use std::path::PathBuf;

use dq::{DualQuaternion, Quaternion};
use nalgebra::{DVector, Vector3};
pub use smm_control::Integrator;
use smm_control::disturbance::Disturbance;
use smm_control::maneuver::ManeuverSettings;
use smm_control::settings::{FunctionSettings, StabilizerSettings, TrackerSettings};

use super::ScenarioError;
use super::limits::Limits;
use super::overrides::{self, Override};
use crate::model_file::ModelFile;

/// A scenario (`docs/scenarios.md`).
#[derive(Clone, Debug)]
pub struct Scenario {
    /// `name`.
    pub name: String,
    /// `description` (empty if none).
    pub description: String,
    /// The scenario file's text, stored in the log's metadata.
    pub source: String,
    /// Where it came from (`origin` of the errors: the path, or what the caller named it).
    pub origin: String,
    /// The directory its relative `model` path starts from (the scenario file's).
    pub dir: PathBuf,
    /// The model, loaded from `model` (a path relative to [`Self::dir`]), or given with the
    /// text ([`super::parse_scenario_with_model`]).
    pub model: ModelFile,
    /// Initial state.
    pub initial: Initial,
    /// Simulated time \[s\], > 0.
    pub duration: f64,
    /// How the dynamics are integrated.
    pub integrator: Integrator,
    /// The controller, if any (none: the free response).
    pub control: Option<Control>,
    /// The simulated plant, when `[[plant.perturbation]]` changes [`Self::model`]'s mass
    /// properties (none: the plant is [`Self::model`]).
    pub plant: Option<Plant>,
    /// Exogenous wrenches, validated against the model.
    pub disturbances: Vec<Disturbance>,
    /// Configuration functions watched at every log instant (`[[monitor]]`).
    pub monitors: Vec<Monitor>,
    /// What is logged, and how often.
    pub log: LogSettings,
    /// The run's budget of steps and log messages.
    pub limits: Limits,
}

impl Scenario {
    /// The scenario as TOML: the file's text, or the text its overrides made
    /// ([`Self::with_overrides`]); read back with [`super::parse_scenario`] and [`Self::dir`]
    /// it gives this scenario again.
    pub fn to_toml(&self) -> &str {
        &self.source
    }

    /// This scenario with `overrides` applied in order (`docs/scenarios.md`, "Overrides"): on
    /// the TOML value tree of [`Self::source`], then read and validated as a file is; its
    /// model is kept unless an override sets `model`. A key that leads nowhere, and a value
    /// the file would refuse there, are refused as [`ScenarioError::Override`] with the
    /// message a file gets.
    pub fn with_overrides(&self, overrides: &[Override]) -> Result<Scenario, ScenarioError> {
        if overrides.is_empty() {
            return Ok(self.clone());
        }
        let applied = overrides::apply(&self.source, &self.origin, overrides)?;
        let keeps_model = overrides.iter().all(|o| o.key.trim() != "model");
        let model = keeps_model.then(|| self.model.clone());
        // Errors elsewhere than at an override are located in the overridden text.
        let origin = format!("{} as overridden", self.origin);
        let mut scenario = super::parse_with(&applied.text, &origin, &self.dir, model)
            .map_err(|e| applied.locate(e, &self.origin, overrides))?;
        scenario.origin.clone_from(&self.origin);
        Ok(scenario)
    }

    /// The simulated plant's model: [`Plant::model`] if the scenario perturbs it, else
    /// [`Self::model`].
    pub fn plant_model(&self) -> &ModelFile {
        self.plant.as_ref().map_or(&self.model, |p| &p.model)
    }

    /// The controller's model: `[control] model` if given, else [`Self::model`] (the nominal
    /// model, never the perturbed plant's).
    pub fn controller_model(&self) -> &ModelFile {
        self.control
            .as_ref()
            .and_then(|c| c.model.as_ref())
            .unwrap_or(&self.model)
    }

    /// Whether the controller and the plant run on different models (`[control] model` or
    /// `[[plant.perturbation]]`).
    pub fn mismatched(&self) -> bool {
        self.plant.is_some() || self.control.as_ref().is_some_and(|c| c.model.is_some())
    }

    /// Simulates `duration` seconds instead of the file's (`smm run --duration`,
    /// `pydq.simulate(duration=…)`); refuses a duration that is not positive and finite, or
    /// that exceeds the scenario's [`Limits`] ([`Self::check_limits`]).
    pub fn set_duration(&mut self, duration: f64) -> Result<(), String> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(format!(
                "duration {duration}: must be a positive number of seconds"
            ));
        }
        let before = self.duration;
        self.duration = duration;
        if let Err(e) = self.check_limits() {
            self.duration = before;
            return Err(format!("duration {duration}: {e}"));
        }
        Ok(())
    }
}

/// The initial state (2.97).
#[derive(Clone, Debug, PartialEq)]
pub struct Initial {
    /// `Γ(0)` (D) [rad or m].
    pub gamma: DVector<f64>,
    /// `Γ̇(0)` (D) [rad/s or m/s].
    pub gamma_dot: DVector<f64>,
    /// The base's pose `q_{o_1/I}`.
    pub base_pose: DualQuaternion,
    /// The base's dual velocity in body axes, `ω + ε v` [rad/s, m/s].
    pub base_velocity: DualQuaternion,
}

/// A controller sampled at `rate` with a zero-order hold.
#[derive(Clone, Debug)]
pub struct Control {
    /// Control rate \[Hz\], > 0.
    pub rate: f64,
    /// What runs.
    pub controller: Controller,
    /// Its own model (`[control] model`, the scenario model's topology), if not the
    /// scenario's.
    pub model: Option<ModelFile>,
}

/// The simulated plant when it differs from the scenario's model (`[[plant.perturbation]]`).
#[derive(Clone, Debug)]
pub struct Plant {
    /// The scenario's model with the perturbed masses, inertias and centres of mass
    /// ([`ModelFile::with_mass_properties`]).
    pub model: ModelFile,
    /// `c_i`: each body's perturbed centre of mass from its frame in the scenario's model, body
    /// axes \[m\] (where the plant's body frames sit).
    pub com_offset: Vec<Vector3<f64>>,
}

/// The controllers a scenario can run.
#[derive(Clone, Debug)]
pub enum Controller {
    /// Joint-space stabilization (3.75)–(3.82) of the `actuated` coordinates to `target`.
    JointStabilization(StabilizerSettings),
    /// Base / end-effector pose tracking (3.83)–(3.106).
    Tracking(Tracking),
    /// Sec. 5.6: relocate the base, then track.
    RelocateAndTrack {
        /// The tracking phase.
        tracking: Tracking,
        /// `Γ_d` held while relocating (D).
        hold: DVector<f64>,
        /// The centre `r̄_0` of the target trajectory \[m\].
        center: Vector3<f64>,
        /// δ, margin, rest threshold, Table 5.17's gains.
        settings: ManeuverSettings,
    },
}

impl Controller {
    /// The pose tracker's configuration, when a tracker runs (in every phase of
    /// relocate-and-track).
    pub fn tracking(&self) -> Option<&Tracking> {
        match self {
            Self::JointStabilization(_) => None,
            Self::Tracking(t) | Self::RelocateAndTrack { tracking: t, .. } => Some(t),
        }
    }
}

/// A configuration function watched at the log instants, not enforced (`[[monitor]]`).
#[derive(Clone, Debug, PartialEq)]
pub struct Monitor {
    /// Its name in the summary (`monitor_min`).
    pub name: String,
    /// `h(Γ)` (4.34).
    pub function: FunctionSettings,
}

/// The pose tracker's configuration: its settings, resolved against the model, and its
/// references.
#[derive(Clone, Debug)]
pub struct Tracking {
    /// Bodies, actuators, gains (Table 5.13) and allocation.
    pub tracker: TrackerSettings,
    /// The base's reference.
    pub base_reference: ReferenceSpec,
    /// The end effector's reference.
    pub end_effector_reference: ReferenceSpec,
}

/// A reference trajectory.
#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceSpec {
    /// Hold the body's pose at t = 0.
    Hold,
    /// A constant pose.
    Constant {
        /// The pose `q_{R/I}`.
        pose: DualQuaternion,
    },
    /// The circle (5.7)–(5.11) with centre r̄₀ \[m\] (Tables 5.12, 5.16), radius, rate, plane
    /// and the constant attitude of (5.8) (the thesis's: the inertial frame's).
    Circle {
        /// r̄₀ \[m\].
        center: Vector3<f64>,
        /// r \[m\] (Table 5.12: 0.2).
        radius: f64,
        /// ω \[rad/s\] (Table 5.12: 0.2).
        rate: f64,
        /// The attitude of the circle's plane (its XY plane holds the circle; Table 5.12: 1).
        plane: Quaternion,
        /// The reference frame's constant attitude `q_{R/I}` (5.8) (the thesis's: 1).
        attitude: Quaternion,
    },
    /// A minimum-jerk ScLERP from the body's pose at t = 0 to `pose`, starting at `start` and lasting
    /// `duration`.
    PointToPoint {
        /// The final pose.
        pose: DualQuaternion,
        /// When the move starts \[s\].
        start: f64,
        /// How long it lasts \[s\].
        duration: f64,
    },
}

/// The log: rate and channels.
#[derive(Clone, Debug, PartialEq)]
pub struct LogSettings {
    /// Log rate \[Hz\], > 0 (samples at multiples of 1/rate, and the final instant).
    pub rate: f64,
    /// The channel groups to write (`docs/mcap.md`); all if the file names none.
    pub channels: Vec<String>,
}
