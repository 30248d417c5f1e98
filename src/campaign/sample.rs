//! The parameters of a campaign's runs: distributions over override values (uniform, normal,
//! log-uniform, choice, grid), drawn from a seed so that run `i` of a campaign gets the same
//! values whichever process draws them, in whatever order (`docs/campaigns.md`).

use toml::{Table, Value};

use crate::scenario::Override;

/// Where a parameter's values come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Distribution {
    /// Uniform on `[low, high)`, per component when the bounds are arrays.
    Uniform {
        /// Lower bounds.
        low: Vec<f64>,
        /// Upper bounds.
        high: Vec<f64>,
        /// Whether the bounds were arrays (the values are then arrays).
        array: bool,
    },
    /// Normal with `mean` and standard deviation `std`, per component.
    Normal {
        /// Means.
        mean: Vec<f64>,
        /// Standard deviations, ≥ 0.
        std: Vec<f64>,
        /// Whether the values are arrays.
        array: bool,
    },
    /// `exp` of a uniform on `[ln low, ln high)`, per component; bounds > 0.
    LogUniform {
        /// Lower bounds, > 0.
        low: Vec<f64>,
        /// Upper bounds, > 0.
        high: Vec<f64>,
        /// Whether the values are arrays.
        array: bool,
    },
    /// One of `values`, each as likely.
    Choice(Vec<Value>),
    /// Every one of `values` in turn: the grid parameters' product is run `count` times.
    Grid(Vec<Value>),
}

/// One run of a campaign: its index, its seed and the overrides it applies.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// From 0, in the campaign's order.
    pub index: usize,
    /// The seed of its random draws (from the campaign's seed and the index).
    pub seed: u64,
    /// The campaign's fixed overrides, then its parameters, in the file's order.
    pub overrides: Vec<Override>,
}

/// The distribution of a parameter table (`{ distribution = "uniform", low = …, high = … }`,
/// `docs/campaigns.md`); `key` names it in errors.
pub fn distribution(key: &str, table: &Table) -> Result<Distribution, String> {
    let kind = table
        .get("distribution")
        .and_then(Value::as_str)
        .ok_or_else(|| {
            format!("`{key}`: a parameter needs `distribution` = \"uniform\", \"normal\", \"log_uniform\", \"choice\" or \"grid\"")
        })?;
    let allowed: &[&str] = match kind {
        "uniform" | "log_uniform" => &["distribution", "low", "high"],
        "normal" => &["distribution", "mean", "std"],
        "choice" | "grid" => &["distribution", "values"],
        other => {
            return Err(format!(
                "`{key}`: unknown distribution `{other}`; expected \"uniform\", \"normal\", \"log_uniform\", \"choice\" or \"grid\""
            ));
        }
    };
    if let Some(extra) = table.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(format!(
            "`{key}`: `{extra}` is not a key of a `{kind}` distribution (its keys: {})",
            allowed[1..].join(", ")
        ));
    }
    let numbers = |name: &str| -> Result<(Vec<f64>, bool), String> {
        let v = table
            .get(name)
            .ok_or_else(|| format!("`{key}`: a `{kind}` distribution needs `{name}`"))?;
        let number = |v: &Value| match v {
            Value::Integer(i) => Some(*i as f64),
            Value::Float(f) if f.is_finite() => Some(*f),
            _ => None,
        };
        let bad = || format!("`{key}`: `{name}` must be a finite number or an array of them");
        match v {
            Value::Array(items) if !items.is_empty() => {
                let xs = items.iter().map(number).collect::<Option<Vec<_>>>();
                Ok((xs.ok_or_else(bad)?, true))
            }
            v => Ok((vec![number(v).ok_or_else(bad)?], false)),
        }
    };
    let pair = |a: &str, b: &str| -> Result<(Vec<f64>, Vec<f64>, bool), String> {
        let ((x, ax), (y, ay)) = (numbers(a)?, numbers(b)?);
        if ax != ay || x.len() != y.len() {
            return Err(format!(
                "`{key}`: `{a}` and `{b}` must both be numbers or arrays of one length"
            ));
        }
        Ok((x, y, ax))
    };
    let values = || -> Result<Vec<Value>, String> {
        match table.get("values") {
            Some(Value::Array(items)) if !items.is_empty() => Ok(items.clone()),
            _ => Err(format!("`{key}`: `values` must be a non-empty array")),
        }
    };
    Ok(match kind {
        "uniform" => {
            let (low, high, array) = pair("low", "high")?;
            if low.iter().zip(&high).any(|(l, h)| l > h) {
                return Err(format!("`{key}`: `low` must not exceed `high`"));
            }
            Distribution::Uniform { low, high, array }
        }
        "log_uniform" => {
            let (low, high, array) = pair("low", "high")?;
            if low.iter().zip(&high).any(|(l, h)| !(*l > 0.0 && l <= h)) {
                return Err(format!(
                    "`{key}`: a log-uniform distribution needs 0 < `low` ≤ `high`"
                ));
            }
            Distribution::LogUniform { low, high, array }
        }
        "normal" => {
            let (mean, std, array) = pair("mean", "std")?;
            if std.iter().any(|s| *s < 0.0) {
                return Err(format!("`{key}`: `std` must not be negative"));
            }
            Distribution::Normal { mean, std, array }
        }
        "choice" => Distribution::Choice(values()?),
        _ => Distribution::Grid(values()?),
    })
}

/// The runs of a campaign: the grid parameters' product (one point if there are none), each
/// point `count` times, the random parameters drawn for each run from its own seed
/// ([`run_seed`]); `fixed` overrides come first in every run.
pub fn runs(
    fixed: &[Override],
    parameters: &[(String, Distribution)],
    count: usize,
    seed: u64,
) -> Vec<RunSpec> {
    let grids: Vec<(&str, &[Value])> = parameters
        .iter()
        .filter_map(|(k, d)| match d {
            Distribution::Grid(v) => Some((k.as_str(), v.as_slice())),
            _ => None,
        })
        .collect();
    let points: usize = grids.iter().map(|(_, v)| v.len()).product();
    (0..points * count)
        .map(|index| {
            let seed = run_seed(seed, index as u64);
            let mut rng = SplitMix64(seed);
            // The grid point: the last grid parameter varies fastest.
            let mut point = index / count;
            let mut at = vec![0; grids.len()];
            for (k, (_, values)) in grids.iter().enumerate().rev() {
                at[k] = point % values.len();
                point /= values.len();
            }
            let mut overrides = fixed.to_vec();
            let mut grid = 0;
            for (key, d) in parameters {
                let value = match d {
                    Distribution::Grid(values) => {
                        grid += 1;
                        values[at[grid - 1]].clone()
                    }
                    d => draw(d, &mut rng),
                };
                overrides.push(Override::new(key.clone(), value));
            }
            RunSpec {
                index,
                seed,
                overrides,
            }
        })
        .collect()
}

/// The seed of run `index` of a campaign seeded with `seed`: SplitMix64's output at a state
/// that mixes both, so neighbouring runs' streams are unrelated.
pub fn run_seed(seed: u64, index: u64) -> u64 {
    SplitMix64(seed ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03)).next_u64()
}

/// A value of `d` (not a grid), drawn from `rng`.
fn draw(d: &Distribution, rng: &mut SplitMix64) -> Value {
    let value = |xs: Vec<f64>, array: bool| {
        if array {
            Value::Array(xs.into_iter().map(Value::Float).collect())
        } else {
            Value::Float(xs[0])
        }
    };
    match d {
        Distribution::Uniform { low, high, array } => value(
            low.iter()
                .zip(high)
                .map(|(l, h)| l + (h - l) * rng.unit())
                .collect(),
            *array,
        ),
        Distribution::LogUniform { low, high, array } => value(
            low.iter()
                .zip(high)
                .map(|(l, h)| (l.ln() + (h.ln() - l.ln()) * rng.unit()).exp())
                .collect(),
            *array,
        ),
        Distribution::Normal { mean, std, array } => value(
            mean.iter()
                .zip(std)
                .map(|(m, s)| m + s * rng.standard_normal())
                .collect(),
            *array,
        ),
        Distribution::Choice(values) => {
            let k = (rng.unit() * values.len() as f64) as usize;
            values[k.min(values.len() - 1)].clone()
        }
        Distribution::Grid(values) => values[0].clone(),
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): a 64-bit generator that is a few lines, so the draws
/// are the same in every language that runs them.
struct SplitMix64(u64);

impl SplitMix64 {
    /// The next 64 random bits.
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on `[0, 1)`: the top 53 bits.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal, by Box–Muller (one of the pair).
    fn standard_normal(&mut self) -> f64 {
        let u1 = 1.0 - self.unit(); // (0, 1]: ln is finite
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (core::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> Table {
        toml::from_str(text).unwrap()
    }

    /// SplitMix64's published first output for the seed 0.
    #[test]
    fn splitmix_matches_its_reference() {
        assert_eq!(SplitMix64(0).next_u64(), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn draws_stay_in_their_bounds_and_grids_multiply() {
        let params = vec![
            (
                "a".to_owned(),
                distribution("a", &table("distribution = \"uniform\"\nlow = 1\nhigh = 2")).unwrap(),
            ),
            (
                "b".to_owned(),
                distribution(
                    "b",
                    &table("distribution = \"log_uniform\"\nlow = [1e-3, 1]\nhigh = [1e-2, 1]"),
                )
                .unwrap(),
            ),
            (
                "g".to_owned(),
                distribution("g", &table("distribution = \"grid\"\nvalues = [1, 2, 3]")).unwrap(),
            ),
        ];
        let runs = runs(&[], &params, 4, 7);
        assert_eq!(runs.len(), 12);
        let mut grid = Vec::new();
        for r in &runs {
            let a = r.overrides[0].value.as_float().unwrap();
            assert!((1.0..2.0).contains(&a));
            let b = r.overrides[1].value.as_array().unwrap();
            let b0 = b[0].as_float().unwrap();
            assert!((1e-3..1e-2).contains(&b0) && b[1].as_float() == Some(1.0));
            grid.push(r.overrides[2].value.as_integer().unwrap());
        }
        assert_eq!(grid, [1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3]);
        // A run's values depend on the seed and its index only.
        assert_eq!(super::runs(&[], &params, 4, 7), runs);
        assert_ne!(super::runs(&[], &params, 4, 8)[0], runs[0]);
    }

    #[test]
    fn bad_distributions_are_refused() {
        for (text, needle) in [
            (
                "distribution = \"uniform\"\nlow = 2\nhigh = 1",
                "must not exceed",
            ),
            (
                "distribution = \"log_uniform\"\nlow = 0\nhigh = 1",
                "0 < `low`",
            ),
            ("distribution = \"normal\"\nmean = 0\nstd = -1", "negative"),
            (
                "distribution = \"normal\"\nmean = 0\nsd = 1",
                "`sd` is not a key",
            ),
            ("distribution = \"beta\"", "unknown distribution"),
            ("distribution = \"choice\"\nvalues = []", "non-empty"),
            (
                "distribution = \"uniform\"\nlow = [0, 1]\nhigh = 1",
                "one length",
            ),
        ] {
            let e = distribution("k", &table(text)).unwrap_err();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}
