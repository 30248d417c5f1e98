//! `foxglove.SceneUpdate`, the `/scene` message written once at the start of every log: an
//! entity per body, drawn in that body's frame (`frame_locked`, so it moves with the body's
//! `/tf` transform): by the body's visuals when its model file gives some (a URDF's `<visual>`
//! boxes, cylinders, spheres and meshes, a mesh as a `ModelPrimitive` by URL), else by
//! primitives computed from the model alone:
//!
//! - the body's equivalent-inertia box: the uniform box with the body's mass and principal
//!   moments, at its centre of mass, on its principal axes (edges `a_x² = 6 (I_y + I_z − I_x) /
//!   m` and alike; the bundled bus is its 1.5 m cube);
//! - a cylinder from the centre of mass to each joint origin the body carries (its parent joint
//!   and its children's), so that the kinematic chain is drawn.
//!
//! Its schema is Foxglove's official `SceneUpdate.json` (foxglove-sdk, MIT), stored verbatim.

use dq::DualQuaternion;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use serde_json::{Value, json};
use smm_dynamics::Model;

use crate::model_file::{Shape, Visual};

/// The official schema, `schemas/jsonschema/SceneUpdate.json` of the foxglove-sdk (MIT; the
/// vendored copy and its licence are in `tests/python/foxglove_schemas/`).
pub(crate) const SCHEMA: &str =
    include_str!("../../tests/python/foxglove_schemas/SceneUpdate.json");

/// The shortest edge drawn \[m\]: a flat plate's or a point mass's box is this thick.
const MIN_EDGE: f64 = 1e-3;

/// A colour per body: the base grey, the others cycling through a palette.
fn color(body: usize) -> Value {
    const PALETTE: [[f64; 3]; 6] = [
        [0.90, 0.45, 0.10],
        [0.20, 0.55, 0.85],
        [0.30, 0.70, 0.30],
        [0.80, 0.25, 0.35],
        [0.60, 0.40, 0.80],
        [0.85, 0.75, 0.20],
    ];
    let [r, g, b] = if body == 0 {
        [0.6, 0.6, 0.65]
    } else {
        PALETTE[(body - 1) % PALETTE.len()]
    };
    json!({"r": r, "g": g, "b": b, "a": 0.8})
}

/// `[r, g, b, a]` as Foxglove's colour.
fn rgba([r, g, b, a]: [f64; 4]) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// The primitives of one visual, added to `entity`'s lists.
fn add_visual(entity: &mut Value, visual: &Visual, fallback: &Value) {
    let (r, t) = (visual.pose.rotation(), visual.pose.translation_reference());
    let at = pose(t, UnitQuaternion::from(r));
    let color = visual.color.map_or_else(|| fallback.clone(), rgba);
    let (list, item) = match &visual.shape {
        Shape::Box([x, y, z]) => (
            "cubes",
            json!({"pose": at, "size": {"x": x, "y": y, "z": z}, "color": color}),
        ),
        Shape::Cylinder { radius, length } => (
            "cylinders",
            json!({"pose": at, "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": length},
                   "bottom_scale": 1.0, "top_scale": 1.0, "color": color}),
        ),
        Shape::Sphere(radius) => {
            let d = 2.0 * radius;
            (
                "spheres",
                json!({"pose": at, "size": {"x": d, "y": d, "z": d}, "color": color}),
            )
        }
        Shape::Mesh { url, scale } => (
            "models",
            json!({"pose": at, "scale": {"x": scale[0], "y": scale[1], "z": scale[2]},
                   "color": color, "override_color": visual.color.is_some(), "url": url,
                   "media_type": "", "data": ""}),
        ),
    };
    if let Some(items) = entity[list].as_array_mut() {
        items.push(item);
    }
}

fn pose(position: Vector3<f64>, orientation: UnitQuaternion<f64>) -> Value {
    let q = orientation.quaternion();
    json!({
        "position": {"x": position.x, "y": position.y, "z": position.z},
        "orientation": {"x": q.i, "y": q.j, "z": q.k, "w": q.w},
    })
}

/// The equivalent-inertia box of a body: its attitude (principal axes) and edges.
pub(crate) fn inertia_box(
    mass: f64,
    inertia: &Matrix3<f64>,
) -> (UnitQuaternion<f64>, Vector3<f64>) {
    let eig = inertia.symmetric_eigen();
    let mut axes = eig.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    let i = eig.eigenvalues;
    let edge = |a: usize, b: usize, c: usize| {
        (6.0 * (i[b] + i[c] - i[a]) / mass)
            .max(0.0)
            .sqrt()
            .max(MIN_EDGE)
    };
    let size = Vector3::new(edge(0, 1, 2), edge(1, 2, 0), edge(2, 0, 1));
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
    (rotation, size)
}

/// The joint origins body `b` carries, in its frame: its parent joint's and its children's.
fn joint_points(model: &Model, b: usize) -> Vec<Vector3<f64>> {
    let mut points = Vec::new();
    if let Some(j) = model.parent_joint(b) {
        // The child body's frame in the joint frame: the joint origin is its inverse's.
        let inverse: DualQuaternion = model.joints()[j].pose_child_joint.conj();
        points.push(inverse.translation_reference());
    }
    for joint in model.joints().iter().filter(|j| j.parent == b) {
        points.push(joint.pose_joint_parent.translation_reference());
    }
    points
}

/// The link cylinders' diameter: a twentieth of the longest joint offset, within 5 mm–5 cm.
fn link_diameter(model: &Model) -> f64 {
    let longest = (0..model.n_bodies())
        .flat_map(|b| joint_points(model, b))
        .map(|p| p.norm())
        .fold(0.0, f64::max);
    (longest / 20.0).clamp(0.005, 0.05)
}

/// The `/scene` message for `model` with `visuals`, each body's entity in its frame `frames[b]`.
pub(crate) fn scene_update(model: &Model, frames: &[String], visuals: &[Visual]) -> Value {
    let zero = json!({"sec": 0, "nsec": 0});
    let diameter = link_diameter(model);
    let entities: Vec<Value> = model
        .bodies()
        .iter()
        .enumerate()
        .map(|(b, body)| {
            let (attitude, size) = inertia_box(body.mass, &body.inertia);
            let cube = json!({
                "pose": pose(Vector3::zeros(), attitude),
                "size": {"x": size.x, "y": size.y, "z": size.z},
                "color": color(b),
            });
            let cylinders: Vec<Value> = joint_points(model, b)
                .into_iter()
                .filter(|p| p.norm() > 1e-9)
                .map(|p| {
                    let along =
                        UnitQuaternion::rotation_between(&Vector3::z(), &p).unwrap_or_else(|| {
                            UnitQuaternion::from_axis_angle(
                                &Vector3::x_axis(),
                                core::f64::consts::PI,
                            )
                        });
                    json!({
                        "pose": pose(p / 2.0, along),
                        "size": {"x": diameter, "y": diameter, "z": p.norm()},
                        "bottom_scale": 1.0,
                        "top_scale": 1.0,
                        "color": color(b),
                    })
                })
                .collect();
            let mut entity = json!({
                "timestamp": zero,
                "frame_id": frames[b],
                "id": body.name,
                "lifetime": zero,
                "frame_locked": true,
                "metadata": [{"key": "mass_kg", "value": body.mass.to_string()}],
                "arrows": [],
                "cubes": [],
                "spheres": [],
                "cylinders": [],
                "lines": [],
                "triangles": [],
                "texts": [],
                "models": [],
            });
            let own: Vec<&Visual> = visuals.iter().filter(|v| v.body == b).collect();
            if own.is_empty() {
                entity["cubes"] = json!([cube]);
                entity["cylinders"] = Value::Array(cylinders);
            }
            for v in own {
                add_visual(&mut entity, v, &color(b));
            }
            entity
        })
        .collect();
    json!({"deletions": [], "entities": entities})
}
