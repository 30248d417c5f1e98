//! The JSON Schemas of the log's channels, derived with `schemars` from the types the log
//! writes (`messages`, `foxglove`, [`crate::summary::Summary`]): one type per channel, so
//! layout and schema cannot drift. The `smm.*` schemas declare draft 2020-12; the `foxglove.*`
//! ones are Foxglove's official schemas, which declare no dialect. What depends on the model
//! is added here, in one place: the length of Γ's and 𝒯's arrays (`minItems`/`maxItems`) and
//! their entries' labels and units in the description.

use schemars::JsonSchema;
use schemars::generate::SchemaSettings;
use serde_json::Value;
use smm_dynamics::{JointType, Model};

use super::{Channel, foxglove, messages};
use crate::summary::Summary;

/// The dialect the `smm.*` schemas declare.
const DRAFT: &str = "https://json-schema.org/draft/2020-12/schema";

/// The labels and units of Γ's entries, `name` or `name.component`, in Γ's order.
fn coordinates(model: &Model) -> Vec<(String, &'static str)> {
    let mut joints: Vec<_> = model.joints().iter().collect();
    joints.sort_by_key(|j| j.gamma_offset);
    let mut out = Vec::with_capacity(model.dof());
    for j in joints {
        let parts: &[(&str, &str)] = match j.kind {
            JointType::Revolute => &[("", "rad")],
            JointType::Prismatic => &[("", "m")],
            JointType::Spherical => &[("phi", "rad"), ("theta", "rad"), ("psi", "rad")],
            JointType::Cylindrical => &[("theta", "rad"), ("z", "m")],
            JointType::Cartesian => &[("x", "m"), ("y", "m"), ("z", "m")],
        };
        for (component, unit) in parts {
            let label = if component.is_empty() {
                j.name.clone()
            } else {
                format!("{}.{component}", j.name)
            };
            out.push((label, *unit));
        }
    }
    out
}

fn rate_unit(unit: &str) -> &'static str {
    if unit == "rad" { "rad/s" } else { "m/s" }
}

fn effort_unit(unit: &str) -> &'static str {
    if unit == "rad" { "N·m" } else { "N" }
}

/// `"[0] rail [m], [1] shoulder_pan [rad], …"`.
fn list(coords: &[(String, &'static str)], unit: fn(&str) -> &'static str) -> String {
    coords
        .iter()
        .enumerate()
        .map(|(i, (label, u))| format!("[{i}] {label} [{}]", unit(u)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The schema of `channel` for `model`: the message type's, titled with the channel's schema
/// name, its model-sized arrays sized and their entries listed.
pub(crate) fn schema(channel: Channel, model: &Model) -> Value {
    let mut schema = match channel {
        Channel::Joints => derived::<messages::Joints>(Some(DRAFT)),
        Channel::Actuation => derived::<messages::Actuation>(Some(DRAFT)),
        Channel::Reactions => derived::<messages::Reactions>(Some(DRAFT)),
        Channel::Tracking => derived::<messages::Tracking>(Some(DRAFT)),
        Channel::Energy => derived::<messages::Energy>(Some(DRAFT)),
        Channel::Manipulability => derived::<messages::Manipulability>(Some(DRAFT)),
        Channel::Barriers => derived::<messages::Barriers>(Some(DRAFT)),
        Channel::Qp => derived::<messages::Qp>(Some(DRAFT)),
        Channel::Phase => derived::<messages::Phase>(Some(DRAFT)),
        Channel::Frames => derived::<foxglove::FrameTransforms>(None),
    };
    schema["title"] = channel.schema_name().into();
    for (field, len, entries) in model_sized(channel, model) {
        if let Some(p) = schema["properties"].get_mut(field) {
            p["minItems"] = len.into();
            p["maxItems"] = len.into();
            let d = p["description"].as_str().unwrap_or_default();
            p["description"] = format!("{d} Entries: {entries}.").into();
        }
    }
    schema
}

/// `smm.Summary`, the fields of [`Summary`] as serde writes them.
pub(crate) fn summary() -> Value {
    let mut schema = derived::<Summary>(Some(DRAFT));
    schema["title"] = super::SUMMARY_SCHEMA.into();
    schema
}

/// The arrays of `channel` whose length is the model's: (field, length, entries).
fn model_sized(channel: Channel, model: &Model) -> Vec<(&'static str, usize, String)> {
    let coords = coordinates(model);
    let d = coords.len();
    let ident = |u: &str| -> &'static str { if u == "rad" { "rad" } else { "m" } };
    match channel {
        Channel::Joints => vec![
            ("gamma", d, list(&coords, ident)),
            ("gamma_dot", d, list(&coords, rate_unit)),
        ],
        Channel::Actuation => vec![("joint_actuation", d, list(&coords, effort_unit))],
        Channel::Reactions => {
            let mut joints: Vec<_> = model.joints().iter().collect();
            joints.sort_by_key(|j| j.reaction_offset);
            let ranges = joints
                .iter()
                .map(|j| {
                    let start = j.reaction_offset;
                    format!("{} [{start}..{})", j.name, start + 6 - j.dof())
                })
                .collect::<Vec<_>>()
                .join(", ");
            vec![("reactions", model.n_reactions(), ranges)]
        }
        _ => Vec::new(),
    }
}

/// The schema `schemars` derives from `T` for what serde writes (the serialize contract),
/// every sub-schema inline (no `$defs`, as Foxglove's schemas), declaring `dialect` if any,
/// then [`tidy`].
fn derived<T: JsonSchema + ?Sized>(dialect: Option<&str>) -> Value {
    let settings = SchemaSettings::draft2020_12().for_serialize().with(|s| {
        s.inline_subschemas = true;
        s.meta_schema = dialect.map(|d| d.to_string().into());
    });
    let mut schema = settings
        .into_generator()
        .into_root_schema_for::<T>()
        .to_value();
    tidy(&mut schema);
    schema
}

/// What `schemars` adds that our schemas (and Foxglove's) do not say: `format` (Rust's number
/// types, `double`, `uint32`: not JSON Schema formats) is dropped; descriptions, which are doc
/// comments, get their wrapped lines joined (paragraph breaks kept) and rustdoc's escaped
/// brackets (`\[m\]`) unescaped.
fn tidy(schema: &mut Value) {
    let Value::Object(map) = schema else {
        return; // `true` / `false`
    };
    map.remove("format");
    if let Some(Value::String(d)) = map.get_mut("description") {
        *d = unwrap_doc(d);
    }
    // Down the sub-schemas only: a property may be called `format`.
    for (key, sub) in map.iter_mut() {
        match (key.as_str(), sub) {
            ("properties", Value::Object(properties)) => properties.values_mut().for_each(tidy),
            ("prefixItems", Value::Array(items)) => items.iter_mut().for_each(tidy),
            ("items", items) => tidy(items),
            _ => {}
        }
    }
}

/// `doc` with single line breaks turned into spaces (double ones kept) and `\[`, `\]`
/// unescaped.
fn unwrap_doc(doc: &str) -> String {
    doc.split("\n\n")
        .map(|paragraph| paragraph.split('\n').collect::<Vec<_>>().join(" "))
        .collect::<Vec<_>>()
        .join("\n\n")
        .replace("\\[", "[")
        .replace("\\]", "]")
}
