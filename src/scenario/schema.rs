//! The TOML layout of a scenario file, as serde reads it (`docs/scenarios.md` documents every
//! key). Values keep their spans ([`Spanned`]) so that the checks made after parsing
//! (`super::build`) can point at them. Every table refuses keys it does not know.

use core::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};
use toml::Spanned;

use crate::toml_input::Table;

/// A vector `[x, y, z]`.
pub(super) type Vector = [f64; 3];
/// A quaternion `[w, x, y, z]`, scalar first.
pub(super) type Quat = [f64; 4];

// The tables of the file, each refused where the file has an array ([`Table`]).
/// `[initial]`.
pub(super) type InitialToml = Table<InitialFields>;
/// `[integrator]`.
pub(super) type IntegratorToml = Table<IntegratorFields>;
/// `[control]`.
pub(super) type ControlToml = Table<ControlFields>;
/// `[control.*_reference]`.
pub(super) type ReferenceToml = Table<ReferenceFields>;
/// `[[monitor]]` items.
pub(super) type MonitorToml = Table<MonitorFields>;
/// `[[disturbance]]` items.
pub(super) type DisturbanceToml = Table<DisturbanceFields>;
/// `[log]`.
pub(super) type LogToml = Table<LogFields>;
/// `[limits]`.
pub(super) type LimitsToml = Table<LimitsFields>;
/// `[plant]`.
pub(super) type PlantToml = Table<PlantFields>;
/// `[[plant.perturbation]]` items.
pub(super) type PerturbationToml = Table<PerturbationFields>;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ScenarioToml {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// The model file, relative to the scenario file.
    pub model: Spanned<String>,
    /// Simulated time [s].
    pub duration: Spanned<f64>,
    pub initial: Option<InitialToml>,
    pub integrator: Option<IntegratorToml>,
    pub control: Option<Spanned<ControlToml>>,
    #[serde(default)]
    pub disturbance: Vec<Spanned<DisturbanceToml>>,
    #[serde(default)]
    pub monitor: Vec<Spanned<MonitorToml>>,
    pub log: Option<LogToml>,
    pub limits: Option<LimitsToml>,
    pub plant: Option<PlantToml>,
}

/// `[initial]`: the state at t = 0.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct InitialFields {
    /// `Γ(0)`, SI (rad, m).
    pub gamma: Option<Spanned<Vec<f64>>>,
    /// `Γ(0)`, angular coordinates in degrees, linear ones in metres.
    pub gamma_deg: Option<Spanned<Vec<f64>>>,
    /// `Γ̇(0)`, SI (rad/s, m/s).
    pub gamma_dot: Option<Spanned<Vec<f64>>>,
    /// `Γ̇(0)`, angular rates in deg/s, linear ones in m/s.
    pub gamma_dot_deg: Option<Spanned<Vec<f64>>>,
    /// The base's position in the inertial frame [m].
    pub base_position: Option<Spanned<Vector>>,
    /// The base's attitude `q_{o_1/I}`.
    pub base_attitude: Option<Spanned<Quat>>,
    /// The base's attitude as roll, pitch, yaw [deg].
    pub base_rpy_deg: Option<Spanned<Vector>>,
    /// `ω^{o_1}_{o_1/I}` [rad/s], body axes.
    pub base_omega: Option<Spanned<Vector>>,
    /// `v^{o_1}` [m/s], body axes.
    pub base_velocity: Option<Spanned<Vector>>,
}

/// `[integrator]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct IntegratorFields {
    pub method: Option<Spanned<Method>>,
    /// RK4 step [s].
    pub step: Option<Spanned<f64>>,
    /// Dormand–Prince tolerances.
    pub rtol: Option<Spanned<f64>>,
    pub atol: Option<Spanned<f64>>,
}

/// `method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum Method {
    Rk4,
    Dopri,
}

/// `[control]`: the controller, its settings tables and its references; `super::build`
/// refuses the tables of another controller than the one named.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ControlFields {
    /// Control rate [Hz].
    pub rate: Option<Spanned<f64>>,
    pub controller: Spanned<ControllerKind>,
    /// The controller's own model file, relative to the scenario file.
    pub model: Option<Spanned<String>>,
    /// `[control.tracker]`: `smm_control::settings::TrackerSettings`, with names
    /// (`crate::named_settings`); the tracking phase of relocate_and_track.
    pub tracker: Option<Spanned<toml::Table>>,
    /// `[control.stabilizer]`: `smm_control::settings::StabilizerSettings`, with names.
    pub stabilizer: Option<Spanned<toml::Table>>,
    /// `[control.maneuver]`: `smm_control::maneuver::ManeuverSettings`.
    pub maneuver: Option<Spanned<toml::Table>>,
    /// relocate_and_track: the centre of the circle the end effector tracks [m].
    pub center: Option<Spanned<Vector>>,
    pub base_reference: Option<Spanned<ReferenceToml>>,
    pub end_effector_reference: Option<Spanned<ReferenceToml>>,
}

/// `controller`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum ControllerKind {
    Tracking,
    JointStabilization,
    RelocateAndTrack,
}

/// `[[monitor]]`: a configuration function evaluated at every log instant, not enforced.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MonitorFields {
    pub name: Spanned<String>,
    /// `smm_control::settings::FunctionSettings`, with names (`crate::named_settings`).
    pub function: Spanned<toml::Table>,
}

/// `[control.base_reference]`, `[control.end_effector_reference]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ReferenceFields {
    #[serde(rename = "type")]
    pub kind: Spanned<ReferenceKind>,
    /// `circle`: the centre [m], the radius [m], the angular rate [rad/s] and the normal of
    /// the plane (inertial axes).
    pub center: Option<Spanned<Vector>>,
    pub radius: Option<Spanned<f64>>,
    pub rate: Option<Spanned<f64>>,
    pub normal: Option<Spanned<Vector>>,
    /// `constant`, `point_to_point`: the position [m], inertial.
    pub position: Option<Spanned<Vector>>,
    /// … or the displacement from the body's position at t = 0 [m], inertial axes.
    pub offset: Option<Spanned<Vector>>,
    /// The attitude `q_{R/I}` (default: the body's at t = 0).
    pub attitude: Option<Spanned<Quat>>,
    /// … or as roll, pitch, yaw [deg].
    pub rpy_deg: Option<Spanned<Vector>>,
    /// `point_to_point`: when the move starts [s] and how long it lasts [s].
    pub start: Option<Spanned<f64>>,
    pub duration: Option<Spanned<f64>>,
}

/// `type` of a reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum ReferenceKind {
    Hold,
    Constant,
    Circle,
    PointToPoint,
}

/// `[[disturbance]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct DisturbanceFields {
    #[serde(rename = "type")]
    pub kind: Spanned<DisturbanceKind>,
    pub body: Spanned<String>,
    /// `sinusoid`: direction (inertial), amplitude [N], ω [rad/s], phase [rad].
    pub axis: Option<Spanned<Vector>>,
    pub amplitude: Option<Spanned<f64>>,
    pub omega: Option<Spanned<f64>>,
    pub phase: Option<Spanned<f64>>,
    /// `constant`: force [N] and torque [N m], inertial axes.
    pub force: Option<Spanned<Vector>>,
    pub torque: Option<Spanned<Vector>>,
}

/// `type` of a disturbance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum DisturbanceKind {
    Sinusoid,
    Constant,
}

/// `[limits]`: the run's budget (`super::limits`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LimitsFields {
    /// Integration steps at most.
    pub steps: Option<Spanned<f64>>,
    /// Log messages at most.
    pub log_messages: Option<Spanned<f64>>,
}

/// `[plant]`: how the simulated plant differs from the scenario's model.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlantFields {
    #[serde(default)]
    pub perturbation: Vec<Spanned<PerturbationToml>>,
}

/// `[[plant.perturbation]]`: changes of the mass properties of the bodies `body` selects.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PerturbationFields {
    /// A label, by which overrides address the item.
    pub name: Option<Spanned<String>>,
    pub body: Spanned<BodySelector>,
    pub mass_scale: Option<Spanned<f64>>,
    /// [kg]
    pub mass_add: Option<Spanned<f64>>,
    pub inertia_scale: Option<Spanned<f64>>,
    /// [kg m²], row by row.
    pub inertia_add: Option<Spanned<[[f64; 3]; 3]>>,
    /// [m], body axes.
    pub com_offset: Option<Spanned<Vector>>,
}

/// The bodies a perturbation changes: one by its index from 0 or its name, or `"*"`, all.
#[derive(Debug)]
pub(super) enum BodySelector {
    All,
    Index(i64),
    Name(String),
}

impl<'de> Deserialize<'de> for BodySelector {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let expecting = "a body index (an integer from 0), a body name, or \"*\" (all bodies)";
        Ok(
            match deserializer.deserialize_any(IndexVisitor(expecting))? {
                IndexOrName::Name(name) if name == "*" => BodySelector::All,
                IndexOrName::Name(name) => BodySelector::Name(name),
                IndexOrName::Index(i) => BodySelector::Index(i),
            },
        )
    }
}

/// `[log]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LogFields {
    /// Log rate [Hz].
    pub rate: Option<Spanned<f64>>,
    pub channels: Option<Spanned<Vec<Spanned<String>>>>,
}

/// A body's index from 0, or its name (what [`BodySelector`] reads).
#[derive(Debug)]
pub(super) enum IndexOrName {
    Index(i64),
    Name(String),
}

/// An integer from 0 or a name, `expecting` that in its messages.
struct IndexVisitor(&'static str);

impl Visitor<'_> for IndexVisitor {
    type Value = IndexOrName;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<IndexOrName, E> {
        Ok(IndexOrName::Index(v))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<IndexOrName, E> {
        Ok(IndexOrName::Index(i64::try_from(v).unwrap_or(i64::MAX)))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<IndexOrName, E> {
        Ok(IndexOrName::Name(v.to_owned()))
    }
}
