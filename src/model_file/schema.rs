//! The TOML layout of a model file, as serde reads it (`docs/models.md` documents every key).
//! Values keep their spans ([`Spanned`]) so that checks made after parsing can point at them.

use core::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use smm_dynamics::JointType;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::toml_input::Table;

/// A 3×3 matrix, row by row [kg m²].
pub(super) type Matrix = [[f64; 3]; 3];
/// A quaternion `[w, x, y, z]`, scalar first.
pub(super) type Quat = [f64; 4];
/// A vector `[x, y, z]` [m].
pub(super) type Vector = [f64; 3];

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileToml {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub reference: Option<Spanned<ReferenceToml>>,
    #[serde(default)]
    pub body: Vec<Spanned<BodyToml>>,
    #[serde(default)]
    pub joint: Vec<Spanned<JointToml>>,
    #[serde(default)]
    pub mount: Vec<Spanned<MountToml>>,
    #[serde(default)]
    pub visual: Vec<Spanned<VisualToml>>,
}

/// `[reference]`, refused as an array ([`Table`]).
pub(super) type ReferenceToml = Table<ReferenceFields>;
/// `[[body]]` items, each refused as an array.
pub(super) type BodyToml = Table<BodyFields>;
/// `[[joint]]` items, each refused as an array.
pub(super) type JointToml = Table<JointFields>;
/// `[[visual]]` items, each refused as an array.
pub(super) type VisualToml = Table<VisualFields>;

/// `[[visual]]`: a shape drawn on a body (`docs/models.md`), as a URDF `<visual>`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct VisualFields {
    /// The body it is drawn on.
    pub body: Spanned<String>,
    /// `box`, `cylinder`, `sphere` or `mesh`.
    pub shape: Spanned<String>,
    /// A box's edges [m].
    pub size: Option<Spanned<Vector>>,
    /// A cylinder's or sphere's radius [m].
    pub radius: Option<Spanned<f64>>,
    /// A cylinder's length along the shape's Z [m].
    pub length: Option<Spanned<f64>>,
    /// A mesh's file or URL.
    pub file: Option<Spanned<String>>,
    /// The shape's frame's attitude in the body's frame (default 1).
    pub q_visual_body: Option<Spanned<Quat>>,
    /// The shape's centre from the body's CoM, body axes [m] (default 0).
    pub r_visual_body: Option<Spanned<Vector>>,
    /// `[r, g, b, a]` in 0..1.
    pub color: Option<Spanned<[f64; 4]>>,
}

/// `[[mount]]` items, each refused as an array.
pub(super) type MountToml = Table<MountFields>;

/// `[[mount]]`: a URDF's root link fixed to a body of the file (`super::mount`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MountFields {
    /// The URDF, relative to the model file.
    pub urdf: Spanned<String>,
    /// The body it is mounted on.
    pub body: Spanned<String>,
    /// Put before every name of the URDF's links and joints (default none).
    pub prefix: Option<Spanned<String>>,
    /// The root link frame's attitude in the body's frame (default 1).
    pub q_root_body: Option<Spanned<Quat>>,
    /// The root link frame's origin from the body's CoM, body axes [m] (default 0).
    pub r_root_body: Option<Spanned<Vector>>,
    /// Joints of the URDF (its own names, before `prefix`) held at a coordinate [rad or m],
    /// each made a fixed joint at that pose (`super::urdf::lock`).
    pub lock: Option<Spanned<std::collections::BTreeMap<String, f64>>>,
    /// `"independent"` (default) or `"coupled"`: whether the URDF's `<mimic>` joints are
    /// enforced as couplings (`smm_dynamics::coupling`).
    pub mimic: Option<Spanned<String>>,
}

/// `[reference]`: the file's offsets were measured in the inertial frame at a reference
/// configuration (Table 5.5 and (5.5)); each joint gives its coordinate there.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ReferenceFields {
    /// `q_{o_1/I}` at the reference configuration (default 1).
    pub q_base: Option<Spanned<Quat>>,
}

/// `[[body]]`: a rigid body, its frame at its center of mass (Table 5.1, Tables 5.6–5.7).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BodyFields {
    pub name: Spanned<String>,
    /// `m_{o_i}` [kg].
    pub mass: Spanned<f64>,
    /// `Ī_{o_i}` in body axes [kg m²].
    pub inertia: Option<Spanned<Matrix>>,
    /// `Ī_CAD` in CAD axes [kg m²], turned by `q_body_cad` through (5.2)–(5.3).
    pub inertia_cad: Option<Spanned<Matrix>>,
    /// `q_{o_i/CAD}` (Table 5.4).
    pub q_body_cad: Option<Spanned<Quat>>,
}

/// `[[joint]]`: a joint between a parent and a child body (Tables 5.2, 5.8).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct JointFields {
    pub name: Spanned<String>,
    #[serde(rename = "type")]
    pub kind: JointKind,
    pub parent: Spanned<String>,
    pub child: Spanned<String>,
    /// `q_{i/o_k}` at zero coordinates.
    pub q_joint_parent: Spanned<Quat>,
    /// `q_{o_{i+1}/i}` (default 1).
    pub q_child_joint: Option<Spanned<Quat>>,
    /// `r^{o_k}_{i/o_k}` at zero coordinates, parent axes [m].
    pub r_joint_parent: Option<Spanned<Vector>>,
    /// `r^{o_{i+1}}_{o_{i+1}/i}`, child axes [m].
    pub r_child_joint: Option<Spanned<Vector>>,
    /// `r^I_{i/o_k}` at the reference configuration [m].
    pub r_joint_parent_inertial: Option<Spanned<Vector>>,
    /// `r^I_{o_{i+1}/i}` at the reference configuration [m].
    pub r_child_joint_inertial: Option<Spanned<Vector>>,
    /// `Γ_{J_i}` at the reference configuration, SI (rad, m).
    pub reference: Option<Spanned<Coordinates>>,
    /// `Γ_{J_i}` at the reference configuration in degrees (R and S joints).
    pub reference_deg: Option<Spanned<Coordinates>>,
}

/// The joint type letter of Table 2.6, refused at its own span when unknown.
#[derive(Clone, Copy, Debug)]
pub(super) struct JointKind(pub JointType);

impl<'de> Deserialize<'de> for JointKind {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let letter = String::deserialize(deserializer)?;
        letter.parse().map(JointKind).map_err(de::Error::custom)
    }
}

/// Joint coordinates: a number for a one-coordinate joint, an array otherwise.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Coordinates(pub Vec<f64>);

impl<'de> Deserialize<'de> for Coordinates {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct CoordinatesVisitor;

        impl<'de> Visitor<'de> for CoordinatesVisitor {
            type Value = Coordinates;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or an array of numbers")
            }

            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Coordinates, E> {
                Ok(Coordinates(vec![v]))
            }

            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Coordinates, E> {
                Ok(Coordinates(vec![v as f64]))
            }

            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Coordinates, E> {
                Ok(Coordinates(vec![v as f64]))
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Coordinates, A::Error> {
                let mut values = Vec::new();
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                Ok(Coordinates(values))
            }
        }

        deserializer.deserialize_any(CoordinatesVisitor)
    }
}

/// "body `x`: ", "joint `x`: " or "[reference]: " for the table the byte `offset` of `text`
/// lies in (the last table header before it), or nothing for the top level. Read from the
/// tables as the TOML reader sees them before converting values, so that a value the strict
/// read refuses (a number that overflows) does not hide them.
pub(super) fn context(text: &str, offset: usize) -> String {
    let root = DeTable::parse_recoverable(text).0;
    let mut tables: Vec<(usize, String)> = Vec::new();
    for (key, value) in root.get_ref() {
        let kind = key.get_ref().as_ref();
        match (kind, value.get_ref()) {
            ("reference", _) => {
                let start = key.span().start.min(value.span().start);
                tables.push((start, "[reference]: ".to_owned()));
            }
            ("body" | "joint" | "mount" | "visual", DeValue::Array(items)) => {
                let key = match kind {
                    "mount" => "urdf",
                    "visual" => "body",
                    _ => "name",
                };
                for item in items.iter() {
                    let DeValue::Table(table) = item.get_ref() else {
                        continue;
                    };
                    let name = table.iter().find(|(k, _)| k.get_ref() == key);
                    let label = match name.map(|(_, v)| v.get_ref()) {
                        Some(DeValue::String(name)) => format!("{kind} `{name}`: "),
                        _ => format!("unnamed {kind}: "),
                    };
                    tables.push((item.span().start, label));
                }
            }
            _ => {}
        }
    }
    tables
        .into_iter()
        .filter(|&(start, _)| start <= offset)
        .max_by_key(|&(start, _)| start)
        .map(|(_, label)| label)
        .unwrap_or_default()
}
