//! The thesis testbed as the control tests start it.
#![allow(dead_code)] // each test binary uses a different part

use std::path::Path;

use nalgebra::DVector;
use smm::model_file::load_model;
use smm_control::{Actuator, PoseTracker, SvdMethod, TrackingGains};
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

/// The thesis's tracker (Sec. 5.5): the cart (body 1) and the end effector (the last body),
/// all seven joints actuated, Table 5.13's gains.
pub fn thesis_tracker(model: &Model, allocator: SvdMethod) -> PoseTracker {
    let actuators: Vec<Actuator> = (0..7).map(Actuator::Joint).collect();
    let (cart, hand) = (1, model.n_bodies() - 1);
    let gains = (TrackingGains::new(1.0, 1.0), TrackingGains::new(3.0, 3.0));
    PoseTracker::new(model, &actuators, cart, hand, gains.0, gains.1, allocator)
        .expect("the thesis tracker is valid")
}
