//! `smm`: simulation and control of spacecraft-mounted manipulators, the layer that touches
//! files, the terminal and the clock. The physics lives in `smm-dynamics` and `smm-control`;
//! this crate reads what a user writes and hands those crates validated values.
//!
//! - [`model_file`]: multibody models in TOML (`docs/models.md`), parsed into an
//!   [`smm_dynamics::Model`], with errors that point at `file:line:column`.
//! - [`free_response`]: the thesis's free-response experiment (Sec. 5.3.2) and its drifts.
//! - [`scenario`]: simulation scenarios in TOML (`docs/scenarios.md`); [`campaign`]: many
//!   runs of one scenario with sampled overrides (`docs/campaigns.md`).
//! - [`named_settings`]: the controllers' settings with names for indices, resolved
//!   against a model file.
//! - [`run`]: the simulation runner; [`sample`]: one logged instant of a run; [`summary`]: the
//!   figures of a run; [`topology`]: a model's topology as `smm check` prints it; [`signals`]:
//!   the termination signals that stop a run.

/// This crate's version, as Cargo knows it (written into every log).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

pub mod campaign;
pub mod free_response;
pub mod log;
pub mod model_file;
pub mod named_settings;
pub mod run;
pub mod sample;
pub mod scenario;
pub mod signals;
pub mod summary;
pub mod text;
mod toml_input;
pub mod topology;
