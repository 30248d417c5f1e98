//! `[[mount]]` of a model file: a URDF's root link fixed to a body of the file, at a pose in
//! that body's frame, its names prefixed (`docs/models.md`, "Mounting URDFs").
//!
//! The root link (with the links fixed to it) is merged into the host body: masses add, the
//! host's frame moves to the lumped centre of mass `c'` and keeps its axes, and every offset
//! that refers to the host's frame is moved by `c'` so that the geometry is unchanged. The
//! URDF's other bodies and joints join the model, its first joints now leaving the host.

use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use smm_dynamics::{Body, JointSpec};
use toml::Spanned;

use super::annotations::{JointLimits, Mimic};
use super::build::unit_quaternion;
use super::error::{ModelFileError, Source};
use super::schema::MountToml;
use super::urdf::{PackagePath, Placed, lock, tree, xml};

/// What the mounts add beside bodies and joints.
#[derive(Default)]
pub(super) struct Mounted {
    /// Frames: name, body name, pose in that body's frame.
    pub frames: Vec<(String, String, Isometry3<f64>)>,
    /// Limits of the mounted joints, by joint name.
    pub limits: Vec<(String, JointLimits)>,
    pub mimics: Vec<Mimic>,
    pub warnings: Vec<String>,
    /// Visuals: body name, pose in that body's frame, shape, colour.
    pub visuals: Vec<Placed<String>>,
}

/// A joint's fixed pose `q_{i/o_k}(0)` as an isometry of the parent's frame.
fn joint_pose(spec: &JointSpec) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(spec.r_joint_parent),
        UnitQuaternion::from(spec.q_joint_parent),
    )
}

/// Mounts every `[[mount]]` of the file, in order, onto `bodies` and `specs`; URDF paths are
/// relative to `dir`.
pub(super) fn mount_all(
    mounts: &[Spanned<MountToml>],
    bodies: &mut Vec<Body>,
    specs: &mut Vec<JointSpec>,
    src: Source<'_>,
    dir: &Path,
) -> Result<Mounted, ModelFileError> {
    let mut out = Mounted::default();
    for m in mounts {
        mount(m, bodies, specs, &mut out, src, dir)?;
    }
    Ok(out)
}

fn mount(
    m: &Spanned<MountToml>,
    bodies: &mut Vec<Body>,
    specs: &mut Vec<JointSpec>,
    out: &mut Mounted,
    src: Source<'_>,
    dir: &Path,
) -> Result<(), ModelFileError> {
    let t = m.get_ref();
    let file = t.urdf.get_ref();
    let host_name = t.body.get_ref();
    let prefix = t.prefix.as_ref().map_or("", |p| p.get_ref().as_str());
    let Some(host) = bodies.iter().position(|b| &b.name == host_name) else {
        let names: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
        return Err(src.format(
            &t.body.span(),
            format!(
                "mount of `{file}`: no body `{host_name}` to mount it on (bodies: {})",
                names.join(", ")
            ),
        ));
    };
    let rotation = match &t.q_root_body {
        None => UnitQuaternion::identity(),
        Some(q) => UnitQuaternion::from(unit_quaternion(
            q,
            &format!("mount of `{file}`: `q_root_body`"),
            src,
        )?),
    };
    let r = t.r_root_body.as_ref().map_or([0.0; 3], |r| *r.get_ref());
    if !r.iter().all(|x| x.is_finite()) {
        let span = t.r_root_body.as_ref().map_or(m.span(), Spanned::span);
        return Err(src.format(
            &span,
            format!("mount of `{file}`: `r_root_body` is not finite"),
        ));
    }
    let path = dir.join(file);
    let tried = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        src.format(
            &t.urdf.span(),
            format!("mount: cannot read the URDF `{file}` (tried {tried}): {e}"),
        )
    })?;
    let mut robot = xml::read(&text, &tried)?;
    if let Some(locks) = &t.lock {
        for (joint, &value) in locks.get_ref() {
            lock::lock(&mut robot, joint, value).map_err(|e| {
                src.format(&locks.span(), format!("mount of `{file}`: `lock`: {e}"))
            })?;
        }
    }
    if robot.links.is_empty() {
        return Err(src.format(&t.urdf.span(), format!("mount: `{file}` has no <link>")));
    }
    let couple_mimics = match t.mimic.as_ref().map(|m| (m.get_ref().as_str(), m.span())) {
        None | Some(("independent", _)) => false,
        Some(("coupled", _)) => true,
        Some((other, span)) => {
            return Err(src.format(
                &span,
                format!(
                    "mount of `{file}`: `mimic = \"{other}\"`: the choices are \"independent\" \
                     (the default: each mimic joint a joint of its own) and \"coupled\" (the \
                     dynamics enforce every <mimic>)"
                ),
            ));
        }
    };
    let parts = tree::parts(&robot, true, couple_mimics)?;
    let urdf_dir = path.parent().unwrap_or(Path::new(""));
    if let Some(w) = super::urdf::missing_meshes(&robot, urdf_dir, &PackagePath::from_env()) {
        out.warnings.push(w);
    }

    let name = |n: &str| format!("{prefix}{n}");
    for b in &parts.bodies[1..] {
        let new = name(&b.name);
        if bodies.iter().any(|o| o.name == new) {
            return Err(src.format(
                &m.span(),
                format!(
                    "mount of `{file}`: its link `{}` becomes body `{new}`, which the model \
                     already has (give this mount another `prefix`)",
                    b.name
                ),
            ));
        }
    }
    // The root body's frame in the host's (still at the host's own CoM).
    let root_link = Isometry3::from_parts(Translation3::from(Vector3::from(r)), rotation);
    let root_body = root_link * Translation3::from(parts.root_com);
    let root = &parts.bodies[0];
    let shift = merge(&mut bodies[host], root, &root_body);
    let host_name = host_name.clone();
    // Offsets that refer to the host's frame follow its CoM.
    for spec in specs.iter_mut() {
        if spec.parent == host_name {
            spec.r_joint_parent -= shift;
        }
        if spec.child == host_name {
            spec.r_child_joint += shift; // the host's axes: the merge does not turn them
        }
    }
    for (_, body, pose) in out.frames.iter_mut() {
        if *body == host_name {
            *pose = Translation3::from(-shift) * *pose;
        }
    }
    for (body, pose, _, _) in out.visuals.iter_mut() {
        if *body == host_name {
            *pose = Translation3::from(-shift) * *pose;
        }
    }
    let to_host = Translation3::from(-shift) * root_body;
    for b in &parts.bodies[1..] {
        bodies.push(Body {
            name: name(&b.name),
            ..b.clone()
        });
    }
    for (spec, limits) in parts.joints.iter().zip(&parts.limits) {
        let mut spec = spec.clone();
        if spec.parent == root.name {
            let pose = to_host * joint_pose(&spec);
            spec.q_joint_parent = pose.rotation.into();
            spec.r_joint_parent = pose.translation.vector;
            spec.parent = host_name.clone();
        } else {
            spec.parent = name(&spec.parent);
        }
        spec.child = name(&spec.child);
        spec.name = name(&spec.name);
        out.limits.push((spec.name.clone(), *limits));
        specs.push(spec);
    }
    for (frame, body, pose) in &parts.frames {
        let (body, pose) = if *body == root.name {
            (host_name.clone(), to_host * *pose)
        } else {
            (name(body), *pose)
        };
        out.frames.push((name(frame), body, pose));
    }
    let frames = &out.frames;
    let frame_of = |link: &str| {
        let named = name(link);
        let (_, body, pose) = frames.iter().find(|(f, _, _)| *f == named)?;
        Some((body.clone(), *pose))
    };
    let visuals = super::urdf::link_visuals(&robot, frame_of, urdf_dir, &PackagePath::from_env());
    out.visuals.extend(visuals);
    for mimic in &parts.mimics {
        out.mimics.push(Mimic {
            joint: name(&mimic.joint),
            leader: name(&mimic.leader),
            ..mimic.clone()
        });
    }
    out.warnings.extend(parts.warnings);
    Ok(())
}

/// Merges `part` (its frame at `pose` in the host's frame) into `host`: masses added, the
/// inertia about the new centre of mass (parallel-axis theorem, host axes). Returns that centre
/// in the host's old frame.
fn merge(host: &mut Body, part: &Body, pose: &Isometry3<f64>) -> Vector3<f64> {
    let mass = host.mass + part.mass;
    let p = pose.translation.vector;
    let c = p * (part.mass / mass);
    let rot = pose.rotation.to_rotation_matrix();
    let steiner =
        |m: f64, d: Vector3<f64>| m * (d.norm_squared() * Matrix3::identity() - d * d.transpose());
    let turned = rot.matrix() * part.inertia * rot.matrix().transpose();
    let inertia = host.inertia + steiner(host.mass, -c) + turned + steiner(part.mass, p - c);
    host.mass = mass;
    host.inertia = (inertia + inertia.transpose()) * 0.5;
    c
}
