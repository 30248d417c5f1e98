//! `pydq.Scenario`: a scenario as a value (`docs/scenarios.md`): read from a file, TOML text or
//! a dict, written back to TOML or a dict, overridden by dotted keys, carrying its model, and
//! pickled with everything it needs (its text, its folder and its model's text), so that a
//! worker elsewhere rebuilds it without reading a file.

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use smm::run::initial_state;
use smm::scenario::{Override, Scenario, load_scenario, parse_scenario, parse_scenario_with_model};
use toml::{Table, Value};

use crate::arrays::out1;
use crate::model::PyModel;
use crate::smm_err;

/// A validated scenario (`docs/scenarios.md`) with its model.
#[pyclass(name = "Scenario", module = "pydq", frozen)]
pub struct PyScenario {
    /// The scenario.
    pub scenario: Scenario,
}

/// A Python value as a TOML value: bool, int, float (numpy scalars and arrays included), str,
/// list or tuple, dict with str keys; `what` names it in errors.
pub fn toml_value(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Value> {
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Boolean(b.is_true()));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = Table::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!("{what}: a key of a table must be a str, got {k}"))
            })?;
            let value = toml_value(&v, &format!("{what}.{key}"))?;
            t.insert(key, value);
        }
        return Ok(Value::Table(t));
    }
    if obj.cast::<PyInt>().is_ok() {
        let i: i64 = obj.extract().map_err(|_| {
            PyTypeError::new_err(format!("{what}: the integer {obj} is beyond 64 bits"))
        })?;
        return Ok(Value::Integer(i));
    }
    if obj.cast::<PyFloat>().is_ok() {
        return Ok(Value::Float(obj.extract()?));
    }
    // numpy: scalars and arrays become Python's own values.
    if obj.hasattr("dtype")? && obj.hasattr("tolist")? {
        return toml_value(&obj.call_method0("tolist")?, what);
    }
    if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        let items = obj
            .try_iter()?
            .enumerate()
            .map(|(k, item)| toml_value(&item?, &format!("{what}[{k}]")))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(Value::Array(items));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: a {} has no TOML value (numbers, str, bool, lists and dicts have)",
        obj.get_type().name()?
    )))
}

/// A TOML value as a Python value (a date-time as its text).
pub fn py_value<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        Value::Float(f) => f.into_pyobject(py)?.into_any(),
        Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let items = items
                .iter()
                .map(|v| py_value(py, v))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, v) in t {
                d.set_item(k, py_value(py, v)?)?;
            }
            d.into_any()
        }
    })
}

/// The overrides of a dict `{dotted key: value}`, in its order.
pub fn overrides_arg(overrides: &Bound<'_, PyAny>) -> PyResult<Vec<Override>> {
    let d = overrides
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("overrides: expected a dict {\"dotted.key\": value}"))?;
    d.iter()
        .map(|(k, v)| {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!("overrides: a key must be a str, got {k}"))
            })?;
            let value = toml_value(&v, &key)?;
            Ok(Override::new(key, value))
        })
        .collect()
}

/// The folder a scenario's relative paths start from: `base_dir`, or the working directory.
fn dir_arg(base_dir: Option<PathBuf>) -> PathBuf {
    base_dir.unwrap_or_else(|| PathBuf::from("."))
}

impl PyScenario {
    /// The scenario of `text`, with `model` if given, else the model its `model` names.
    fn parse(text: &str, origin: &str, dir: &Path, model: Option<&PyModel>) -> PyResult<Self> {
        let scenario = match model {
            Some(m) => parse_scenario_with_model(text, origin, dir, m.file.clone()),
            None => parse_scenario(text, origin, dir),
        }
        .map_err(smm_err)?;
        Ok(Self { scenario })
    }

    /// The scenario `obj` stands for: a `Scenario`, or the path of a scenario file.
    pub fn from_arg(obj: &Bound<'_, PyAny>) -> PyResult<Scenario> {
        if let Ok(s) = obj.cast::<PyScenario>() {
            return Ok(s.get().scenario.clone());
        }
        let path: PathBuf = obj.extract().map_err(|_| {
            PyTypeError::new_err(
                "scenario: expected a pydq.Scenario or the path of a scenario file",
            )
        })?;
        load_scenario(&path).map_err(smm_err)
    }
}

#[pymethods]
impl PyScenario {
    /// Reads a scenario file; its `model` is relative to the file's folder.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let scenario = load_scenario(&path).map_err(smm_err)?;
        Ok(Self { scenario })
    }

    /// A scenario from TOML `text`; `base_dir` (default: the working directory) is the folder
    /// its `model` path starts from, `origin` names it in errors, and `model` (a `pydq.Model`)
    /// is its model instead of the file `model` names.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None, origin = "<string>", model = None))]
    fn from_toml(
        text: &str,
        base_dir: Option<PathBuf>,
        origin: &str,
        model: Option<PyRef<'_, PyModel>>,
    ) -> PyResult<Self> {
        Self::parse(text, origin, &dir_arg(base_dir), model.as_deref())
    }

    /// A scenario from a dict laid out as the file (`to_dict()`'s); as `from_toml` otherwise.
    /// With a `model`, the dict may leave out its `model` key.
    #[staticmethod]
    #[pyo3(signature = (d, base_dir = None, origin = "<dict>", model = None))]
    fn from_dict(
        d: &Bound<'_, PyAny>,
        base_dir: Option<PathBuf>,
        origin: &str,
        model: Option<PyRef<'_, PyModel>>,
    ) -> PyResult<Self> {
        let Value::Table(mut table) = toml_value(d, "scenario")? else {
            return Err(PyTypeError::new_err("scenario: expected a dict"));
        };
        if let Some(m) = &model {
            table
                .entry("model")
                .or_insert_with(|| Value::String(format!("<pydq.Model {}>", m.file.name)));
        }
        let text = toml::to_string(&table).map_err(smm_err)?;
        Self::parse(&text, origin, &dir_arg(base_dir), model.as_deref())
    }

    /// The scenario as TOML: the file's text, or the text its overrides made.
    fn to_toml(&self) -> &str {
        self.scenario.to_toml()
    }

    /// The scenario as a dict laid out as the file.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let table: Table = toml::from_str(self.scenario.to_toml()).map_err(smm_err)?;
        py_value(py, &Value::Table(table))
    }

    /// This scenario with `overrides`, a dict `{"dotted.key": value}` applied in order
    /// (`"duration"`, `"control.tracker.end_effector_gains.k"`, barriers by name:
    /// `"control.tracker.allocation.barriers.w_T.condition.h_min"`); values are TOML values
    /// (numbers, numpy scalars, str, bool, lists, dicts). Refused as in a file: an unknown key
    /// with the valid ones listed, a wrong type or range with the file's message (`SmmError`).
    fn with_overrides(&self, overrides: &Bound<'_, PyAny>) -> PyResult<Self> {
        let overrides = overrides_arg(overrides)?;
        let scenario = self.scenario.with_overrides(&overrides).map_err(smm_err)?;
        Ok(Self { scenario })
    }

    /// This scenario with `model` (a `pydq.Model`) as its model.
    fn with_model(&self, model: PyRef<'_, PyModel>) -> PyResult<Self> {
        let s = &self.scenario;
        Self::parse(&s.source, &s.origin, &s.dir, Some(&model))
    }

    /// `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }

    /// `description`.
    #[getter]
    fn description(&self) -> &str {
        &self.scenario.description
    }

    /// Simulated time [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.scenario.duration
    }

    /// Where it came from (the path, or the `origin` given).
    #[getter]
    fn origin(&self) -> &str {
        &self.scenario.origin
    }

    /// The folder its relative `model` path starts from.
    #[getter]
    fn base_dir(&self) -> PathBuf {
        self.scenario.dir.clone()
    }

    /// Its model, as a `pydq.Model`.
    #[getter]
    fn model(&self) -> PyModel {
        PyModel::new(self.scenario.model.clone())
    }

    /// The simulated plant's model, as a `pydq.Model`: `model` with the mass properties of
    /// `[[plant.perturbation]]`, or `model` itself without perturbation.
    #[getter]
    fn plant_model(&self) -> PyModel {
        PyModel::new(self.scenario.plant_model().clone())
    }

    /// The controller's model, as a `pydq.Model`: `[control] model` if given, else `model`
    /// (never the perturbed plant's).
    #[getter]
    fn controller_model(&self) -> PyModel {
        PyModel::new(self.scenario.controller_model().clone())
    }

    /// The state x(0) (2.97) its run starts from, of `plant_model`: `[initial]`'s base pose
    /// and velocity (carried to a perturbed plant's centre of mass), Γ and Γ̇ (a coupled
    /// joint's from its leader's), every body's velocity from (5.6).
    #[getter]
    fn initial_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, initial_state(&self.scenario).x.as_slice())
    }

    /// Equal scenarios have the same text, folder, origin and model text.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyScenario>().is_ok_and(|o| {
            let (a, b) = (&self.scenario, &o.get().scenario);
            (&a.source, &a.dir, &a.origin, &a.model.source)
                == (&b.source, &b.dir, &b.origin, &b.model.source)
        })
    }

    /// Pickled as its text, origin, folder and model text: rebuilt without reading a file.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let s = &self.scenario;
        let restore = py.import("pydq._restore")?.getattr("scenario")?;
        let state = (
            s.source.as_str(),
            s.origin.as_str(),
            s.dir.clone(),
            s.model.source.as_str(),
            s.model.origin.as_str(),
        );
        PyTuple::new(py, [restore, state.into_pyobject(py)?.into_any()])
    }

    /// The scenario of `__reduce__`'s state.
    #[staticmethod]
    fn _from_state(
        text: &str,
        origin: &str,
        dir: PathBuf,
        model_text: &str,
        model_origin: &str,
    ) -> PyResult<Self> {
        let model = crate::model::model_from_source(model_text, model_origin)?;
        let scenario = parse_scenario_with_model(text, origin, &dir, model).map_err(smm_err)?;
        Ok(Self { scenario })
    }

    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, duration={}, model={:?})",
            self.scenario.name, self.scenario.duration, self.scenario.model.name
        )
    }
}

/// Adds the class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()
}
