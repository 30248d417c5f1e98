//! From the parsed file to a validated [`Model`]: inertias in body or CAD axes ((5.2)–(5.3)),
//! offsets in body axes or measured in the inertial frame at a reference configuration ((5.5)).

use core::ops::Range;
use std::path::Path;

use dq::Quaternion;
use nalgebra::{DVector, Matrix3, Vector3};
use smm_dynamics::cad::{InertialOffsets, body_frame_offsets, inertia_from_cad};
use smm_dynamics::{
    Body, CouplingSpec, JointSpec, JointType, MAX_LENGTH, Model, ModelBuilder, UNIT_TOLERANCE,
};
use toml::Spanned;

use super::error::{ModelFileError, Source};
use super::locate::locate;
use super::mount::{Mounted, mount_all};
use super::schema::{
    BodyToml, Coordinates, FileToml, JointToml, Matrix, Quat, ReferenceToml, Vector,
};

/// The model of `file` and, if it has a `[reference]` section, its reference configuration
/// in model joint order (SI); with `[[mount]]`s, what the mounted URDFs bring (URDF paths
/// relative to `dir`).
pub(super) fn build(
    file: &FileToml,
    src: Source<'_>,
    dir: &Path,
) -> Result<(Model, Option<DVector<f64>>, Mounted), ModelFileError> {
    let mut bodies = file
        .body
        .iter()
        .map(|b| body(b, src))
        .collect::<Result<Vec<_>, _>>()?;
    match &file.reference {
        None => {
            let (model, mounted) = body_axes(file, &mut bodies, src, dir)?;
            Ok((model, None, mounted))
        }
        Some(reference) => {
            if let Some(m) = file.mount.first() {
                return Err(src.format(
                    &m.span(),
                    "[[mount]] needs offsets in body axes; this file has a [reference] \
                     section (inertial offsets)"
                        .to_owned(),
                ));
            }
            let (model, gamma0) = inertial(file, reference.get_ref(), &bodies, src)?;
            Ok((model, Some(gamma0), Mounted::default()))
        }
    }
}

/// A file without `[reference]`: every joint gives `r_joint_parent` = `r^{o_k}_{i/o_k}` and
/// `r_child_joint` = `r^{o_{i+1}}_{o_{i+1}/i}` in body axes (2.40), and no reference
/// coordinate; then the `[[mount]]`s ([`mount_all`]).
fn body_axes(
    file: &FileToml,
    bodies: &mut Vec<Body>,
    src: Source<'_>,
    dir: &Path,
) -> Result<(Model, Mounted), ModelFileError> {
    let mut specs = Vec::with_capacity(file.joint.len());
    for j in &file.joint {
        let t = j.get_ref();
        let other_form = first_given([
            ("r_joint_parent_inertial", span(&t.r_joint_parent_inertial)),
            ("r_child_joint_inertial", span(&t.r_child_joint_inertial)),
            ("reference", span(&t.reference)),
            ("reference_deg", span(&t.reference_deg)),
        ]);
        if let Some((key, at)) = other_form {
            return Err(src.format(
                &at,
                format!(
                    "joint `{}`: `{key}` belongs to a file with a [reference] section; this \
                     file has none, so its offsets are `r_joint_parent` and `r_child_joint` \
                     in body axes",
                    t.name.get_ref()
                ),
            ));
        }
        let r_joint_parent = required(j, &t.r_joint_parent, "r_joint_parent", src)?;
        let r_child_joint = required(j, &t.r_child_joint, "r_child_joint", src)?;
        specs.push(spec(t, vector(r_joint_parent), vector(r_child_joint)));
    }
    let mounted = mount_all(&file.mount, bodies, &mut specs, src, dir)?;
    let couplings: Vec<CouplingSpec> = mounted
        .mimics
        .iter()
        .filter(|m| m.coupled)
        .map(|m| CouplingSpec {
            follower: m.joint.clone(),
            leader: m.leader.clone(),
            multiplier: m.multiplier,
            offset: m.offset,
        })
        .collect();
    Ok((validate(bodies, &specs, &couplings, file, src)?, mounted))
}

/// A file with `[reference]`: every joint gives `r_joint_parent_inertial` = `r^I_{i/o_k}`
/// and `r_child_joint_inertial` = `r^I_{o_{i+1}/i}` measured at the reference configuration
/// (Table 5.8) and its coordinate there (Table 5.5). A first model with zero offsets gives
/// the body attitudes at that configuration; (5.5) ([`body_frame_offsets`]) turns the
/// vectors into body axes; the second model has those offsets. Returns it and `Γ_0`.
fn inertial(
    file: &FileToml,
    reference: &ReferenceToml,
    bodies: &[Body],
    src: Source<'_>,
) -> Result<(Model, DVector<f64>), ModelFileError> {
    let q_base = match &reference.q_base {
        Some(q) => unit_quaternion(q, "[reference]: `q_base`", src)?,
        None => Quaternion::IDENTITY,
    };
    let mut specs = Vec::with_capacity(file.joint.len());
    let mut measured = Vec::with_capacity(file.joint.len());
    let mut coordinates = Vec::with_capacity(file.joint.len());
    for j in &file.joint {
        let t = j.get_ref();
        let other_form = first_given([
            ("r_joint_parent", span(&t.r_joint_parent)),
            ("r_child_joint", span(&t.r_child_joint)),
        ]);
        if let Some((key, at)) = other_form {
            return Err(src.format(
                &at,
                format!(
                    "joint `{}`: `{key}` is in body axes, but this file has a [reference] \
                     section, so every joint gives `{key}_inertial`, measured in the \
                     inertial frame at the reference configuration",
                    t.name.get_ref()
                ),
            ));
        }
        let joint_from_parent = required(
            j,
            &t.r_joint_parent_inertial,
            "r_joint_parent_inertial",
            src,
        )?;
        let child_from_joint =
            required(j, &t.r_child_joint_inertial, "r_child_joint_inertial", src)?;
        measured.push(InertialOffsets {
            joint_from_parent: vector(joint_from_parent),
            child_from_joint: vector(child_from_joint),
        });
        coordinates.push(reference_coordinates(j, src)?);
        specs.push(spec(t, Vector3::zeros(), Vector3::zeros()));
    }
    let oriented = validate(bodies, &specs, &[], file, src)?;
    // The model orders joints depth-first; `file_index[j]` is model joint j's place in the file.
    let file_index: Vec<usize> = oriented
        .joints()
        .iter()
        .filter_map(|joint| specs.iter().position(|s| s.name == joint.name))
        .collect();
    let gamma0: Vec<f64> = file_index
        .iter()
        .flat_map(|&k| coordinates[k].iter().copied())
        .collect();
    let measured: Vec<InertialOffsets> = file_index.iter().map(|&k| measured[k]).collect();
    let offsets = body_frame_offsets(&oriented, &gamma0, &q_base, &measured);
    for (&k, (r_joint_parent, r_child_joint)) in file_index.iter().zip(offsets) {
        specs[k].r_joint_parent = r_joint_parent;
        specs[k].r_child_joint = r_child_joint;
    }
    let model = validate(bodies, &specs, &[], file, src)?;
    Ok((model, DVector::from_vec(gamma0)))
}

/// Runs [`ModelBuilder::build`] on the bodies, joints and couplings, locating its error in the
/// file.
fn validate(
    bodies: &[Body],
    specs: &[JointSpec],
    couplings: &[CouplingSpec],
    file: &FileToml,
    src: Source<'_>,
) -> Result<Model, ModelFileError> {
    let mut builder = ModelBuilder::new();
    for b in bodies {
        builder.body(b.clone());
    }
    for s in specs {
        builder.joint(s.clone());
    }
    for c in couplings {
        builder.couple(c.clone());
    }
    builder.build().map_err(|error| ModelFileError::Model {
        at: src.at(&locate(&error, file)),
        error,
    })
}

/// A body of Table 5.1 / Tables 5.6–5.7: the inertia is `inertia` (body axes) or
/// `inertia_cad` turned into body axes by (5.2)–(5.3) as printed, `Aᵀ Ī_CAD A` with `A` from
/// `q_body_cad` = `q_{o/CAD}` of Table 5.4 ([`inertia_from_cad`]).
fn body(b: &Spanned<BodyToml>, src: Source<'_>) -> Result<Body, ModelFileError> {
    let t = b.get_ref();
    let name = t.name.get_ref();
    let inertia = match (&t.inertia, &t.inertia_cad, &t.q_body_cad) {
        (Some(inertia), None, None) => matrix(inertia.get_ref()),
        (None, Some(cad), Some(q)) => {
            let q = unit_quaternion(q, &format!("body `{name}`: `q_body_cad`"), src)?;
            inertia_from_cad(&matrix(cad.get_ref()), &q)
        }
        (Some(_), Some(cad), _) => {
            return Err(src.format(&cad.span(), format!(
                "body `{name}`: give `inertia` (body axes) or `inertia_cad` (CAD axes), not both"
            )));
        }
        (Some(_), None, Some(q)) => {
            return Err(src.format(&q.span(), format!(
                "body `{name}`: `q_body_cad` turns `inertia_cad`; with `inertia` (body axes) it has no use"
            )));
        }
        (None, Some(cad), None) => {
            return Err(src.format(&cad.span(), format!(
                "body `{name}`: `inertia_cad` needs `q_body_cad`, the body frame's attitude in CAD axes (Table 5.4)"
            )));
        }
        (None, None, _) => {
            return Err(src.format(&b.span(), format!(
                "body `{name}`: no inertia: give `inertia` (body axes) or `inertia_cad` with `q_body_cad`"
            )));
        }
    };
    Ok(Body {
        name: name.clone(),
        mass: *t.mass.get_ref(),
        inertia,
    })
}

/// The joint with the given offsets, `q_{o_{i+1}/i}` defaulting to 1 (Table 5.2).
fn spec(t: &JointToml, r_joint_parent: Vector3<f64>, r_child_joint: Vector3<f64>) -> JointSpec {
    JointSpec {
        name: t.name.get_ref().clone(),
        kind: t.kind.0,
        parent: t.parent.get_ref().clone(),
        child: t.child.get_ref().clone(),
        q_joint_parent: quaternion(t.q_joint_parent.get_ref()),
        r_joint_parent,
        q_child_joint: t
            .q_child_joint
            .as_ref()
            .map_or(Quaternion::IDENTITY, |q| quaternion(q.get_ref())),
        r_child_joint,
    }
}

/// The joint's coordinates `Γ_{J_i}` at the reference configuration (Table 5.5), in SI: from
/// `reference` (rad, m) or, for R and S joints, `reference_deg`.
fn reference_coordinates(
    j: &Spanned<JointToml>,
    src: Source<'_>,
) -> Result<Vec<f64>, ModelFileError> {
    let t = j.get_ref();
    let (name, kind) = (t.name.get_ref(), t.kind.0);
    let (given, degrees) =
        match (&t.reference, &t.reference_deg) {
            (Some(r), None) => (r, false),
            (None, Some(r)) => (r, true),
            (Some(_), Some(r)) => {
                return Err(src.format(
                    &r.span(),
                    format!("joint `{name}`: give `reference` (SI) or `reference_deg`, not both"),
                ));
            }
            (None, None) => {
                return Err(src.format(&j.span(), format!(
                "joint `{name}`: the file has a [reference] section, so the joint needs its \
                 coordinate there: `reference` (SI) or, for R and S joints, `reference_deg`"
            )));
            }
        };
    let Coordinates(values) = given.get_ref();
    let at = given.span();
    if degrees && !matches!(kind, JointType::Revolute | JointType::Spherical) {
        return Err(src.format(
            &at,
            format!(
                "joint `{name}`: `reference_deg` is for R and S joints; a {kind} joint gives \
             `reference` in SI units (m, or [rad, m] for C)"
            ),
        ));
    }
    if values.len() != kind.dof() {
        return Err(src.format(
            &at,
            format!(
                "joint `{name}`: the reference gives {} value(s), but {kind} joints have {} \
                 coordinate(s) (Table 2.6)",
                values.len(),
                kind.dof()
            ),
        ));
    }
    if !values.iter().all(|v| v.is_finite()) {
        return Err(src.format(
            &at,
            format!("joint `{name}`: the reference coordinate has a non-finite entry"),
        ));
    }
    if let Some(v) = values.iter().find(|v| v.abs() > MAX_LENGTH) {
        return Err(src.format(
            &at,
            format!(
                "joint `{name}`: the reference coordinate {v:e} exceeds the bound of \
                 {MAX_LENGTH:e} (m, rad or °, as written)"
            ),
        ));
    }
    let to_si = |v: &f64| if degrees { v.to_radians() } else { *v };
    Ok(values.iter().map(to_si).collect())
}

/// The value of a key the joint's offset form needs, or an error at the joint's table.
fn required<'a>(
    j: &Spanned<JointToml>,
    value: &'a Option<Spanned<Vector>>,
    key: &str,
    src: Source<'_>,
) -> Result<&'a Vector, ModelFileError> {
    value.as_ref().map(Spanned::get_ref).ok_or_else(|| {
        src.format(
            &j.span(),
            format!(
                "joint `{}`: missing `{key}` [m]",
                j.get_ref().name.get_ref()
            ),
        )
    })
}

/// A quaternion the file layer uses itself (not handed to the builder), checked to be a unit
/// one to [`UNIT_TOLERANCE`], as the builder checks its own.
pub(super) fn unit_quaternion(
    q: &Spanned<Quat>,
    what: &str,
    src: Source<'_>,
) -> Result<Quaternion, ModelFileError> {
    let value = quaternion(q.get_ref());
    let norm = value.norm();
    if (norm - 1.0).abs() <= UNIT_TOLERANCE {
        Ok(value)
    } else {
        Err(src.format(
            &q.span(),
            format!("{what} is not a unit quaternion (norm {norm})"),
        ))
    }
}

/// The first key of `keys` that the file gives, with its span.
fn first_given<const N: usize>(
    keys: [(&'static str, Option<Range<usize>>); N],
) -> Option<(&'static str, Range<usize>)> {
    keys.into_iter()
        .find_map(|(key, given)| given.map(|at| (key, at)))
}

fn span<T>(value: &Option<Spanned<T>>) -> Option<Range<usize>> {
    value.as_ref().map(Spanned::span)
}

fn quaternion(q: &Quat) -> Quaternion {
    Quaternion::new(q[0], q[1], q[2], q[3])
}

fn vector(v: &Vector) -> Vector3<f64> {
    Vector3::from(*v)
}

fn matrix(m: &Matrix) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| m[r][c])
}
