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
    /// The smallest manipulability index (5.4) seen (none if the run stopped before its first
    /// sample).
    pub manipulability_min: Option<f64>,
    /// The smallest h of each barrier, by name, in row order (barriers never evaluated left out).
    pub barrier_min: Vec<(String, f64)>,
    /// The largest |actuation| of each joint coordinate [N·m or N].
    pub actuation_max: Vec<f64>,
    /// Uncontrolled runs: `|E − E₀| / E₀` at most, and `|H − H₀| / |H₀|` at most.
    pub energy_drift: Option<f64>,
    /// See `energy_drift`.
    pub momentum_drift: Option<f64>,
    /// QP steps answered by a fallback (not Clarabel's polished or raw solution, nor the
    /// previous active set reused).
    pub qp_fallbacks: u64,
    /// QP steps on which Clarabel ran (the others reused the previous active set). Absent
    /// from logs written before it existed: read back as 0.
    #[serde(default)]
    pub qp_clarabel: u64,
    /// QP steps that relaxed the CLF (δ > 0).
    pub qp_relaxed: u64,
}

impl Summary {
    /// The summary as the table `smm run` and `smm summary` print: one `name  value` line per
    /// figure the run has.
    pub fn table(&self) -> String {
        let mut rows: Vec<(String, String)> = vec![
            ("scenario".into(), self.scenario.clone()),
            ("outcome".into(), self.outcome.clone()),
            (
                "simulated time".into(),
                format!("{:.3} s", self.simulated_time),
            ),
            ("steps".into(), self.steps.to_string()),
            ("wall time".into(), format!("{:.3} s", self.wall_time)),
            (
                "real-time factor".into(),
                format!("{:.1}×", self.real_time_factor),
            ),
        ];
        let optional = [
            ("max position error", self.position_error_max, "m"),
            ("final position error", self.position_error_final, "m"),
            ("max attitude error", self.attitude_error_max, "rad"),
            ("final attitude error", self.attitude_error_final, "rad"),
        ];
        for (name, value, unit) in optional {
            if let Some(v) = value {
                rows.push((name.into(), format!("{v:.3e} {unit}")));
            }
        }
        if let Some(w) = self.manipulability_min {
            rows.push(("min manipulability (5.4)".into(), format!("{w:.4e}")));
        }
        for (name, h) in &self.barrier_min {
            rows.push((format!("min h of barrier `{name}`"), format!("{h:.4e}")));
        }
        let joints: Vec<String> = self
            .actuation_max
            .iter()
            .map(|u| format!("{u:.3}"))
            .collect();
        rows.push(("max |actuation| per joint".into(), joints.join(" ")));
        if let Some(d) = self.energy_drift {
            rows.push(("energy drift |ΔE|/E₀".into(), format!("{d:.2e}")));
        }
        if let Some(d) = self.momentum_drift {
            rows.push(("momentum drift |ΔH|/|H₀|".into(), format!("{d:.2e}")));
        }
        if self.qp_fallbacks > 0 || self.qp_relaxed > 0 || !self.barrier_min.is_empty() {
            rows.push(("QP steps Clarabel ran".into(), self.qp_clarabel.to_string()));
            rows.push(("QP fallbacks".into(), self.qp_fallbacks.to_string()));
            rows.push(("QP steps with δ > 0".into(), self.qp_relaxed.to_string()));
        }
        let width = rows
            .iter()
            .map(|(n, _)| n.chars().count())
            .max()
            .unwrap_or(0);
        rows.iter()
            .map(|(n, v)| format!("{n:<width$}  {v}\n"))
            .collect()
    }
}
