//! The thesis testbed as the control tests start it.
#![allow(dead_code)] // each test binary uses a different part

use std::path::Path;

use nalgebra::DVector;
use smm::free_response::thesis_state;
use smm::model_file::load_model;
use smm_dynamics::{Model, State};

/// `models/ur10e_rail.toml`, Table 5.5's configuration `Γ₀`, and the state at rest there.
pub fn ur10e_at_rest() -> (Model, DVector<f64>, State) {
    let file = load_model(Path::new("models/ur10e_rail.toml")).expect("the thesis model loads");
    let gamma0 = file.reference_gamma.expect("Table 5.5's configuration");
    let state = thesis_state(&file.model, gamma0.as_slice(), &[0.0; 7]);
    (file.model, gamma0, state)
}
