//! Monte-Carlo campaigns (`docs/campaigns.md`): a base scenario, fixed overrides, parameter
//! distributions, a count and a seed, read from a campaign file; the runs they make
//! ([`sample::runs`]), each run one row of a table ([`row::run_one`]), the table written as
//! CSV ([`table`]). `smm campaign` runs them on the local cores, `pydq.Campaign` anywhere.
//!
//! ```
//! let text = r#"
//! scenario = "scenarios/tracking_cbf.toml"
//! count = 3
//! seed = 1
//! [set]
//! duration = 0.1
//! [parameters]
//! "control.tracker.allocation.barriers.w_T.condition.h_min" = { distribution = "log_uniform", low = 1e-3, high = 1e-2 }
//! "#;
//! let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
//! let c = smm::campaign::parse_campaign(text, "c.toml", root).unwrap();
//! let runs = c.runs();
//! assert_eq!(runs.len(), 3);
//! assert_eq!(runs[0].overrides[0].to_string(), "duration = 0.1");
//! ```

pub mod local;
pub mod row;
pub mod sample;
pub mod table;

use std::path::Path;

use thiserror::Error;
use toml::{Table, Value};

use crate::scenario::{Override, Scenario, ScenarioError, load_scenario};
pub use local::run_local;
pub use row::{Cell, Row, parameters as parameter_columns, run_one};
pub use sample::{Distribution, RunSpec, distribution, run_seed, runs};

/// Why a campaign file was refused.
#[derive(Debug, Error)]
pub enum CampaignError {
    /// The file could not be read.
    #[error("{path}: cannot read the campaign file: {error}")]
    Read {
        /// The path tried.
        path: String,
        /// What the operating system said.
        error: std::io::Error,
    },
    /// A key or value the format does not have.
    #[error("{origin}: {message}")]
    Invalid {
        /// The campaign file.
        origin: String,
        /// What.
        message: String,
    },
    /// Its scenario, or its fixed overrides, were refused.
    #[error("{origin}: {error}")]
    Scenario {
        /// The campaign file.
        origin: String,
        /// The scenario's error.
        error: Box<ScenarioError>,
    },
}

/// A campaign: `count` runs of each point of its grid parameters, of `scenario` with `fixed`
/// then `parameters` applied.
#[derive(Clone, Debug)]
pub struct Campaign {
    /// The campaign file's name.
    pub origin: String,
    /// The base scenario (`scenario`, relative to the campaign file).
    pub scenario: Scenario,
    /// `[set]`: the overrides every run applies, in order.
    pub fixed: Vec<Override>,
    /// `[parameters]`: the dotted keys and where their values come from, in order.
    pub parameters: Vec<(String, Distribution)>,
    /// Runs per grid point (`count`).
    pub count: usize,
    /// `seed`.
    pub seed: u64,
}

impl Campaign {
    /// The campaign's runs ([`sample::runs`]).
    pub fn runs(&self) -> Vec<RunSpec> {
        runs(&self.fixed, &self.parameters, self.count, self.seed)
    }
}

/// Reads the campaign file at `path`; its `scenario` is relative to the file's folder.
pub fn load_campaign(path: &Path) -> Result<Campaign, CampaignError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| CampaignError::Read {
        path: origin.clone(),
        error,
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    parse_campaign(&text, &origin, dir)
}

/// Parses a campaign's `text` (`origin` names it in errors; `dir` is where its `scenario`
/// path starts) and checks its scenario with the fixed overrides applied.
pub fn parse_campaign(text: &str, origin: &str, dir: &Path) -> Result<Campaign, CampaignError> {
    let invalid = |message: String| CampaignError::Invalid {
        origin: origin.to_owned(),
        message,
    };
    let mut root: Table = toml::from_str(text).map_err(|e| invalid(e.to_string()))?;
    const KEYS: [&str; 5] = ["scenario", "count", "seed", "set", "parameters"];
    if let Some(k) = root.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(invalid(format!(
            "unknown key `{k}`; a campaign has `scenario`, `count`, `seed`, `[set]` and `[parameters]`"
        )));
    }
    let path = match root.remove("scenario") {
        Some(Value::String(s)) => s,
        _ => {
            return Err(invalid(
                "`scenario` must be the path of a scenario file".into(),
            ));
        }
    };
    let count = match root.remove("count") {
        None => 1,
        Some(Value::Integer(n)) if n >= 1 => n as usize,
        Some(_) => return Err(invalid("`count` must be an integer ≥ 1".into())),
    };
    let seed = match root.remove("seed") {
        None => 0,
        Some(Value::Integer(n)) if n >= 0 => n as u64,
        Some(_) => return Err(invalid("`seed` must be an integer ≥ 0".into())),
    };
    let section = |v: Option<Value>, name: &str| match v {
        None => Ok(Table::new()),
        Some(Value::Table(t)) => Ok(t),
        Some(_) => Err(invalid(format!("`{name}` must be a table"))),
    };
    let mut fixed = Vec::new();
    leaves(section(root.remove("set"), "set")?, "", &mut |k, v| {
        fixed.push(Override::new(k, v));
        Ok(())
    })
    .map_err(&invalid)?;
    let parameters =
        parameters(&section(root.remove("parameters"), "parameters")?).map_err(&invalid)?;
    let scenario = load_scenario(&dir.join(&path)).map_err(|e| CampaignError::Scenario {
        origin: origin.to_owned(),
        error: Box::new(e),
    })?;
    // The fixed overrides are the same for every run: refused here rather than in each row.
    scenario
        .with_overrides(&fixed)
        .map_err(|e| CampaignError::Scenario {
            origin: origin.to_owned(),
            error: Box::new(e),
        })?;
    Ok(Campaign {
        origin: origin.to_owned(),
        scenario,
        fixed,
        parameters,
        count,
        seed,
    })
}

/// The parameters of a `[parameters]` table: each key (dotted, or nested tables) whose value
/// is a table with `distribution`.
pub fn parameters(table: &Table) -> Result<Vec<(String, Distribution)>, String> {
    let mut out = Vec::new();
    fn walk(t: &Table, prefix: &str, out: &mut Vec<(String, Distribution)>) -> Result<(), String> {
        for (k, v) in t {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                Value::Table(d) if d.contains_key("distribution") => {
                    out.push((key.clone(), distribution(&key, d)?));
                }
                Value::Table(d) => walk(d, &key, out)?,
                _ => {
                    return Err(format!(
                        "`{key}`: a parameter is a table with `distribution` (fixed values go in `[set]`)"
                    ));
                }
            }
        }
        Ok(())
    }
    walk(table, "", &mut out)?;
    Ok(out)
}

/// Calls `f` with the dotted key and value of every leaf of `table` (tables are walked into,
/// arrays are leaves).
fn leaves(
    table: Table,
    prefix: &str,
    f: &mut dyn FnMut(String, Value) -> Result<(), String>,
) -> Result<(), String> {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(t) => leaves(t, &key, f)?,
            v => f(key, v)?,
        }
    }
    Ok(())
}
