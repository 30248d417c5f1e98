//! `[[visual]]` of a model file: the shapes a log's `/scene` draws on a body, as a URDF's
//! `<visual>` (`docs/models.md`).

use dq::{DualQuaternion, Quaternion};
use nalgebra::Vector3;
use smm_dynamics::Model;
use toml::Spanned;

use super::annotations::{Shape, Visual};
use super::build::unit_quaternion;
use super::error::{ModelFileError, Source};
use super::schema::VisualToml;

/// The visuals of the file's `[[visual]]` tables on `model`'s bodies, refused at the key that
/// is wrong: an unknown body or shape, a missing or non-positive dimension, a key of another
/// shape, a quaternion that is not unit, a colour outside 0..1.
pub(super) fn visuals(
    tables: &[Spanned<VisualToml>],
    model: &Model,
    src: Source<'_>,
) -> Result<Vec<Visual>, ModelFileError> {
    tables.iter().map(|v| visual(v, model, src)).collect()
}

fn visual(
    v: &Spanned<VisualToml>,
    model: &Model,
    src: Source<'_>,
) -> Result<Visual, ModelFileError> {
    let t = v.get_ref();
    let name = t.body.get_ref();
    let body = model
        .body_index(name)
        .ok_or_else(|| src.format(&t.body.span(), format!("visual: no body `{name}`")))?;
    let what = |key: &str| format!("visual on `{name}`: `{key}`");
    let positive = |value: &Option<Spanned<f64>>, key: &str| -> Result<f64, ModelFileError> {
        let value = value
            .as_ref()
            .ok_or_else(|| src.format(&v.span(), format!("{} is missing", what(key))))?;
        let x = *value.get_ref();
        if !(x.is_finite() && x > 0.0) {
            return Err(src.format(
                &value.span(),
                format!("{} must be positive, got {x}", what(key)),
            ));
        }
        Ok(x)
    };
    let kind = t.shape.get_ref().as_str();
    let allowed: &[&str] = match kind {
        "box" => &["size"],
        "cylinder" => &["radius", "length"],
        "sphere" => &["radius"],
        "mesh" => &["file"],
        other => {
            return Err(src.format(
                &t.shape.span(),
                format!(
                    "visual on `{name}`: unknown shape `{other}`: box, cylinder, sphere or mesh"
                ),
            ));
        }
    };
    let given = [
        ("size", t.size.as_ref().map(Spanned::span)),
        ("radius", t.radius.as_ref().map(Spanned::span)),
        ("length", t.length.as_ref().map(Spanned::span)),
        ("file", t.file.as_ref().map(Spanned::span)),
    ];
    if let Some((key, Some(at))) = given
        .iter()
        .find(|(k, at)| at.is_some() && !allowed.contains(k))
    {
        return Err(src.format(at, format!("{} is not a key of a {kind}", what(key))));
    }
    let shape = match kind {
        "box" => {
            let size = t
                .size
                .as_ref()
                .ok_or_else(|| src.format(&v.span(), format!("{} is missing", what("size"))))?;
            if !size.get_ref().iter().all(|x| x.is_finite() && *x > 0.0) {
                return Err(src.format(&size.span(), format!("{} must be positive", what("size"))));
            }
            Shape::Box(*size.get_ref())
        }
        "cylinder" => Shape::Cylinder {
            radius: positive(&t.radius, "radius")?,
            length: positive(&t.length, "length")?,
        },
        "sphere" => Shape::Sphere(positive(&t.radius, "radius")?),
        _ => Shape::Mesh {
            url: t
                .file
                .as_ref()
                .map(|f| f.get_ref().clone())
                .unwrap_or_default(),
            scale: [1.0; 3],
        },
    };
    let q = match &t.q_visual_body {
        None => Quaternion::IDENTITY,
        Some(q) => unit_quaternion(q, &what("q_visual_body"), src)?,
    };
    let r = t.r_visual_body.as_ref().map_or([0.0; 3], |r| *r.get_ref());
    if !r.iter().all(|x| x.is_finite()) {
        let at = t.r_visual_body.as_ref().map_or(v.span(), Spanned::span);
        return Err(src.format(&at, format!("{} is not finite", what("r_visual_body"))));
    }
    let color = match &t.color {
        None => None,
        Some(c) if c.get_ref().iter().all(|x| (0.0..=1.0).contains(x)) => Some(*c.get_ref()),
        Some(c) => {
            return Err(src.format(
                &c.span(),
                format!("{} entries must lie in 0..1", what("color")),
            ));
        }
    };
    Ok(Visual {
        body,
        pose: DualQuaternion::from_rotation_translation_reference(q, Vector3::from(r)),
        shape,
        color,
    })
}
