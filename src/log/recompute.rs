//! [`recompute_summary`]: a run's summary rebuilt from its logged messages, for a log cut short
//! before its `/summary` was written.

use std::collections::BTreeSet;

use serde_json::Value;

use super::LogContents;
use crate::summary::{Drift, Summary};

/// The topics [`recompute_summary`] reads.
pub const SUMMARY_INPUTS: [&str; 6] = [
    "/joints",
    "/actuation",
    "/tracking",
    "/energy",
    "/manipulability",
    "/barriers",
];

/// The summary the run would have written, as far as the messages of `contents` on
/// [`SUMMARY_INPUTS`] tell it, at the log's rate (the run's own summary follows every control
/// step): time reached = the last message's t; the end effector's errors (`/tracking`
/// `position_error_1`, `attitude_error_1`) largest and final; the smallest manipulability and
/// barrier h; the largest |joint actuation|; the energy and momentum drifts (`/energy`) when
/// the scenario (metadata `scenario.text`) has neither control nor disturbance. Steps, wall
/// time and QP counts are not in the log: 0. The outcome says `outcome` and how many log
/// instants it was recomputed from (none: time 0 and no figure).
pub fn recompute_summary(contents: &LogContents, outcome: &str) -> Summary {
    let instants: BTreeSet<u64> = SUMMARY_INPUTS
        .iter()
        .flat_map(|topic| contents.topic(topic).iter().map(|(ns, _)| *ns))
        .collect();
    let last = instants.last().copied().unwrap_or(0);
    let scenario = contents.metadata.get("scenario");
    let mut s = Summary {
        scenario: scenario
            .and_then(|m| m.get("name"))
            .cloned()
            .unwrap_or_default(),
        outcome: format!(
            "{outcome} (recomputed from {} recovered log instants; steps, wall time and QP \
             counts are not logged)",
            instants.len()
        ),
        simulated_time: last as f64 * 1e-9,
        ..Summary::default()
    };
    for (_, m) in SUMMARY_INPUTS
        .iter()
        .flat_map(|topic| contents.topic(topic))
        .filter(|(ns, _)| *ns == last)
    {
        if let Some(t) = m.get("t").and_then(Value::as_f64) {
            s.simulated_time = t;
        }
    }

    let number = |m: &Value, key: &str| m.get(key).and_then(Value::as_f64);
    let numbers = |m: &Value, key: &str| -> Vec<f64> {
        m.get(key)
            .and_then(Value::as_array)
            .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
            .unwrap_or_default()
    };
    let max = |m: Option<f64>, v: f64| Some(m.map_or(v, |m: f64| m.max(v)));
    let min = |m: Option<f64>, v: f64| Some(m.map_or(v, |m: f64| m.min(v)));

    let dof = contents
        .topic("/joints")
        .first()
        .map_or(0, |(_, m)| numbers(m, "gamma").len());
    s.actuation_max = vec![0.0; dof];
    for (_, m) in contents.topic("/actuation") {
        let u = numbers(m, "joint_actuation");
        if s.actuation_max.len() < u.len() {
            s.actuation_max.resize(u.len(), 0.0);
        }
        for (max, u) in s.actuation_max.iter_mut().zip(u) {
            *max = max.max(u.abs());
        }
    }
    for (_, m) in contents.topic("/tracking") {
        if let (Some(p), Some(a)) = (number(m, "position_error_1"), number(m, "attitude_error_1")) {
            s.position_error_max = max(s.position_error_max, p);
            s.attitude_error_max = max(s.attitude_error_max, a);
            s.position_error_final = Some(p);
            s.attitude_error_final = Some(a);
        }
    }
    for (_, m) in contents.topic("/manipulability") {
        if let Some(w) = number(m, "manipulability") {
            s.manipulability_min = min(s.manipulability_min, w);
        }
    }
    for (_, m) in contents.topic("/barriers") {
        let names = m.get("names").and_then(Value::as_array);
        for (name, h) in names.into_iter().flatten().zip(numbers(m, "h")) {
            let name = name.as_str().unwrap_or_default();
            match s.barrier_min.iter_mut().find(|(n, _)| n == name) {
                Some((_, least)) => *least = least.min(h),
                None => s.barrier_min.push((name.to_owned(), h)),
            }
        }
    }
    if uncontrolled(scenario.and_then(|m| m.get("text"))) {
        let mut drift = Drift::default();
        for (_, m) in contents.topic("/energy") {
            let h = numbers(m, "dual_momentum");
            if let (Some(e), Ok(h)) = (number(m, "kinetic_energy"), <[f64; 8]>::try_from(h)) {
                drift.add(e, &h);
            }
        }
        s.energy_drift = drift.energy();
        s.momentum_drift = drift.momentum();
    }
    s
}

/// Whether the scenario `text` has neither `[control]` nor `[[disturbance]]` (as the run's
/// summary decides when to report the drifts); false when there is no text or it is not TOML.
fn uncontrolled(text: Option<&String>) -> bool {
    text.and_then(|t| t.parse::<toml::Table>().ok())
        .is_some_and(|t| !t.contains_key("control") && !t.contains_key("disturbance"))
}
