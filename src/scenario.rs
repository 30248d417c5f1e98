//! Simulation scenarios in TOML (`docs/scenarios.md`): the model, the initial state, the
//! integrator, the controller and its references, disturbances and the log, validated into a
//! [`Scenario`] with errors that point at `file:line:column`.
//!
//! ```
//! use std::path::Path;
//!
//! let text = r#"
//! name = "drift"
//! model = "models/ur10e_rail.toml"
//! duration = 2.0
//!
//! [initial]
//! gamma_dot = [0, 0.3, 0, 0, 0, 0, 0]   # Table 5.10 [m/s, rad/s]
//! "#;
//! let root = Path::new(env!("CARGO_MANIFEST_DIR"));
//! let scenario = smm::scenario::parse_scenario(text, "drift.toml", root).unwrap();
//! assert_eq!(scenario.initial.gamma_dot[1], 0.3);
//! assert!(scenario.control.is_none());
//!
//! let err = smm::scenario::parse_scenario(&text.replace("2.0", "-2.0"), "drift.toml", root);
//! assert!(err.unwrap_err().to_string().starts_with("drift.toml:4:12: `duration` must be positive"));
//! ```

mod build;
mod error;
mod limits;
mod overrides;
mod schema;
mod spec;

use std::path::Path;

pub use build::{
    CHANNELS, DEFAULT_ATOL, DEFAULT_CONTROL_RATE, DEFAULT_LOG_RATE, DEFAULT_RTOL, DEFAULT_STEP,
    QUATERNION_TOLERANCE,
};
pub use error::ScenarioError;
pub use limits::{DEFAULT_MAX_LOG_MESSAGES, DEFAULT_MAX_STEPS, Estimate, Limits};
pub use overrides::Override;
pub use spec::{
    Control, Controller, Initial, Integrator, LogSettings, Monitor, Plant, ReferenceSpec, Scenario,
    Tracking,
};

/// The largest magnitude of any number in a scenario: far beyond any duration \[s\], rate \[Hz\],
/// gain, position \[m\], rate of a joint or bound a scenario needs, far below where squares and
/// products of them overflow.
pub const MAX_MAGNITUDE: f64 = 1e12;

use crate::model_file::ModelFile;
use error::Source;
use schema::ScenarioToml;

/// Reads and validates the scenario file at `path`; its `model` is relative to the file's
/// directory. Errors are located as `path:line:column`.
pub fn load_scenario(path: &Path) -> Result<Scenario, ScenarioError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| ScenarioError::Read {
        path: origin.clone(),
        error,
    })?;
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    parse_scenario(&text, &origin, dir)
}

/// Parses and validates a scenario's `text`; `origin` names it in errors
/// (`origin:line:column`) and `dir` is the directory its relative `model` path starts from.
pub fn parse_scenario(text: &str, origin: &str, dir: &Path) -> Result<Scenario, ScenarioError> {
    parse_with(text, origin, dir, None)
}

/// Parses and validates a scenario's `text` as [`parse_scenario`] does, with `model` as its
/// model instead of the file its `model` key names (which is then not read).
pub fn parse_scenario_with_model(
    text: &str,
    origin: &str,
    dir: &Path,
    model: ModelFile,
) -> Result<Scenario, ScenarioError> {
    parse_with(text, origin, dir, Some(model))
}

/// [`parse_scenario`], with the model given or read from the file `model` names.
fn parse_with(
    text: &str,
    origin: &str,
    dir: &Path,
    model: Option<ModelFile>,
) -> Result<Scenario, ScenarioError> {
    let src = Source { text, origin };
    let file: ScenarioToml = toml::from_str(text).map_err(|e| src.syntax(&e))?;
    src.numbers_in_range()?;
    build::build(file, src, dir, model)
}
