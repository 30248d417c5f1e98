//! The summary of a run: what `smm run` prints at the end and stores in the log, and what
//! `smm summary` reads back.

use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};

/// The figures of the run, written once when the log finishes (`smm.Summary`).
///
/// A figure that is not finite is written as `null` and listed in `non_finite`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Summary {
    /// The scenario's name \[text\].
    pub scenario: String,
    /// How the run ended: `completed`, `interrupted` or `failed: <why>` \[text\].
    pub outcome: String,
    /// Simulated time reached \[s\]; `null` in the log if not finite.
    #[serde(deserialize_with = "nan_if_null")]
    #[schemars(with = "Option<f64>")]
    pub simulated_time: f64,
    /// Control instants, the final one included (integrator steps when uncontrolled)
    /// \[count\].
    pub steps: u64,
    /// Wall time of the simulation \[s\]; `null` in the log if not finite.
    #[serde(deserialize_with = "nan_if_null")]
    #[schemars(with = "Option<f64>")]
    pub wall_time: f64,
    /// Simulated time over wall time \[-\]; `null` in the log if not finite.
    #[serde(deserialize_with = "nan_if_null")]
    #[schemars(with = "Option<f64>")]
    pub real_time_factor: f64,
    /// The end effector's largest position error \[m\]; none (`null`) when not tracking.
    pub position_error_max: Option<f64>,
    /// The end effector's final position error \[m\]; none (`null`) when not tracking.
    pub position_error_final: Option<f64>,
    /// The end effector's largest attitude error \[rad\]; none (`null`) when not tracking.
    pub attitude_error_max: Option<f64>,
    /// The end effector's final attitude error \[rad\]; none (`null`) when not tracking.
    pub attitude_error_final: Option<f64>,
    /// The smallest manipulability index (5.4) seen \[as `/manipulability`\]; none (`null`) if
    /// the run stopped before its first sample.
    pub manipulability_min: Option<f64>,
    /// The smallest singular value of the tracker's `E` (3.104) at the log instants, each
    /// tracked body's rows without their weight \[as `E`\]; none (`null`) when no tracker runs.
    /// Absent from logs written before it existed.
    #[serde(default)]
    pub task_sigma_min: Option<f64>,
    /// The smallest h of each `[[monitor]]` at the log instants, by name, in the file's order,
    /// as \[name, h_min\] pairs \[text, unit of h\]. Absent from logs written before it existed.
    #[serde(default, deserialize_with = "barriers_nan_if_null")]
    #[schemars(with = "Vec<(String, Option<f64>)>")]
    pub monitor_min: Vec<(String, f64)>,
    /// The smallest h of each barrier, by name, in row order, as \[name, h_min\] pairs (barriers
    /// never evaluated left out) \[text, unit of h\].
    #[serde(deserialize_with = "barriers_nan_if_null")]
    #[schemars(with = "Vec<(String, Option<f64>)>")]
    pub barrier_min: Vec<(String, f64)>,
    /// The largest |actuation| of each joint coordinate, in Γ's order \[N·m or N\].
    #[serde(deserialize_with = "vec_nan_if_null")]
    #[schemars(with = "Vec<Option<f64>>")]
    pub actuation_max: Vec<f64>,
    /// Uncontrolled runs: `|E − E₀| / E₀` at most \[-\]; none (`null`) otherwise.
    pub energy_drift: Option<f64>,
    /// Uncontrolled runs: `|H − H₀| / |H₀|` at most \[-\]; none (`null`) otherwise.
    pub momentum_drift: Option<f64>,
    /// QP steps answered by a fallback (not Clarabel's polished or raw solution, nor the
    /// previous active set reused or the active-set method from it) \[count\].
    pub qp_fallbacks: u64,
    /// QP steps on which Clarabel ran (the others reused the previous active set, or reached
    /// the new one by the active-set method from it) \[count\].
    /// Absent from logs written before it existed: read back as 0.
    #[serde(default)]
    pub qp_clarabel: u64,
    /// QP steps that relaxed the CLF (δ > 0) \[count\].
    pub qp_relaxed: u64,
    /// The figures that were not finite (a diverged run), as `field = value`
    /// (`momentum_drift = inf`, `actuation_max[3] = NaN`): JSON has no NaN or ∞, so the log
    /// holds `null` in their place and this list says why. Empty, and absent from the log,
    /// when every figure is finite (and in logs written before it existed) \[text\].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub non_finite: Vec<String>,
}

/// An `f64` that a log may hold as `null` (not finite when written): read back as NaN.
fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`nan_if_null`] for every entry.
fn vec_nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v = Vec::<Option<f64>>::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// [`nan_if_null`] for every barrier's minimum.
fn barriers_nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(String, f64)>, D::Error> {
    let v = Vec::<(String, Option<f64>)>::deserialize(d)?;
    Ok(v.into_iter()
        .map(|(n, h)| (n, h.unwrap_or(f64::NAN)))
        .collect())
}

impl Summary {
    /// The summary with [`Self::non_finite`] listing every figure that is NaN or ±∞, as the log
    /// stores it.
    pub fn with_non_finite_listed(&self) -> Self {
        let mut out = self.clone();
        let mut listed = Vec::new();
        let mut note = |field: String, x: f64| {
            if !x.is_finite() {
                listed.push(format!("{field} = {x}"));
            }
        };
        let scalars = [
            ("simulated_time", Some(self.simulated_time)),
            ("wall_time", Some(self.wall_time)),
            ("real_time_factor", Some(self.real_time_factor)),
            ("position_error_max", self.position_error_max),
            ("position_error_final", self.position_error_final),
            ("attitude_error_max", self.attitude_error_max),
            ("attitude_error_final", self.attitude_error_final),
            ("manipulability_min", self.manipulability_min),
            ("task_sigma_min", self.task_sigma_min),
            ("energy_drift", self.energy_drift),
            ("momentum_drift", self.momentum_drift),
        ];
        for (field, x) in scalars {
            if let Some(x) = x {
                note(field.to_string(), x);
            }
        }
        for (name, h) in &self.barrier_min {
            note(format!("barrier_min[{name}]"), *h);
        }
        for (name, h) in &self.monitor_min {
            note(format!("monitor_min[{name}]"), *h);
        }
        for (i, u) in self.actuation_max.iter().enumerate() {
            note(format!("actuation_max[{i}]"), *u);
        }
        for entry in listed {
            if !out.non_finite.contains(&entry) {
                out.non_finite.push(entry);
            }
        }
        out
    }

    /// The summary as the table `smm run` and `smm summary` print: one `name  value` line per
    /// figure the run has, each name saying whose figure it is and each value its unit,
    /// figures to 4 significant digits.
    pub fn table(&self) -> String {
        use crate::text::rounded;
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
            (
                "end effector's max position error",
                self.position_error_max,
                "m",
            ),
            (
                "end effector's final position error",
                self.position_error_final,
                "m",
            ),
            (
                "end effector's max attitude error",
                self.attitude_error_max,
                "rad",
            ),
            (
                "end effector's final attitude error",
                self.attitude_error_final,
                "rad",
            ),
        ];
        for (name, value, unit) in optional {
            if let Some(v) = value {
                rows.push((name.into(), format!("{} {unit}", rounded(v))));
            }
        }
        if let Some(w) = self.manipulability_min {
            rows.push(("min manipulability index w (5.4)".into(), rounded(w)));
        }
        if let Some(sigma) = self.task_sigma_min {
            rows.push(("min σ of the tracker's E (3.104)".into(), rounded(sigma)));
        }
        for (name, h) in &self.barrier_min {
            rows.push((format!("min h of barrier `{name}`"), rounded(*h)));
        }
        for (name, h) in &self.monitor_min {
            rows.push((format!("min h of monitor `{name}`"), rounded(*h)));
        }
        let coordinates: Vec<String> = self
            .actuation_max
            .iter()
            .enumerate()
            .map(|(i, u)| format!("Γ[{i}] {}", rounded(*u)))
            .collect();
        rows.push((
            "max |actuation| per coordinate [N·m or N]".into(),
            coordinates.join(", "),
        ));
        if let Some(d) = self.energy_drift {
            rows.push(("max energy drift |E − E₀|/E₀".into(), rounded(d)));
        }
        if let Some(d) = self.momentum_drift {
            rows.push(("max momentum drift |H − H₀|/|H₀|".into(), rounded(d)));
        }
        if !self.non_finite.is_empty() {
            rows.push(("not finite".into(), self.non_finite.join(", ")));
        }
        if self.qp_fallbacks > 0 || self.qp_relaxed > 0 || !self.barrier_min.is_empty() {
            rows.push((
                "QP steps solved by Clarabel".into(),
                self.qp_clarabel.to_string(),
            ));
            rows.push((
                "QP steps answered by a fallback".into(),
                self.qp_fallbacks.to_string(),
            ));
            rows.push((
                "QP steps relaxing the CLF (δ > 0)".into(),
                self.qp_relaxed.to_string(),
            ));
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

/// The drifts of an uncontrolled run: `|E − E₀| / |E₀|` and `|H − H₀| / |H₀|` at most over the
/// instants added, E the kinetic energy (2.72) and H the dual momentum (2.71), both conserved
/// without input. The first instant added is the reference.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Drift {
    reference: Option<(f64, [f64; 8])>,
    energy: Option<f64>,
    momentum: Option<f64>,
}

impl Drift {
    /// One more instant.
    pub fn add(&mut self, kinetic_energy: f64, dual_momentum: &[f64; 8]) {
        let (e0, h0) = *self
            .reference
            .get_or_insert((kinetic_energy, *dual_momentum));
        let h0_norm = h0.iter().map(|v| v * v).sum::<f64>().sqrt();
        let dh = dual_momentum
            .iter()
            .zip(h0)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        let de = (kinetic_energy - e0).abs() / e0.abs().max(f64::MIN_POSITIVE);
        self.energy = Some(self.energy.unwrap_or(0.0).max(de));
        let dh = dh / h0_norm.max(f64::MIN_POSITIVE);
        self.momentum = Some(self.momentum.unwrap_or(0.0).max(dh));
    }

    /// The energy drift so far (`None` before the first instant).
    pub fn energy(&self) -> Option<f64> {
        self.energy
    }

    /// The momentum drift so far (`None` before the first instant).
    pub fn momentum(&self) -> Option<f64> {
        self.momentum
    }
}
