//! The summary of a run: what `smm run` prints at the end and stores in the log, and what
//! `smm summary` reads back.

use serde::{Deserialize, Serialize};

/// The figures of one run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// How the run ended: `completed`, `interrupted` or `failed: <why>`.
    pub outcome: String,
    /// Simulated time reached [s].
    pub simulated_time: f64,
    /// Control instants, the final one included (integrator steps when uncontrolled).
    pub steps: u64,
    /// Wall time of the simulation [s].
    pub wall_time: f64,
    /// Simulated time over wall time.
    pub real_time_factor: f64,
    /// The end effector's largest and final position error [m], when tracking.
    pub position_error_max: Option<f64>,
    /// See `position_error_max`.
    pub position_error_final: Option<f64>,
    /// The end effector's largest and final attitude error [rad], when tracking.
    pub attitude_error_max: Option<f64>,
    /// See `attitude_error_max`.
    pub attitude_error_final: Option<f64>,
    /// The smallest manipulability index (5.4) seen.
    pub manipulability_min: f64,
    /// The smallest h of each barrier, by name, in row order.
    pub barrier_min: Vec<(String, f64)>,
    /// The largest |actuation| of each joint coordinate [N·m or N].
    pub actuation_max: Vec<f64>,
    /// Uncontrolled runs: `|E − E₀| / E₀` at most, and `|H − H₀| / |H₀|` at most.
    pub energy_drift: Option<f64>,
    /// See `energy_drift`.
    pub momentum_drift: Option<f64>,
    /// QP steps answered by a fallback (not Clarabel's polished or raw solution).
    pub qp_fallbacks: u64,
    /// QP steps that relaxed the CLF (δ > 0).
    pub qp_relaxed: u64,
}
