//! `smm export`: any model as a URDF whose root link is the free-floating base (load it with a
//! free-flyer root joint, as Pinocchio's `buildModelFromUrdf(path, JointModelFreeFlyer())`
//! does), so that other tools can open our models; [`super::urdf`] reads it back as the same
//! model (`tests/export.rs`).
//!
//! Each body's link frame is its parent joint's frame (the base's: its body frame), so each
//! `<inertial>` origin is the body's pose in that joint frame, `q_{o_{i+1}/i}`, and each joint
//! origin the parent body's pose in its link frame composed with `q_{i/o_k}(0)`; every axis is
//! Z. R joints are `revolute` (`continuous` without position limits), P joints `prismatic`.
//! S, C and U joints, which URDF lacks, are chains of single-axis joints through massless links
//! (the importer merges such chains back): S as revolute joints about z, y, x (the 3-2-1
//! angles ψ, θ, φ), C as prismatic then revolute along and about z, U as prismatic joints along
//! x, y, z. Named frames that are not a body's link frame become massless links on fixed joints.
//! Each body's visuals (`ModelFile::visuals`: boxes, cylinders, spheres, meshes by their URL,
//! colours) are `<visual>`s of its link, so the round trip keeps them. Mimic joints
//! (`ModelFile::mimics`) keep their `<mimic>`; read back alone, as any URDF, they are independent
//! joints again — a `[[mount]]` with `mimic = "coupled"` couples them.

use core::fmt::Write;

use dq::DualQuaternion;
use nalgebra::{Isometry3, Matrix3};
use smm_dynamics::{JointType, MAX_LENGTH};

use super::{ModelFile, Shape, Visual};

/// `name` with XML's special characters escaped, for an attribute value.
fn escape(name: &str) -> String {
    name.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `<origin xyz=".." rpy=".."/>` of a pose (`rpy` the fixed-axis roll, pitch, yaw).
fn origin(pose: &Isometry3<f64>) -> String {
    let t = pose.translation.vector;
    let (r, p, y) = pose.rotation.euler_angles();
    format!(
        "<origin xyz=\"{} {} {}\" rpy=\"{r} {p} {y}\"/>",
        t.x, t.y, t.z
    )
}

fn iso(pose: &DualQuaternion) -> Isometry3<f64> {
    (*pose).into()
}

/// The URDF text of `file` (see the module's documentation).
pub fn to_urdf(file: &ModelFile) -> String {
    let model = &file.model;
    let mut out = String::new();
    let name = escape(&file.name);
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        out,
        "<!-- `{name}`, written by `smm export`. The root link `{}` is the free-floating base: \
         load it with a free-flyer root joint. -->",
        escape(&model.bodies()[0].name)
    );
    let _ = writeln!(out, "<robot name=\"{name}\">");
    // The body frame in its link frame: identity for the base, q_{o/i} for the others.
    let in_link = |b: usize| match model.parent_joint(b) {
        None => Isometry3::identity(),
        Some(j) => iso(&model.joints()[j].pose_child_joint),
    };
    for (b, body) in model.bodies().iter().enumerate() {
        let inertial = (body.mass, &body.inertia, &in_link(b));
        let visuals: Vec<_> = file.visuals.iter().filter(|v| v.body == b).collect();
        link(&mut out, &body.name, Some((inertial, &visuals)));
    }
    for (j, joint) in model.joints().iter().enumerate() {
        let parent = &model.bodies()[joint.parent].name;
        let child = &model.bodies()[joint.child].name;
        let placement = in_link(joint.parent) * iso(&joint.pose_joint_parent);
        let limits = file.joint_limits.get(j).copied().unwrap_or_default();
        let single = |out: &mut String,
                      kind: &str,
                      name: &str,
                      from: &str,
                      to: &str,
                      pose: &Isometry3<f64>,
                      axis: &str| {
            let _ = writeln!(out, "  <joint name=\"{}\" type=\"{kind}\">", escape(name));
            let _ = writeln!(out, "    <parent link=\"{}\"/>", escape(from));
            let _ = writeln!(out, "    <child link=\"{}\"/>", escape(to));
            let _ = writeln!(out, "    {}", origin(pose));
            let _ = writeln!(out, "    <axis xyz=\"{axis}\"/>");
            if let Some(m) = file.mimics.iter().find(|m| m.joint == name) {
                let _ = writeln!(
                    out,
                    "    <mimic joint=\"{}\" multiplier=\"{}\" offset=\"{}\"/>",
                    escape(&m.leader),
                    m.multiplier,
                    m.offset
                );
            }
        };
        let limit_line = |out: &mut String, positions: Option<(f64, f64)>| {
            let mut attrs = String::new();
            if let Some((lo, hi)) = positions {
                let _ = write!(attrs, " lower=\"{lo}\" upper=\"{hi}\"");
            }
            // URDF requires effort and velocity; 0 where the model has none is "unknown".
            let _ = write!(
                attrs,
                " effort=\"{}\" velocity=\"{}\"",
                limits.effort.unwrap_or(0.0),
                limits.velocity.unwrap_or(0.0)
            );
            let _ = writeln!(out, "    <limit{attrs}/>");
            let _ = writeln!(out, "  </joint>");
        };
        let positions = limits.lower.zip(limits.upper);
        let name = &joint.name;
        let here = Isometry3::identity();
        match joint.kind {
            JointType::Revolute => {
                let kind = if positions.is_some() {
                    "revolute"
                } else {
                    "continuous"
                };
                single(&mut out, kind, name, parent, child, &placement, "0 0 1");
                limit_line(&mut out, positions);
            }
            JointType::Prismatic => {
                single(
                    &mut out,
                    "prismatic",
                    name,
                    parent,
                    child,
                    &placement,
                    "0 0 1",
                );
                limit_line(
                    &mut out,
                    Some(positions.unwrap_or((-MAX_LENGTH, MAX_LENGTH))),
                );
            }
            JointType::Spherical => {
                let (m1, m2) = (format!("{name}__z"), format!("{name}__y"));
                link(&mut out, &m1, None);
                link(&mut out, &m2, None);
                single(
                    &mut out,
                    "continuous",
                    name,
                    parent,
                    &m1,
                    &placement,
                    "0 0 1",
                );
                limit_line(&mut out, None);
                single(
                    &mut out,
                    "continuous",
                    &format!("{name}__y"),
                    &m1,
                    &m2,
                    &here,
                    "0 1 0",
                );
                limit_line(&mut out, None);
                single(
                    &mut out,
                    "continuous",
                    &format!("{name}__x"),
                    &m2,
                    child,
                    &here,
                    "1 0 0",
                );
                limit_line(&mut out, None);
            }
            JointType::Cylindrical => {
                let m = format!("{name}__z");
                link(&mut out, &m, None);
                single(&mut out, "prismatic", name, parent, &m, &placement, "0 0 1");
                limit_line(&mut out, Some((-MAX_LENGTH, MAX_LENGTH)));
                single(&mut out, "continuous", &m, &m, child, &here, "0 0 1");
                limit_line(&mut out, None);
            }
            JointType::Cartesian => {
                let (m1, m2) = (format!("{name}__y"), format!("{name}__z"));
                link(&mut out, &m1, None);
                link(&mut out, &m2, None);
                let range = Some((-MAX_LENGTH, MAX_LENGTH));
                single(
                    &mut out,
                    "prismatic",
                    name,
                    parent,
                    &m1,
                    &placement,
                    "1 0 0",
                );
                limit_line(&mut out, range);
                single(&mut out, "prismatic", &m1, &m1, &m2, &here, "0 1 0");
                limit_line(&mut out, range);
                single(&mut out, "prismatic", &m2, &m2, child, &here, "0 0 1");
                limit_line(&mut out, range);
            }
        }
    }
    for frame in &file.frames {
        let body = &model.bodies()[frame.body].name;
        let pose = in_link(frame.body) * iso(&frame.pose);
        if frame.name == *body && pose.translation.vector.norm() == 0.0 {
            continue; // the body's own link frame
        }
        if model.body_index(&frame.name).is_some() {
            continue; // a URDF link's frame on a body of the same name: its link frame
        }
        link(&mut out, &frame.name, None);
        let _ = writeln!(
            out,
            "  <joint name=\"{}__frame\" type=\"fixed\">\n    <parent link=\"{}\"/>\n    <child \
             link=\"{}\"/>\n    {}\n  </joint>",
            escape(&frame.name),
            escape(body),
            escape(&frame.name),
            origin(&pose)
        );
    }
    let _ = writeln!(out, "</robot>");
    out
}

/// A body's link: its `<inertial>` (mass, inertia in body axes, body pose in the link frame)
/// and its visuals (each `q_{v/o_b}` on the body, in the link frame by the body's pose there).
type BodyLink<'a> = (
    (f64, &'a Matrix3<f64>, &'a Isometry3<f64>),
    &'a [&'a Visual],
);

/// A `<link>`: a body's ([`BodyLink`]), or massless.
fn link(out: &mut String, name: &str, body: Option<BodyLink<'_>>) {
    let name = escape(name);
    let Some(((mass, i, pose), visuals)) = body else {
        let _ = writeln!(out, "  <link name=\"{name}\"/>");
        return;
    };
    let _ = writeln!(out, "  <link name=\"{name}\">");
    let _ = writeln!(out, "    <inertial>");
    let _ = writeln!(out, "      {}", origin(pose));
    let _ = writeln!(out, "      <mass value=\"{mass}\"/>");
    let _ = writeln!(
        out,
        "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)]
    );
    let _ = writeln!(out, "    </inertial>");
    for (k, v) in visuals.iter().enumerate() {
        let material = format!("{name}__visual{k}");
        visual(out, &material, &(pose * iso(&v.pose)), &v.shape, v.color);
    }
    let _ = writeln!(out, "  </link>");
}

/// A `<visual>` at `pose` in the link frame: its `<geometry>` and, with a colour, an inline
/// `<material>` called `material` (escaped).
fn visual(
    out: &mut String,
    material: &str,
    pose: &Isometry3<f64>,
    shape: &Shape,
    color: Option<[f64; 4]>,
) {
    let geometry = match shape {
        Shape::Box([x, y, z]) => format!("<box size=\"{x} {y} {z}\"/>"),
        Shape::Cylinder { radius, length } => {
            format!("<cylinder radius=\"{radius}\" length=\"{length}\"/>")
        }
        Shape::Sphere(radius) => format!("<sphere radius=\"{radius}\"/>"),
        Shape::Mesh {
            url,
            scale: [x, y, z],
        } => format!("<mesh filename=\"{}\" scale=\"{x} {y} {z}\"/>", escape(url)),
    };
    let _ = writeln!(out, "    <visual>");
    let _ = writeln!(out, "      {}", origin(pose));
    let _ = writeln!(out, "      <geometry>{geometry}</geometry>");
    if let Some([r, g, b, a]) = color {
        let _ = writeln!(
            out,
            "      <material name=\"{material}\"><color rgba=\"{r} {g} {b} {a}\"/></material>"
        );
    }
    let _ = writeln!(out, "    </visual>");
}
