//! One run of a campaign, as one row of its table: the run's index, seed and parameters, how it
//! ended, and every figure of its [`Summary`] (`docs/campaigns.md` lists the columns). A run
//! whose overrides are refused, or that fails, is a row too, with its error.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use toml::Value;

use super::sample::RunSpec;
use crate::run::{LogTarget, simulate_logged};
use crate::scenario::Scenario;
use crate::summary::Summary;

/// One cell of a campaign's table.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A count or an index.
    Int(i64),
    /// A 64-bit unsigned number (a run's seed).
    UInt(u64),
    /// A figure (NaN when the run has none).
    Float(f64),
    /// Text (None when the run has none).
    Text(Option<String>),
}

/// A row: `(column, cell)` in the table's order.
pub type Row = Vec<(String, Cell)>;

/// Runs `spec` on `base` (its overrides applied), logging to `log` if given (a file there is
/// replaced), and returns its row. Never fails: a refused override or a failed run is the row's
/// `outcome` (`refused`, `failed: …`) and `error`; `interrupt` (a signal) stops the run, whose
/// row says `interrupted`, and a run not yet started is a row `not run`.
pub fn run_one(base: &Scenario, spec: &RunSpec, log: Option<&Path>, interrupt: &AtomicBool) -> Row {
    let mut row = parameters(spec);
    if interrupt.load(Ordering::Relaxed) {
        row.push(("outcome".into(), Cell::Text(Some("not run".into()))));
        row.push((
            "error".into(),
            Cell::Text(Some("interrupted before it started".into())),
        ));
        return row;
    }
    let scenario = match base.with_overrides(&spec.overrides) {
        Ok(s) => s,
        Err(e) => {
            row.push(("outcome".into(), Cell::Text(Some("refused".into()))));
            row.push(("error".into(), Cell::Text(Some(e.to_string()))));
            return row;
        }
    };
    let target = log.map(|path| LogTarget {
        path,
        replace: true,
        hint: "",
    });
    let (summary, error, log) =
        match simulate_logged(&scenario, target, interrupt, &mut |_| Ok(()), &mut |_| {}) {
            Ok(run) => (
                Some(run.output.summary),
                run.output.error.map(|e| e.to_string()),
                run.log,
            ),
            Err(e) => (None, Some(e.to_string()), None),
        };
    let outcome = match &summary {
        Some(s) => s.outcome.clone(),
        None => "failed".into(),
    };
    row.push(("outcome".into(), Cell::Text(Some(outcome))));
    row.push(("error".into(), Cell::Text(error)));
    if let Some(s) = &summary {
        figures(&mut row, s, &coordinates(&scenario));
    }
    row.push((
        "log".into(),
        Cell::Text(log.map(|p| p.display().to_string())),
    ));
    row
}

/// The first columns of `spec`'s row: `index`, `seed` and its overrides (a number; an array
/// of numbers as `key[k]`; a string as text; anything else as its TOML text).
pub fn parameters(spec: &RunSpec) -> Row {
    let mut row: Row = vec![
        ("index".into(), Cell::Int(spec.index as i64)),
        ("seed".into(), Cell::UInt(spec.seed)),
    ];
    for o in &spec.overrides {
        parameter(&mut row, &o.key, &o.value);
    }
    row
}

/// The parameter `key = value` as columns: a number, an array of numbers as `key[k]`, a
/// string as text, anything else (a boolean, a table) as its TOML text.
fn parameter(row: &mut Row, key: &str, value: &Value) {
    let number = |v: &Value| match v {
        Value::Integer(i) => Some(*i as f64),
        Value::Float(f) => Some(*f),
        _ => None,
    };
    match value {
        Value::Array(items) if items.iter().all(|v| number(v).is_some()) => {
            for (k, v) in items.iter().enumerate() {
                row.push((
                    format!("{key}[{k}]"),
                    Cell::Float(number(v).unwrap_or(f64::NAN)),
                ));
            }
        }
        Value::String(s) => row.push((key.into(), Cell::Text(Some(s.clone())))),
        v => match number(v) {
            Some(x) => row.push((key.into(), Cell::Float(x))),
            None => row.push((key.into(), Cell::Text(Some(v.to_string())))),
        },
    }
}

/// The names of the scenario's Γ coordinates: a joint's name, `name[k]` for a joint of
/// several.
fn coordinates(scenario: &Scenario) -> Vec<String> {
    scenario
        .model
        .model
        .joints()
        .iter()
        .flat_map(|j| match j.dof() {
            1 => vec![j.name.clone()],
            n => (0..n).map(|k| format!("{}[{k}]", j.name)).collect(),
        })
        .collect()
}

/// Every figure of `s` as columns (`docs/campaigns.md`); `coordinates` name the actuation
/// maxima.
fn figures(row: &mut Row, s: &Summary, coordinates: &[String]) {
    let opt = |x: Option<f64>| Cell::Float(x.unwrap_or(f64::NAN));
    let count = |n: u64| Cell::Int(i64::try_from(n).unwrap_or(i64::MAX));
    let mut push = |name: &str, cell: Cell| row.push((name.to_owned(), cell));
    push("simulated_time", Cell::Float(s.simulated_time));
    push("steps", count(s.steps));
    push("wall_time", Cell::Float(s.wall_time));
    push("real_time_factor", Cell::Float(s.real_time_factor));
    push("position_error_max", opt(s.position_error_max));
    push("position_error_final", opt(s.position_error_final));
    push("attitude_error_max", opt(s.attitude_error_max));
    push("attitude_error_final", opt(s.attitude_error_final));
    push("manipulability_min", opt(s.manipulability_min));
    push("task_sigma_min", opt(s.task_sigma_min));
    push("energy_drift", opt(s.energy_drift));
    push("momentum_drift", opt(s.momentum_drift));
    push("qp_clarabel", count(s.qp_clarabel));
    push("qp_fallbacks", count(s.qp_fallbacks));
    push("qp_relaxed", count(s.qp_relaxed));
    for (name, h) in &s.barrier_min {
        push(&format!("barrier_min.{name}"), Cell::Float(*h));
    }
    for (name, h) in &s.monitor_min {
        push(&format!("monitor_min.{name}"), Cell::Float(*h));
    }
    for (k, a) in s.actuation_max.iter().enumerate() {
        let name = coordinates.get(k).cloned().unwrap_or_else(|| k.to_string());
        push(&format!("actuation_max.{name}"), Cell::Float(*a));
    }
}
