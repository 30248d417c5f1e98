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

mod build;
mod error;
mod locate;
mod schema;

use std::path::Path;

use nalgebra::DVector;
use smm_dynamics::Model;

pub use error::{Location, ModelFileError};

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
}

/// Reads and validates the model file at `path`; errors are located as `path:line:column`.
pub fn load_model(path: &Path) -> Result<ModelFile, ModelFileError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| ModelFileError::Read {
        path: origin.clone(),
        error,
    })?;
    parse_model(&text, &origin)
}

/// Whether `text` is a model file rather than a scenario: it has `[[body]]` or `[[joint]]`
/// tables at the top level, as the TOML reader sees them before converting any value (so that
/// a model with a value out of range is still reported as a model, at that value).
pub fn is_model(text: &str) -> bool {
    let keys = toml_input::top_level_keys(text);
    keys.iter().any(|k| k == "body" || k == "joint")
}

/// Parses and validates a model file's `text`; `origin` names it in errors
/// (`origin:line:column`).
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
    let (model, reference_gamma) = build::build(&file, src)?;
    Ok(ModelFile {
        name: file.name,
        description: file.description,
        model,
        reference_gamma,
        source: text.to_owned(),
    })
}
