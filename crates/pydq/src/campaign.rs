//! What `pydq.campaign` and `pydq.Campaign` (`pydq/campaign.py`) run in Rust: the runs a
//! campaign file or a sampler makes (`smm::campaign`, the same draws as `smm campaign`), and one
//! run as one row, without the GIL.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use smm::campaign::{
    Cell, Row, RunSpec, load_campaign, parameter_columns, parameters, run_one, runs,
};
use smm::scenario::Override;
use toml::Value;

use crate::scenario::{PyScenario, overrides_arg, py_value, toml_value};
use crate::smm_err;

/// `row` as a dict.
fn row_dict<'py>(py: Python<'py>, row: &Row) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, cell) in row {
        match cell {
            Cell::Int(i) => d.set_item(name, i)?,
            Cell::UInt(u) => d.set_item(name, u)?,
            Cell::Float(x) => d.set_item(name, x)?,
            Cell::Text(t) => d.set_item(name, t)?,
        }
    }
    Ok(d)
}

/// A run as `(index, seed, [(key, value), …], {parameter column: value})`.
fn run_tuple<'py>(py: Python<'py>, spec: &RunSpec) -> PyResult<Bound<'py, PyTuple>> {
    let overrides = spec
        .overrides
        .iter()
        .map(|o| {
            PyTuple::new(
                py,
                [
                    o.key.clone().into_pyobject(py)?.into_any(),
                    py_value(py, &o.value)?,
                ],
            )
        })
        .collect::<PyResult<Vec<_>>>()?;
    let columns = row_dict(py, &parameter_columns(spec))?;
    PyTuple::new(
        py,
        [
            spec.index.into_pyobject(py)?.into_any(),
            spec.seed.into_pyobject(py)?.into_any(),
            PyList::new(py, overrides)?.into_any(),
            columns.into_any(),
        ],
    )
}

/// The runs of `fixed` overrides (a dict) and `parameters` (a dict `{key: distribution dict}`,
/// the campaign file's `[parameters]`), `count` per grid point, drawn from `seed`.
#[pyfunction]
fn _campaign_runs<'py>(
    py: Python<'py>,
    fixed: &Bound<'py, PyAny>,
    parameters_: &Bound<'py, PyAny>,
    count: usize,
    seed: u64,
) -> PyResult<Vec<Bound<'py, PyTuple>>> {
    let fixed = overrides_arg(fixed)?;
    let Value::Table(table) = toml_value(parameters_, "sampler")? else {
        return Err(pyo3::exceptions::PyTypeError::new_err(
            "sampler: expected a dict {\"dotted.key\": distribution}",
        ));
    };
    let params = parameters(&table).map_err(smm_err)?;
    if count == 0 {
        return Err(smm_err("count: at least 1 run"));
    }
    runs(&fixed, &params, count, seed)
        .iter()
        .map(|r| run_tuple(py, r))
        .collect()
}

/// The campaign file at `path`: `(base scenario, runs)` as `_campaign_runs` gives them.
#[pyfunction]
fn _campaign_load<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(PyScenario, Vec<Bound<'py, PyTuple>>)> {
    let c = load_campaign(&path).map_err(smm_err)?;
    let runs = c
        .runs()
        .iter()
        .map(|r| run_tuple(py, r))
        .collect::<PyResult<Vec<_>>>()?;
    Ok((
        PyScenario {
            scenario: c.scenario,
        },
        runs,
    ))
}

/// Runs `scenario` with `overrides` (`[(key, value), …]`) as run `index` with `seed`, logged
/// to `log` if given: its row as a dict (never raises for a refused or failed run: the row's
/// `outcome` and `error` say it). The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (scenario, overrides, index, seed, log = None))]
fn _campaign_run<'py>(
    py: Python<'py>,
    scenario: PyRef<'py, PyScenario>,
    overrides: &Bound<'py, PyList>,
    index: usize,
    seed: u64,
    log: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let overrides = overrides
        .iter()
        .map(|kv| {
            let (key, value): (String, Bound<'py, PyAny>) = kv.extract()?;
            let value = toml_value(&value, &key)?;
            Ok(Override::new(key, value))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let spec = RunSpec {
        index,
        seed,
        overrides,
    };
    let base = &scenario.scenario;
    let never = std::sync::atomic::AtomicBool::new(false);
    let row = py.detach(|| run_one(base, &spec, log.as_deref(), &never));
    row_dict(py, &row)
}

/// Adds the functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_campaign_runs, m)?)?;
    m.add_function(wrap_pyfunction!(_campaign_load, m)?)?;
    m.add_function(wrap_pyfunction!(_campaign_run, m)?)?;
    Ok(())
}
