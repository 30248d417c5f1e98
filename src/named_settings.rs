//! The controllers' settings as a user writes them, with names where `smm_control::settings`
//! has indices: a scenario's `[control.tracker]` and `[control.stabilizer]`, a `[[monitor]]`'s
//! function, and the dict `pydq.PoseTracker.from_settings` takes. Each is read as a JSON value,
//! its names resolved against a model file, then deserialized; an error names the key it is
//! about ([`SettingsError::path`]), so a scenario can point at its line.
//!
//! What is resolved:
//! - a body (`base`, `end_effector`, a function's `bodies`) by its name;
//! - `end_effector` also by a named frame of the model file (a URDF link merged into its
//!   body), which sets `end_effector_offset` to the frame's pose in its body;
//! - an actuator `{ joint = "name" }` into one actuator per coordinate of that joint,
//!   `{ base = "fx" }` (`fx` … `tz`) into its wrench component; `{ joint = "all" }` is every
//!   joint coordinate that no coupling drives (its leader does), `{ base = "all" }` the six
//!   wrench components; no `actuators` (a stabilizer's `actuated`) means `{ joint = "all" }`;
//! - a function's `index` by the name of a one-coordinate joint; `limits` without `min` or
//!   `max` takes the model file's bound;
//! - `torque_bounds = "effort"`: each actuated joint's effort limit from the model file;
//! - a `sampled_exponential` condition without `period`: the control period, if the caller
//!   knows it (a scenario's `1/rate`).
//!
//! Nothing else is filled in or checked here: the controllers validate their settings when
//! they are built.

use core::fmt;

use serde::de::DeserializeOwned;
use serde_json::{Map, Value, json};
use smm_control::settings::{FunctionSettings, QpSettings, StabilizerSettings, TrackerSettings};
use smm_dynamics::Model;

use crate::model_file::ModelFile;

/// The base wrench components `Actuator::Base(k)`, in the base's tilde layout.
pub const BASE_COMPONENTS: [&str; 6] = ["fx", "fy", "fz", "tx", "ty", "tz"];

/// One step of a key path: a table's key or an array's index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Step {
    /// A key of a table.
    Key(String),
    /// An item of an array, from 0.
    Index(usize),
}

/// A refused setting: where (the key path from the settings' root) and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SettingsError {
    /// The key the message is about; empty for the settings as a whole.
    pub path: Vec<Step>,
    /// What is wrong.
    pub message: String,
}

impl SettingsError {
    fn at(path: &[Step], message: impl Into<String>) -> Self {
        Self {
            path: path.to_vec(),
            message: message.into(),
        }
    }
}

/// `a.b[2].c`.
pub fn dotted(path: &[Step]) -> String {
    let mut s = String::new();
    for step in path {
        match step {
            Step::Key(k) if s.is_empty() => s.push_str(k),
            Step::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

impl fmt::Display for SettingsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "`{}`: {}", dotted(&self.path), self.message)
        }
    }
}

impl std::error::Error for SettingsError {}

type Result<T> = core::result::Result<T, SettingsError>;

/// The pose tracker's settings from `value`, names resolved against `file`; `period` is the
/// control period \[s\] a sampled barrier condition takes when it gives none.
pub fn tracker_settings(
    file: &ModelFile,
    mut value: Value,
    period: Option<f64>,
) -> Result<TrackerSettings> {
    let names = Names { file };
    let map = root(&mut value)?;
    names.body(map, "base", &[])?;
    names.end_effector(map)?;
    let actuators = key(&[], "actuators");
    let list = match map.remove("actuators") {
        None => names
            .model()
            .free_coordinates()
            .map(|k| json!({ "joint": k }))
            .collect(),
        Some(Value::Array(items)) => names.actuators(items, &actuators)?,
        Some(_) => {
            return Err(SettingsError::at(
                &actuators,
                "expected an array of actuators, `{ joint = name or index }` or \
                 `{ base = \"fx\" … \"tz\" or index }`",
            ));
        }
    };
    map.insert("actuators".into(), Value::Array(list.clone()));
    if let Some(Value::Object(allocation)) = map.get_mut("allocation") {
        let at = key(&[], "allocation");
        no_pseudoinverse_keys(allocation, &at)?;
        names.torque_bounds(allocation, &list, &at)?;
        if let Some(Value::Array(barriers)) = allocation.get_mut("barriers") {
            let at = key(&at, "barriers");
            for (i, barrier) in barriers.iter_mut().enumerate() {
                let at = [at.clone(), vec![Step::Index(i)]].concat();
                let Value::Object(barrier) = barrier else {
                    continue; // refused by serde, at this path
                };
                if let Some(function) = barrier.get_mut("function") {
                    names.function(function, &key(&at, "function"))?;
                }
                if let (Some(Value::Object(c)), Some(period)) =
                    (barrier.get_mut("condition"), period)
                    && c.get("type").and_then(Value::as_str) == Some("sampled_exponential")
                    && !c.contains_key("period")
                {
                    c.insert("period".into(), Value::from(period));
                }
            }
        }
        qp_keys(allocation, &at)?;
    }
    deserialize(value)
}

/// The joint stabilizer's settings from `value`, names resolved against `file`; no `target`
/// means `initial_gamma` at the controlled coordinates (Γ(0): hold the arm where it starts).
pub fn stabilizer_settings(
    file: &ModelFile,
    mut value: Value,
    initial_gamma: &[f64],
) -> Result<StabilizerSettings> {
    let names = Names { file };
    let map = root(&mut value)?;
    let at = key(&[], "actuated");
    let actuated: Vec<Value> = match map.remove("actuated") {
        None => names.model().free_coordinates().map(Value::from).collect(),
        Some(Value::Array(items)) => {
            let mut out = Vec::with_capacity(items.len());
            let d = names.model().dof();
            for (i, item) in items.into_iter().enumerate() {
                let at = [at.clone(), vec![Step::Index(i)]].concat();
                match &item {
                    Value::String(name) => {
                        out.extend(names.joint_coordinates(name, &at)?.map(Value::from));
                    }
                    _ => match item.as_u64().filter(|&k| k < d as u64) {
                        Some(k) => out.push(Value::from(k)),
                        None => {
                            return Err(SettingsError::at(
                                &at,
                                format!(
                                    "expected a joint name or a coordinate of Γ (0 ≤ k < {d}), \
                                     got {item}"
                                ),
                            ));
                        }
                    },
                }
            }
            out
        }
        Some(_) => {
            return Err(SettingsError::at(
                &at,
                "expected an array of joint names or coordinate indices",
            ));
        }
    };
    if !map.contains_key("target") {
        let target: Vec<Value> = actuated
            .iter()
            .filter_map(|k| k.as_u64().and_then(|k| initial_gamma.get(k as usize)))
            .map(|&g| Value::from(g))
            .collect();
        map.insert("target".into(), Value::Array(target));
    }
    map.insert("actuated".into(), Value::Array(actuated));
    deserialize(value)
}

/// A unit variant of an internally tagged enum ignores other keys: the pseudoinverse's are
/// refused here.
fn no_pseudoinverse_keys(allocation: &Map<String, Value>, path: &[Step]) -> Result<()> {
    if allocation.get("method").and_then(Value::as_str) != Some("pseudoinverse") {
        return Ok(());
    }
    match allocation.keys().find(|k| *k != "method") {
        Some(k) => Err(SettingsError::at(
            &key(path, k),
            format!("unknown field `{k}`: the pseudoinverse takes no settings"),
        )),
        None => Ok(()),
    }
}

/// The errors serde would report at a QP `allocation` itself, at their keys: an internally
/// tagged enum reads its content in one piece, so an error inside it names only the enum's
/// key. The QP's settings are read once more on their own, where an error names its key (the
/// barrier, its function or condition).
fn qp_keys(allocation: &Map<String, Value>, path: &[Step]) -> Result<()> {
    if allocation.get("method").and_then(Value::as_str) != Some("qp") {
        return Ok(());
    }
    let mut rest = allocation.clone();
    rest.remove("method");
    deserialize::<QpSettings>(Value::Object(rest)).map_err(|e| SettingsError {
        path: [path.to_vec(), e.path].concat(),
        message: e.message,
    })?;
    Ok(())
}

/// A configuration function `h(Γ)` (4.34) from `value` (`{ type = "limits", index = "elbow" }`),
/// names resolved against `file`.
pub fn function_settings(file: &ModelFile, mut value: Value) -> Result<FunctionSettings> {
    Names { file }.function(&mut value, &[])?;
    deserialize(value)
}

/// `T` from `value`; an error names the key it is about.
pub fn deserialize<T: DeserializeOwned>(value: Value) -> Result<T> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let mut path: Vec<Step> = e
            .path()
            .iter()
            .filter_map(|s| match s {
                serde_path_to_error::Segment::Seq { index } => Some(Step::Index(*index)),
                serde_path_to_error::Segment::Map { key } => Some(Step::Key(key.clone())),
                _ => None,
            })
            .collect();
        let message = e.into_inner().to_string();
        // Inside an enum serde names an unknown key in its message only, the path ending at
        // its table.
        if let Some(k) = message
            .strip_prefix("unknown field `")
            .and_then(|m| m.split('`').next())
            && path.last() != Some(&Step::Key(k.to_owned()))
        {
            path.push(Step::Key(k.to_owned()));
        }
        SettingsError { path, message }
    })
}

/// The table at the settings' root.
fn root(value: &mut Value) -> Result<&mut Map<String, Value>> {
    match value {
        Value::Object(map) => Ok(map),
        _ => Err(SettingsError::at(&[], "the settings must be a table")),
    }
}

/// `path` and then `k`.
fn key(path: &[Step], k: &str) -> Vec<Step> {
    let mut p = path.to_vec();
    p.push(Step::Key(k.to_owned()));
    p
}

/// The names of one model file.
struct Names<'a> {
    file: &'a ModelFile,
}

impl Names<'_> {
    fn model(&self) -> &Model {
        &self.file.model
    }

    /// `map[k]`, a body's name, replaced by its index.
    fn body(&self, map: &mut Map<String, Value>, k: &str, path: &[Step]) -> Result<()> {
        if let Some(v) = map.get_mut(k) {
            self.body_value(v, &key(path, k))?;
        }
        Ok(())
    }

    /// `v`, a body's name, replaced by its index.
    fn body_value(&self, v: &mut Value, path: &[Step]) -> Result<()> {
        if let Value::String(name) = v {
            let model = self.model();
            let names = model.bodies().iter().map(|b| b.name.as_str());
            let i = model
                .body_index(name)
                .ok_or_else(|| unknown(path, ("body", "bodies"), name, names))?;
            *v = Value::from(i);
        }
        Ok(())
    }

    /// `end_effector`: a body, or a named frame and its pose in its body.
    fn end_effector(&self, map: &mut Map<String, Value>) -> Result<()> {
        let name = match map.get("end_effector") {
            Some(Value::String(name)) if self.model().body_index(name).is_none() => name.clone(),
            _ => return self.body(map, "end_effector", &[]),
        };
        let Some(frame) = self.file.frame(&name) else {
            if self.file.frames.is_empty() {
                return self.body(map, "end_effector", &[]);
            }
            return Err(SettingsError::at(
                &key(&[], "end_effector"),
                format!(
                    "the model has no body or frame `{name}`; its bodies are {}; its frames are \
                     {}",
                    quoted(self.model().bodies().iter().map(|b| b.name.as_str())),
                    quoted(self.file.frames.iter().map(|f| f.name.as_str()))
                ),
            ));
        };
        if map.contains_key("end_effector_offset") {
            return Err(SettingsError::at(
                &key(&[], "end_effector_offset"),
                format!(
                    "`end_effector` names the frame `{name}`, which sets the offset: give one or \
                     the other"
                ),
            ));
        }
        let offset: Vec<f64> = frame.pose.to_vec8().iter().copied().collect();
        map.insert("end_effector".into(), Value::from(frame.body));
        map.insert("end_effector_offset".into(), Value::from(offset));
        Ok(())
    }

    /// The coordinates of the joint `name`.
    fn joint_coordinates(&self, name: &str, path: &[Step]) -> Result<core::ops::Range<usize>> {
        let model = self.model();
        let names = model.joints().iter().map(|j| j.name.as_str());
        let j = model
            .joint_index(name)
            .ok_or_else(|| unknown(path, ("joint", "joints"), name, names))?;
        let joint = &model.joints()[j];
        Ok(joint.gamma_offset..joint.gamma_offset + joint.dof())
    }

    /// A tracker's `actuators`, each item checked and its joints and base components by name
    /// resolved (a joint's name or `"all"` gives several).
    fn actuators(&self, items: Vec<Value>, path: &[Step]) -> Result<Vec<Value>> {
        let d = self.model().dof();
        let mut out = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let at = [path.to_vec(), vec![Step::Index(i)]].concat();
            let Some((kind, v)) = item
                .as_object()
                .filter(|m| m.len() == 1)
                .and_then(|m| m.iter().next())
            else {
                return Err(SettingsError::at(
                    &at,
                    format!(
                        "expected `{{ joint = name, index or \"all\" }}` or `{{ base = \"fx\" … \
                         \"tz\", index or \"all\" }}`, got {item}"
                    ),
                ));
            };
            let at = key(&at, kind);
            let index = |n: usize, what: &str| {
                v.as_u64()
                    .map(|k| k as usize)
                    .filter(|&k| k < n)
                    .ok_or_else(|| {
                        SettingsError::at(&at, format!("expected {what} (0 ≤ k < {n}), got {v}"))
                    })
            };
            let inputs: Vec<usize> = match (kind.as_str(), v.as_str()) {
                ("joint", Some("all")) => self.model().free_coordinates().collect(),
                ("joint", Some(name)) => self.joint_coordinates(name, &at)?.collect(),
                ("joint", None) => vec![index(d, "a joint name, \"all\" or a coordinate of Γ")?],
                ("base", Some("all")) => (0..BASE_COMPONENTS.len()).collect(),
                ("base", Some(name)) => {
                    vec![
                        BASE_COMPONENTS
                            .iter()
                            .position(|c| c == &name)
                            .ok_or_else(|| {
                                SettingsError::at(
                                    &at,
                                    format!(
                                        "unknown base wrench component `{name}`, expected one \
                                         of {} (force and torque on the base, body axes) or \
                                         \"all\"",
                                        quoted(BASE_COMPONENTS.iter().copied())
                                    ),
                                )
                            })?,
                    ]
                }
                ("base", None) => vec![index(6, "a component name, \"all\" or an index")?],
                _ => {
                    return Err(SettingsError::at(
                        &at,
                        format!("unknown actuator `{kind}`, expected `joint` or `base`"),
                    ));
                }
            };
            out.extend(inputs.into_iter().map(|k| json!({ kind: k })));
        }
        Ok(out)
    }

    /// `torque_bounds = "effort"`: the model file's effort limit of each actuated joint.
    fn torque_bounds(
        &self,
        allocation: &mut Map<String, Value>,
        actuators: &[Value],
        path: &[Step],
    ) -> Result<()> {
        let at = key(path, "torque_bounds");
        match allocation.get("torque_bounds") {
            Some(Value::String(s)) if s == "effort" => {}
            Some(Value::String(s)) => {
                return Err(SettingsError::at(
                    &at,
                    format!(
                        "expected \"effort\" or an array of numbers (the model's effort limits, or \
                         one bound per input), got \"{s}\""
                    ),
                ));
            }
            _ => return Ok(()),
        }
        let mut bounds = Vec::with_capacity(actuators.len());
        for a in actuators {
            let refuse = |what: String| {
                SettingsError::at(
                    &at,
                    format!(
                        "\"effort\": the model gives no effort limit for {what}; give one bound \
                         per actuated input [N m or N]"
                    ),
                )
            };
            // Every actuator is checked by `Self::actuators`.
            if let Some(k) = a.get("joint").and_then(Value::as_u64)
                && let Some((joint, limits)) = self.coordinate_limits(k as usize)
            {
                let effort = limits.and_then(|l| l.effort);
                let what = || format!("joint `{}` (coordinate {k})", joint.name);
                bounds.push(effort.ok_or_else(|| refuse(what()))?);
            } else {
                let k = a.get("base").and_then(Value::as_u64).unwrap_or(0) as usize;
                let name = BASE_COMPONENTS.get(k).copied().unwrap_or("?");
                return Err(refuse(format!("the base wrench component `{name}`")));
            }
        }
        allocation.insert("torque_bounds".into(), Value::from(bounds));
        Ok(())
    }

    /// The joint that moves coordinate `k` of Γ (`None` if Γ has no such coordinate), and its
    /// limits from the model file when it has one coordinate (limits are given per
    /// one-coordinate joint, as in a URDF).
    fn coordinate_limits(
        &self,
        k: usize,
    ) -> Option<(&smm_dynamics::Joint, Option<crate::model_file::JointLimits>)> {
        let joints = self.model().joints();
        let j = joints
            .iter()
            .position(|j| (j.gamma_offset..j.gamma_offset + j.dof()).contains(&k))?;
        let limits = (joints[j].dof() == 1)
            .then(|| self.file.joint_limits.get(j).copied())
            .flatten();
        Some((&joints[j], limits))
    }

    /// A configuration function: `index` by a one-coordinate joint's name, `bodies` by name,
    /// `limits`' missing bounds from the model file.
    fn function(&self, function: &mut Value, path: &[Step]) -> Result<()> {
        let Value::Object(map) = function else {
            return Ok(()); // refused by serde, at this path
        };
        if let Some(Value::String(name)) = map.get("index") {
            let at = key(path, "index");
            let coordinates = self.joint_coordinates(name, &at)?;
            if coordinates.len() != 1 {
                return Err(SettingsError::at(
                    &at,
                    format!(
                        "joint `{name}` has {} coordinates; give the coordinate's index in Γ \
                         instead",
                        coordinates.len()
                    ),
                ));
            }
            map.insert("index".into(), Value::from(coordinates.start));
        }
        if let Some(Value::Array(bodies)) = map.get_mut("bodies") {
            let at = key(path, "bodies");
            for (i, b) in bodies.iter_mut().enumerate() {
                self.body_value(b, &[at.clone(), vec![Step::Index(i)]].concat())?;
            }
        }
        if map.get("type").and_then(Value::as_str) == Some("limits")
            && let Some(k) = map.get("index").and_then(Value::as_u64)
        {
            let Some((joint, limits)) = self.coordinate_limits(k as usize) else {
                let d = self.model().dof();
                return Err(SettingsError::at(
                    &key(path, "index"),
                    format!("coordinate {k} is not in Γ (0 ≤ k < {d})"),
                ));
            };
            for (bound, model_bound) in [
                ("min", limits.and_then(|l| l.lower)),
                ("max", limits.and_then(|l| l.upper)),
            ] {
                if map.contains_key(bound) {
                    continue;
                }
                let Some(x) = model_bound else {
                    return Err(SettingsError::at(
                        path,
                        format!(
                            "function `limits` needs `{bound}` [rad or m]: the model gives no \
                             {} limit for joint `{}` (coordinate {k})",
                            if bound == "min" { "lower" } else { "upper" },
                            joint.name
                        ),
                    ));
                };
                map.insert(bound.into(), Value::from(x));
            }
        }
        Ok(())
    }
}

/// The model has no `what` (singular, plural) called `name`: the error lists those it has.
fn unknown<'a>(
    path: &[Step],
    what: (&str, &str),
    name: &str,
    names: impl Iterator<Item = &'a str>,
) -> SettingsError {
    SettingsError::at(path, not_in_model(what, name, names))
}

/// `the model has no body `x`; its bodies are …`: a name the model does not have, for an error
/// message, with the names it has (`what` singular and plural).
pub(crate) fn not_in_model<S: AsRef<str>>(
    (one, many): (&str, &str),
    name: &str,
    names: impl IntoIterator<Item = S>,
) -> String {
    format!(
        "the model has no {one} `{name}`; its {many} are {}",
        quoted(names)
    )
}

/// `` `a`, `b`, `c` ``: names listed in an error message.
pub(crate) fn quoted<S: AsRef<str>>(names: impl IntoIterator<Item = S>) -> String {
    names
        .into_iter()
        .map(|n| format!("`{}`", n.as_ref()))
        .collect::<Vec<_>>()
        .join(", ")
}
