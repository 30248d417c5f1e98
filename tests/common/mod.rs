//! The thesis testbed as the control tests start it.
#![allow(dead_code)] // each test binary uses a different part

use std::path::Path;

use nalgebra::DVector;
use smm::model_file::load_model;
use smm_control::settings::{AllocationSettings, QpSettings, TrackerSettings};
use smm_control::{Barrier, PoseTracker};
use smm_dynamics::{Model, State};

/// `models/ur10e_rail.toml`, Table 5.5's configuration `Γ₀`, and the state at rest there.
pub fn ur10e_at_rest() -> (Model, DVector<f64>, State) {
    let file = load_model(Path::new("models/ur10e_rail.toml")).expect("the thesis model loads");
    let gamma0 = file.reference_gamma.expect("Table 5.5's configuration");
    let state = smm_dynamics::state_from_joints(
        &file.model,
        &dq::DualQuaternion::IDENTITY,
        &dq::DualQuaternion::ZERO,
        gamma0.as_slice(),
        &[0.0; 7],
    );
    (file.model, gamma0, state)
}

/// The thesis's tracker settings (Sec. 5.5) with `allocation`: the cart (body 1) and the end
/// effector (the last body), all seven joints actuated, Table 5.13's gains.
pub fn thesis_settings(model: &Model, allocation: AllocationSettings) -> TrackerSettings {
    TrackerSettings {
        end_effector: model.n_bodies() - 1,
        allocation,
        ..TrackerSettings::default()
    }
}

/// The tracker of [`thesis_settings`].
pub fn thesis_tracker(model: &Model, allocation: AllocationSettings) -> PoseTracker {
    PoseTracker::from_settings(model, &thesis_settings(model, allocation))
        .expect("the thesis tracker is valid")
}

/// The thesis's tracker with the CLF-CBF-QP of `qp` (its own barriers, if any, first) and the
/// barrier rows `barriers` built in code.
pub fn thesis_qp_tracker(
    model: &Model,
    qp: QpSettings,
    barriers: Vec<Box<dyn Barrier + Send>>,
) -> PoseTracker {
    let settings = thesis_settings(model, AllocationSettings::Qp(qp));
    PoseTracker::with_barriers(model, &settings, barriers).expect("the thesis tracker is valid")
}

/// The QP settings of Table 5.15's `p_δ` with no barrier of their own and the reuse on.
pub fn bare_qp() -> QpSettings {
    QpSettings {
        barriers: Vec::new(),
        ..QpSettings::default()
    }
}
