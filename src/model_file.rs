//! Multibody models in TOML: a `[[body]]` table per body, a `[[joint]]` table per joint, and an
//! optional `[reference]` section when the offsets were measured in the inertial frame at a
//! reference configuration, as the thesis measures its UR10e (Sec. 5.2, Tables 5.5 and 5.8,
//! (5.5)). `docs/models.md` documents every key and its unit.
//!
//! ```
//! let text = r#"
//! name = "pendulum"
//!
//! [[body]]
//! name = "base"
//! mass = 100.0
//! inertia = [[10.0, 0, 0], [0, 10.0, 0], [0, 0, 10.0]]
//!
//! [[body]]
//! name = "link"
//! mass = 1.0
//! inertia = [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.001]]
//!
//! [[joint]]
//! name = "hinge"
//! type = "R"
//! parent = "base"
//! child = "link"
//! q_joint_parent = [1, 0, 0, 0]
//! r_joint_parent = [0, 0, 0.5]
//! r_child_joint = [0.25, 0, 0]
//! "#;
//! let file = smm::model_file::parse_model(text, "pendulum.toml").unwrap();
//! assert_eq!(file.model.dof(), 1);
//!
//! let err = smm::model_file::parse_model(&text.replace("mass = 1.0", "mass = -1.0"), "p.toml");
//! assert!(err.unwrap_err().to_string().starts_with("p.toml:11:8: body `link`: mass"));
//! ```

mod annotations;
mod build;
mod error;
mod export;
mod locate;
mod mass_properties;
mod mount;
mod schema;
pub mod urdf;
mod visual;

use std::path::Path;

use nalgebra::DVector;
use smm_dynamics::Model;

pub use annotations::{Frame, JointLimits, Mimic, Shape, Visual};
pub use error::{Location, ModelFileError};
pub use export::to_urdf;
pub use urdf::{PACKAGE_PATH_VAR, PackagePath, parse_urdf};

use crate::toml_input;
use error::Source;
use schema::FileToml;

/// A model read from a file.
#[derive(Clone, Debug)]
pub struct ModelFile {
    /// The model's `name`.
    pub name: String,
    /// Its `description` (empty if the file has none).
    pub description: String,
    /// The validated model.
    pub model: Model,
    /// The reference configuration `Γ_0` at which the file's inertial offsets were measured,
    /// in model joint order, SI (rad, m); `None` if the file has no `[reference]` section.
    pub reference_gamma: Option<DVector<f64>>,
    /// The file's text (what `pydq.Model` pickles).
    pub source: String,
    /// Where the text was read from: it names the file in errors, and its folder is where
    /// `[[mount]]` URDFs and a URDF's meshes are looked up.
    pub origin: String,
    /// Named frames fixed to bodies: a URDF's links (none for a model TOML).
    pub frames: Vec<Frame>,
    /// Each joint's limits, model joint order (all `None` for a model TOML).
    pub joint_limits: Vec<JointLimits>,
    /// A URDF's mimic joints: independent joints, or couplings the model enforces
    /// ([`Mimic::coupled`], from a `[[mount]]` with `mimic = "coupled"`).
    pub mimics: Vec<Mimic>,
    /// What the reader noticed but accepted (a URDF's mimic joints, missing meshes).
    pub warnings: Vec<String>,
    /// The bodies' visual geometry: a URDF's `<visual>`s (mounted ones included).
    pub visuals: Vec<Visual>,
}

impl ModelFile {
    /// The frame called `name`.
    pub fn frame(&self, name: &str) -> Option<&Frame> {
        self.frames.iter().find(|f| f.name == name)
    }
}

/// Reads and validates the model file at `path`, a model TOML or a URDF ([`is_urdf`]), mesh
/// paths looked up through [`PACKAGE_PATH_VAR`]; errors are located as `path:line:column`.
pub fn load_model(path: &Path) -> Result<ModelFile, ModelFileError> {
    load_model_with(path, &PackagePath::from_env())
}

/// [`load_model`], URDF mesh paths looked up through `packages`.
pub fn load_model_with(path: &Path, packages: &PackagePath) -> Result<ModelFile, ModelFileError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| ModelFileError::Read {
        path: origin.clone(),
        error,
    })?;
    parse_model_at(&text, path, packages)
}

/// Parses `text`, read from `path` (which names it in errors and locates a URDF's relative
/// mesh paths), as a URDF if [`is_urdf`] says so, else as a model TOML.
pub fn parse_model_at(
    text: &str,
    path: &Path,
    packages: &PackagePath,
) -> Result<ModelFile, ModelFileError> {
    let origin = path.display().to_string();
    if is_urdf(path, text) {
        let dir = path.parent().unwrap_or(Path::new(""));
        parse_urdf(text, &origin, dir, packages)
    } else {
        parse_model(text, &origin)
    }
}

/// Whether the file at `path` with `text` is a URDF: its name ends in `.urdf`, or its text
/// starts (after white space) with `<`, as XML does and TOML cannot.
pub fn is_urdf(path: &Path, text: &str) -> bool {
    let urdf_name = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
    urdf_name
        || text
            .trim_start_matches('\u{feff}')
            .trim_start()
            .starts_with('<')
}

/// Whether `text` is a model file rather than a scenario: it has `[[body]]` or `[[joint]]`
/// tables at the top level, as the TOML reader sees them before converting any value (so that
/// a model with a value out of range is still reported as a model, at that value).
pub fn is_model(text: &str) -> bool {
    let keys = toml_input::top_level_keys(text);
    keys.iter().any(|k| k == "body" || k == "joint")
}

/// Parses and validates a model file's `text`; `origin` names it in errors
/// (`origin:line:column`), and its directory is where `[[mount]]` URDF paths start.
pub fn parse_model(text: &str, origin: &str) -> Result<ModelFile, ModelFileError> {
    let src = Source { text, origin };
    let file: FileToml = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        ModelFileError::Syntax {
            at: src.at(&span),
            message: format!(
                "{}{}",
                schema::context(text, span.start),
                toml_input::message(text, &e)
            ),
        }
    })?;
    let dir = Path::new(origin).parent().unwrap_or(Path::new(""));
    let (model, reference_gamma, mounted) = build::build(&file, src, dir)?;
    let joint_limits = model
        .joints()
        .iter()
        .map(|j| {
            let given = mounted.limits.iter().find(|(name, _)| *name == j.name);
            given.map_or_else(JointLimits::default, |(_, l)| *l)
        })
        .collect();
    let frames = Frame::on_bodies(&model, mounted.frames);
    let mut visuals: Vec<Visual> = mounted
        .visuals
        .into_iter()
        .map(|(body, pose, shape, color)| Visual {
            body: model.body_index(&body).unwrap_or(0),
            pose: pose.into(),
            shape,
            color,
        })
        .collect();
    visuals.extend(visual::visuals(&file.visual, &model, src)?);
    Ok(ModelFile {
        visuals,
        name: file.name,
        description: file.description,
        joint_limits,
        model,
        reference_gamma,
        source: text.to_owned(),
        origin: origin.to_owned(),
        frames,
        mimics: mounted.mimics,
        warnings: mounted.warnings,
    })
}
