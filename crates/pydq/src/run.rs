//! `pydq.simulate`, `pydq.read_mcap` and `pydq.Run`: a run's samples as numpy arrays, one row
//! per log instant, whether they come from the runner or from an MCAP log (`docs/mcap.md`).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use dq::{DualQuaternion, Quaternion};
use nalgebra::Vector3;
use numpy::IntoPyArray;
use numpy::PyArray1;
use numpy::ndarray::{ArrayD, IxDyn};
use pyo3::exceptions::{PyAttributeError, PyKeyError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyTuple};
use serde_json::Value;
use smm::log::read_log;
use smm::sample::Sample;
use smm::summary::Summary;

use crate::{Error, smm_err};

/// Columns of numbers and of text, one row per instant; rows where a channel had no data are
/// NaN (numbers) or `None` (text).
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Columns {
    /// The instants \[s\].
    pub t: Vec<f64>,
    /// Per numeric field: the shape of one row, and the values of every row so far (C order).
    pub numbers: BTreeMap<String, (Vec<usize>, Vec<f64>)>,
    /// Per text field: one entry per row.
    pub texts: BTreeMap<String, Vec<Option<String>>>,
    /// The QP's barrier names, row order, when a QP ran.
    pub barrier_names: Vec<String>,
    /// The bodies' names (the rows of `body_poses`), when known.
    pub body_names: Vec<String>,
    /// The joints' names (the rows of `joint_frame_poses`), when known.
    pub joint_names: Vec<String>,
    /// The names of Γ's coordinates (the columns of `gamma`, `gamma_dot`, `joint_actuation`):
    /// a joint's name, or `name[k]` for a joint of several coordinates; empty when unknown.
    pub coordinate_names: Vec<String>,
}

impl Columns {
    /// Empty columns with the names of `model`'s bodies, joints and coordinates.
    pub fn named(model: &smm_dynamics::Model) -> Self {
        let joints = model.joints();
        Self {
            body_names: model.bodies().iter().map(|b| b.name.clone()).collect(),
            joint_names: joints.iter().map(|j| j.name.clone()).collect(),
            coordinate_names: joints
                .iter()
                .flat_map(|j| match j.dof() {
                    1 => vec![j.name.clone()],
                    n => (0..n).map(|k| format!("{}[{k}]", j.name)).collect(),
                })
                .collect(),
            ..Self::default()
        }
    }
}

impl Columns {
    /// Appends an instant; its fields follow with `row = t.len() − 1`.
    pub fn push_time(&mut self, t: f64) -> usize {
        self.t.push(t);
        self.t.len() - 1
    }

    /// Sets field `name` (one row of `shape`) at `row`, padding earlier missing rows with NaN.
    /// A row whose shape differs from the field's first is refused.
    pub fn number(
        &mut self,
        name: &str,
        row: usize,
        shape: &[usize],
        values: &[f64],
    ) -> Result<(), Error> {
        let size: usize = shape.iter().product();
        if values.len() != size {
            return Err(Error(format!(
                "{name}: {} values for shape {shape:?}",
                values.len()
            )));
        }
        let entry = self
            .numbers
            .entry(name.to_owned())
            .or_insert_with(|| (shape.to_vec(), Vec::new()));
        if entry.0 != shape {
            return Err(Error(format!(
                "{name}: row {row} has shape {shape:?}, earlier rows {:?}",
                entry.0
            )));
        }
        entry.1.resize(row * size, f64::NAN);
        entry.1.extend_from_slice(values);
        Ok(())
    }

    /// Sets text field `name` at `row`.
    pub fn text(&mut self, name: &str, row: usize, value: &str) {
        let entry = self.texts.entry(name.to_owned()).or_default();
        entry.resize(row, None);
        entry.push(Some(value.to_owned()));
    }

    /// Pads every field to the number of instants.
    pub fn finish(&mut self) {
        let rows = self.t.len();
        for (shape, data) in self.numbers.values_mut() {
            data.resize(rows * shape.iter().product::<usize>(), f64::NAN);
        }
        for v in self.texts.values_mut() {
            v.resize(rows, None);
        }
    }

    /// Adds one runner sample as a row.
    pub fn push_sample(&mut self, s: &Sample) -> Result<(), Error> {
        let k = self.push_time(s.t);
        let d = s.gamma.len();
        self.number("gamma", k, &[d], &s.gamma)?;
        self.number("gamma_dot", k, &[d], &s.gamma_dot)?;
        self.number(
            "joint_actuation",
            k,
            &[s.joint_actuation.len()],
            &s.joint_actuation,
        )?;
        self.number("base_wrench", k, &[6], &s.base_wrench)?;
        self.number("reactions", k, &[s.reactions.len()], &s.reactions)?;
        let poses: Vec<f64> = s
            .body_poses
            .iter()
            .flat_map(|q| q.to_vec8().iter().copied().collect::<Vec<_>>())
            .collect();
        self.number("body_poses", k, &[s.body_poses.len(), 8], &poses)?;
        let frames: Vec<f64> = s
            .joint_frame_poses
            .iter()
            .flat_map(|q| q.to_vec8().iter().copied().collect::<Vec<_>>())
            .collect();
        self.number(
            "joint_frame_poses",
            k,
            &[s.joint_frame_poses.len(), 8],
            &frames,
        )?;
        self.number("kinetic_energy", k, &[], &[s.kinetic_energy])?;
        self.number("dual_momentum", k, &[8], &s.dual_momentum)?;
        self.number("center_of_mass", k, &[3], &s.center_of_mass)?;
        self.number("manipulability", k, &[], &[s.manipulability])?;
        if let Some(tr) = &s.tracking {
            self.number("dual_pose_error", k, &[2, 8], &tr.dual_pose_error.concat())?;
            self.number(
                "dual_velocity_error",
                k,
                &[2, 8],
                &tr.dual_velocity_error.concat(),
            )?;
            self.number("position_error", k, &[2], &tr.position_error)?;
            self.number("attitude_error", k, &[2], &tr.attitude_error)?;
            self.number("lyapunov", k, &[], &[tr.lyapunov])?;
        }
        if !s.barriers.is_empty() {
            if self.barrier_names.is_empty() {
                self.barrier_names = s.barriers.iter().map(|b| b.name.clone()).collect();
            }
            let h: Vec<f64> = s.barriers.iter().map(|b| b.h).collect();
            let value: Vec<f64> = s.barriers.iter().map(|b| b.value).collect();
            self.number("barrier_h", k, &[h.len()], &h)?;
            self.number("barrier_value", k, &[value.len()], &value)?;
        }
        if let Some(qp) = &s.qp {
            self.text("qp_status", k, &qp.status);
            self.text("qp_source", k, &qp.source);
            self.number("qp_iterations", k, &[], &[f64::from(qp.iterations)])?;
            self.number("qp_delta", k, &[], &[qp.delta])?;
            self.number("qp_solve_time_us", k, &[], &[qp.solve_time_us])?;
        }
        if let Some(p) = s.phase {
            self.text("phase", k, p);
        }
        Ok(())
    }

    /// The rows of an MCAP log's messages, aligned on their log times.
    pub fn from_messages(messages: &BTreeMap<String, Vec<(u64, Value)>>) -> Result<Self, Error> {
        let mut times: Vec<u64> = messages
            .iter()
            .filter(|(topic, _)| topic.as_str() != "/summary")
            .flat_map(|(_, m)| m.iter().map(|(t, _)| *t))
            .collect();
        times.sort_unstable();
        times.dedup();
        let mut c = Self::default();
        let mut row_of = BTreeMap::new();
        for (k, &ns) in times.iter().enumerate() {
            row_of.insert(ns, k);
            c.t.push(ns as f64 * 1e-9);
        }
        for (topic, msgs) in messages {
            for (ns, v) in msgs {
                let Some(&k) = row_of.get(ns) else { continue };
                if let Some(t) = v.get("t").and_then(Value::as_f64) {
                    c.t[k] = t;
                }
                c.push_message(topic, k, v)
                    .map_err(|e| Error(format!("{topic} at {ns} ns: {e}")))?;
            }
        }
        Ok(c)
    }

    fn push_message(&mut self, topic: &str, k: usize, v: &Value) -> Result<(), Error> {
        let field = |name: &str| -> Result<&Value, Error> {
            v.get(name)
                .ok_or_else(|| Error(format!("no field `{name}`")))
        };
        let copy = |c: &mut Self, out: &str, name: &str| -> Result<(), Error> {
            let (shape, values) = flatten(field(name)?)?;
            c.number(out, k, &shape, &values)
        };
        match topic {
            "/joints" => {
                copy(self, "gamma", "gamma")?;
                copy(self, "gamma_dot", "gamma_dot")?;
            }
            "/actuation" => {
                copy(self, "joint_actuation", "joint_actuation")?;
                copy(self, "base_wrench", "base_wrench")?;
            }
            "/reactions" => copy(self, "reactions", "reactions")?,
            "/energy" => {
                copy(self, "kinetic_energy", "kinetic_energy")?;
                copy(self, "dual_momentum", "dual_momentum")?;
                copy(self, "center_of_mass", "center_of_mass")?;
            }
            "/manipulability" => copy(self, "manipulability", "manipulability")?,
            "/tracking" => {
                for (out, name) in [
                    ("dual_pose_error", "dual_pose_error"),
                    ("dual_velocity_error", "dual_velocity_error"),
                    ("position_error", "position_error"),
                    ("attitude_error", "attitude_error"),
                ] {
                    let (s0, mut v0) = flatten(field(&format!("{name}_0"))?)?;
                    let (_, v1) = flatten(field(&format!("{name}_1"))?)?;
                    v0.extend(v1);
                    let mut shape = vec![2];
                    shape.extend(s0);
                    self.number(out, k, &shape, &v0)?;
                }
                copy(self, "lyapunov", "lyapunov")?;
            }
            "/barriers" => {
                if self.barrier_names.is_empty() {
                    self.barrier_names = strings(field("names")?)?;
                }
                copy(self, "barrier_h", "h")?;
                copy(self, "barrier_value", "value")?;
            }
            "/qp" => {
                self.text(
                    "qp_status",
                    k,
                    field("status")?.as_str().unwrap_or_default(),
                );
                self.text(
                    "qp_source",
                    k,
                    field("source")?.as_str().unwrap_or_default(),
                );
                copy(self, "qp_iterations", "iterations")?;
                copy(self, "qp_delta", "delta")?;
                copy(self, "qp_solve_time_us", "solve_time_us")?;
            }
            "/phase" => self.text("phase", k, field("phase")?.as_str().unwrap_or_default()),
            "/tf" => {
                let transforms = field("transforms")?
                    .as_array()
                    .ok_or_else(|| Error("`transforms` is not an array".into()))?;
                let poses = inertial_poses(transforms)?;
                // Bodies first (N), then joint frames (N − 1).
                let n = poses.len().div_ceil(2);
                if self.body_names.is_empty() {
                    // The frame ids are the names, prefixed by `body/` or `joint/` where a
                    // body and a joint (or `world`) share one (`smm::log`'s frame ids).
                    let ids = |range: core::ops::Range<usize>, prefix: &str| -> Vec<String> {
                        transforms[range]
                            .iter()
                            .map(|tf| {
                                let mut id = tf
                                    .get("child_frame_id")
                                    .and_then(Value::as_str)
                                    .unwrap_or_default();
                                while let Some(rest) = id.strip_prefix(prefix) {
                                    id = rest;
                                }
                                id.to_owned()
                            })
                            .collect()
                    };
                    self.body_names = ids(0..n, "body/");
                    self.joint_names = ids(n..transforms.len(), "joint/");
                }
                let flat = |p: &[DualQuaternion]| -> Vec<f64> {
                    p.iter()
                        .flat_map(|q| q.to_vec8().iter().copied().collect::<Vec<_>>())
                        .collect()
                };
                self.number("body_poses", k, &[n, 8], &flat(&poses[..n]))?;
                self.number(
                    "joint_frame_poses",
                    k,
                    &[poses.len() - n, 8],
                    &flat(&poses[n..]),
                )?;
            }
            _ => {}
        }
        Ok(())
    }
}

/// A JSON number or (nested) array of numbers: its shape and values.
fn flatten(v: &Value) -> Result<(Vec<usize>, Vec<f64>), Error> {
    match v {
        Value::Number(n) => Ok((vec![], vec![n.as_f64().unwrap_or(f64::NAN)])),
        Value::Array(items) => {
            let mut values = Vec::new();
            let mut inner: Option<Vec<usize>> = None;
            for item in items {
                let (s, vals) = flatten(item)?;
                if inner.get_or_insert_with(|| s.clone()) != &s {
                    return Err(Error("ragged array".into()));
                }
                values.extend(vals);
            }
            let mut shape = vec![items.len()];
            shape.extend(inner.unwrap_or_default());
            Ok((shape, values))
        }
        other => Err(Error(format!("expected numbers, got {other}"))),
    }
}

fn strings(v: &Value) -> Result<Vec<String>, Error> {
    v.as_array()
        .ok_or_else(|| Error("expected an array of strings".into()))?
        .iter()
        .map(|s| {
            s.as_str()
                .map(str::to_owned)
                .ok_or_else(|| Error("expected a string".into()))
        })
        .collect()
}

/// The pose `q + ε ½ r q` of a `foxglove.Transform`.
/// Every transform's frame in the inertial frame `world`: each composed with its parent's
/// (`/tf` holds the kinematic tree, each frame in its parent's; logs from before held every
/// frame in `world`). Refuses a parent that is not in the message, and a cycle.
fn inertial_poses(transforms: &[Value]) -> Result<Vec<DualQuaternion>, Error> {
    let id = |tf: &Value, key: &str| -> Result<String, Error> {
        tf.get(key)
            .and_then(Value::as_str)
            .map(str::to_owned)
            .ok_or_else(|| Error(format!("transform without `{key}`")))
    };
    let relative = transforms
        .iter()
        .map(transform_pose)
        .collect::<Result<Vec<_>, _>>()?;
    let children = transforms
        .iter()
        .map(|tf| id(tf, "child_frame_id"))
        .collect::<Result<Vec<_>, _>>()?;
    let parents = transforms
        .iter()
        .map(|tf| id(tf, "parent_frame_id"))
        .collect::<Result<Vec<_>, _>>()?;
    let mut inertial: Vec<Option<DualQuaternion>> = vec![None; transforms.len()];
    // Each pass places the frames whose parent is placed; a tree of N frames needs ≤ N passes.
    for _ in 0..transforms.len() {
        let mut progressed = false;
        for k in 0..transforms.len() {
            if inertial[k].is_some() {
                continue;
            }
            let parent = if parents[k] == "world" {
                Some(DualQuaternion::IDENTITY)
            } else {
                let p = children
                    .iter()
                    .position(|c| *c == parents[k])
                    .ok_or_else(|| {
                        Error(format!(
                            "transform of `{}`: no frame `{}`",
                            children[k], parents[k]
                        ))
                    })?;
                inertial[p]
            };
            if let Some(parent) = parent {
                inertial[k] = Some(parent * relative[k]);
                progressed = true;
            }
        }
        if !progressed {
            break;
        }
    }
    inertial
        .into_iter()
        .zip(&children)
        .map(|(q, c)| {
            q.ok_or_else(|| Error(format!("transform of `{c}`: its parents form a cycle")))
        })
        .collect()
}

fn transform_pose(tf: &Value) -> Result<DualQuaternion, Error> {
    let num = |obj: &Value, key: &str| -> Result<f64, Error> {
        obj.get(key)
            .and_then(Value::as_f64)
            .ok_or_else(|| Error(format!("transform without `{key}`")))
    };
    let (r, q) = (
        tf.get("translation")
            .ok_or_else(|| Error("transform without translation".into()))?,
        tf.get("rotation")
            .ok_or_else(|| Error("transform without rotation".into()))?,
    );
    let q = Quaternion::new(num(q, "w")?, num(q, "x")?, num(q, "y")?, num(q, "z")?);
    let r = Vector3::new(num(r, "x")?, num(r, "y")?, num(r, "z")?);
    Ok(DualQuaternion::from_rotation_translation_reference(q, r))
}

/// A run: `.t` (T,) and every logged field as a numpy array with one row per log instant,
/// as attributes (`run.gamma`, `run.position_error`, …) or items (`run["gamma"]`).
#[pyclass(name = "Run", module = "pydq", frozen)]
pub struct PyRun {
    t: Py<PyArray1<f64>>,
    fields: Py<PyDict>,
    summary: Py<PyAny>,
    error: Option<String>,
    metadata: Py<PyAny>,
    barrier_names: Vec<String>,
    body_names: Vec<String>,
    joint_names: Vec<String>,
    coordinate_names: Vec<String>,
    complete: bool,
    log: Option<PathBuf>,
}

/// The state `Run` pickles, by name (`__reduce__`, `_from_state`).
const RUN_STATE: [&str; 11] = [
    "t",
    "fields",
    "summary",
    "error",
    "metadata",
    "barrier_names",
    "body_names",
    "joint_names",
    "coordinate_names",
    "complete",
    "log",
];

impl PyRun {
    fn new(
        py: Python<'_>,
        mut columns: Columns,
        summary: Option<&Summary>,
        error: Option<String>,
        metadata: Py<PyAny>,
        complete: bool,
        log: Option<PathBuf>,
    ) -> PyResult<Self> {
        columns.finish();
        let rows = columns.t.len();
        let fields = PyDict::new(py);
        for (name, (shape, data)) in columns.numbers {
            let mut full = vec![rows];
            full.extend(shape);
            let a = ArrayD::from_shape_vec(IxDyn(&full), data).map_err(smm_err)?;
            fields.set_item(name, a.into_pyarray(py))?;
        }
        for (name, v) in columns.texts {
            fields.set_item(name, PyList::new(py, v)?)?;
        }
        let summary = match summary {
            Some(s) => {
                let text = serde_json::to_string(&s.with_non_finite_listed()).map_err(smm_err)?;
                py.import("json")?.call_method1("loads", (text,))?.unbind()
            }
            None => py.None(),
        };
        Ok(Self {
            t: PyArray1::from_vec(py, columns.t).unbind(),
            fields: fields.unbind(),
            summary,
            error,
            metadata,
            barrier_names: columns.barrier_names,
            body_names: columns.body_names,
            joint_names: columns.joint_names,
            coordinate_names: columns.coordinate_names,
            complete,
            log,
        })
    }
}

#[pymethods]
impl PyRun {
    /// The log instants [s].
    #[getter]
    fn t(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.t.clone_ref(py)
    }

    /// The summary `smm run` prints, as a dict (`smm::summary::Summary`), or None for a log
    /// without one.
    #[getter]
    fn summary(&self, py: Python<'_>) -> Py<PyAny> {
        self.summary.clone_ref(py)
    }

    /// Why the run stopped early, or None.
    #[getter]
    fn error(&self) -> Option<String> {
        self.error.clone()
    }

    /// Whether the log was a finished MCAP file (`read_mcap`): False for a log cut short (a
    /// killed run, a full disk), whose run holds what was recovered and whose summary, if the
    /// log had none, was recomputed from it. True for `simulate`.
    #[getter]
    fn complete(&self) -> bool {
        self.complete
    }

    /// Where `simulate(out=…)` left the log (`out`, or `<stem>.failed.mcap` /
    /// `<stem>.interrupted.mcap` next to it when the run did not complete and a file was
    /// already there); the file read by `read_mcap`; None without a log.
    #[getter]
    fn log(&self) -> Option<PathBuf> {
        self.log.clone()
    }

    /// The log's metadata records (`read_mcap`), empty for `simulate`.
    #[getter]
    fn metadata(&self, py: Python<'_>) -> Py<PyAny> {
        self.metadata.clone_ref(py)
    }

    /// The QP's barrier names (the columns of `barrier_h`, `barrier_value`).
    #[getter]
    fn barrier_names(&self) -> Vec<String> {
        self.barrier_names.clone()
    }

    /// The bodies' names, in model order: the rows of `body_poses` (T, N, 8).
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.body_names.clone()
    }

    /// The joints' names, in model order: the rows of `joint_frame_poses` (T, N − 1, 8).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }

    /// The names of Γ's D coordinates: the columns of `gamma`, `gamma_dot` and
    /// `joint_actuation` (T, D); a joint's name, or `name[k]` for a joint of several
    /// coordinates. Empty for a log that does not say them.
    #[getter]
    fn coordinate_names(&self) -> Vec<String> {
        self.coordinate_names.clone()
    }

    /// The run as a pandas DataFrame indexed by `t`, one column per scalar of each field
    /// (`gamma.elbow`, `barrier_h.w_T`, `body_poses.wrist_3[3]`, `position_error[1]`, …).
    fn to_pandas<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        slf.py()
            .import("pydq._tables")?
            .call_method1("run_frame", (slf,))
    }

    /// Pickled as its arrays, summary and names.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let state = PyDict::new(py);
        let values: [Bound<'py, PyAny>; 11] = [
            self.t.bind(py).clone().into_any(),
            self.fields.bind(py).clone().into_any(),
            self.summary.bind(py).clone(),
            self.error.clone().into_pyobject(py)?.into_any(),
            self.metadata.bind(py).clone(),
            self.barrier_names.clone().into_pyobject(py)?.into_any(),
            self.body_names.clone().into_pyobject(py)?.into_any(),
            self.joint_names.clone().into_pyobject(py)?.into_any(),
            self.coordinate_names.clone().into_pyobject(py)?.into_any(),
            PyBool::new(py, self.complete).to_owned().into_any(),
            self.log.clone().into_pyobject(py)?.into_any(),
        ];
        for (k, v) in RUN_STATE.iter().zip(values) {
            state.set_item(k, v)?;
        }
        let restore = py.import("pydq._restore")?.getattr("run")?;
        PyTuple::new(py, [restore, PyTuple::new(py, [state])?.into_any()])
    }

    /// The run of `__reduce__`'s state.
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyDict>) -> PyResult<Self> {
        let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
            state
                .get_item(k)?
                .ok_or_else(|| PyKeyError::new_err(format!("Run state without {k:?}")))
        };
        Ok(Self {
            t: get("t")?.extract()?,
            fields: get("fields")?.extract()?,
            summary: get("summary")?.unbind(),
            error: get("error")?.extract()?,
            metadata: get("metadata")?.unbind(),
            barrier_names: get("barrier_names")?.extract()?,
            body_names: get("body_names")?.extract()?,
            joint_names: get("joint_names")?.extract()?,
            coordinate_names: get("coordinate_names")?.extract()?,
            complete: get("complete")?.extract()?,
            log: get("log")?.extract()?,
        })
    }

    /// The names of the fields this run has.
    #[getter]
    fn fields(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.fields.bind(py).keys().extract()
    }

    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        match self.fields.bind(py).get_item(name)? {
            Some(v) => Ok(v.unbind()),
            None => Err(PyAttributeError::new_err(format!(
                "this run has no field {name:?} (fields: {})",
                self.fields(py)?.join(", ")
            ))),
        }
    }

    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        if name == "t" {
            return Ok(self.t.clone_ref(py).into_any());
        }
        match self.fields.bind(py).get_item(name)? {
            Some(v) => Ok(v.unbind()),
            None => Err(PyKeyError::new_err(name.to_owned())),
        }
    }

    fn __contains__(&self, py: Python<'_>, name: &str) -> PyResult<bool> {
        Ok(name == "t" || self.fields.bind(py).contains(name)?)
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len().unwrap_or(0)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Run({} instants, fields: {})",
            self.__len__(py),
            self.fields(py)?.join(", ")
        ))
    }
}

/// What `simulate` does without the GIL.
struct Outcome {
    columns: Columns,
    summary: Summary,
    error: Option<String>,
    log: Option<PathBuf>,
}

fn run_scenario(
    scenario: &smm::scenario::Scenario,
    out: Option<smm::run::LogTarget>,
    interrupt: &AtomicBool,
    poll: &mut dyn FnMut() -> bool,
) -> Result<Outcome, Error> {
    let mut columns = Columns::named(&scenario.model.model);
    let mut last_poll = Instant::now();
    let result = smm::run::simulate_logged(
        scenario,
        out,
        interrupt,
        &mut |sample| columns.push_sample(sample).map_err(|e| e.0),
        &mut |_| {
            if last_poll.elapsed() > Duration::from_millis(100) {
                last_poll = Instant::now();
                if poll() {
                    interrupt.store(true, Ordering::Relaxed);
                }
            }
        },
    )
    .map_err(Error::new)?;
    Ok(Outcome {
        columns,
        summary: result.output.summary,
        error: result.output.error.map(|e| e.to_string()),
        log: result.log,
    })
}

/// Runs a scenario (a `pydq.Scenario`, or the path of a scenario file, `docs/scenarios.md`) as
/// `smm run` does, for `duration` seconds
/// instead of the scenario's if given, logging to the MCAP file `out` if given. The log is
/// written to a partial file next to `out` and renamed at the end (`docs/mcap.md`): a
/// completed run replaces a file at `out` (`overwrite=False` refuses an existing one before
/// running), an interrupted or failed one never does (`Run.log` says where it went); `out`
/// onto the scenario or the model file is refused. The GIL is released while it runs; Ctrl-C
/// stops it (the log is finished) and raises KeyboardInterrupt. A run that fails (diverges, a
/// controller error) raises `SmmError` whose `run` attribute holds the samples up to the
/// failure.
#[pyfunction]
#[pyo3(signature = (scenario, duration = None, out = None, overwrite = true))]
fn simulate(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    duration: Option<f64>,
    out: Option<PathBuf>,
    overwrite: bool,
) -> PyResult<PyRun> {
    let mut scenario = crate::scenario::PyScenario::from_arg(scenario)?;
    if let Some(d) = duration {
        scenario
            .set_duration(d)
            .map_err(pyo3::exceptions::PyValueError::new_err)?;
    }
    let interrupt = AtomicBool::new(false);
    let mut signal: Option<PyErr> = None;
    let outcome = py.detach(|| {
        let target = out.as_deref().map(|path| smm::run::LogTarget {
            path,
            replace: overwrite,
            hint: "pass overwrite=True to replace it",
        });
        run_scenario(&scenario, target, &interrupt, &mut || {
            Python::attach(|py| match py.check_signals() {
                Ok(()) => false,
                Err(e) => {
                    signal = Some(e);
                    true
                }
            })
        })
    })?;
    if let Some(e) = signal {
        return Err(e);
    }
    let error = outcome.error.clone();
    let run = PyRun::new(
        py,
        outcome.columns,
        Some(&outcome.summary),
        outcome.error,
        PyDict::new(py).into_any().unbind(),
        true,
        outcome.log,
    )?;
    match error {
        Some(message) => {
            let err = crate::SmmError::new_err(message);
            err.value(py).setattr("run", Py::new(py, run)?)?;
            Err(err)
        }
        None => Ok(run),
    }
}

/// Reads a run's MCAP log (`docs/mcap.md`) back into a `Run`. A log cut short (a killed run,
/// a full disk) is read as far as it goes: `Run.complete` is False, and its summary, when the
/// log holds none, is recomputed from the recovered messages.
#[pyfunction]
fn read_mcap(py: Python<'_>, path: PathBuf) -> PyResult<PyRun> {
    let contents = py.detach(|| read_log(&path)).map_err(smm_err)?;
    let columns = Columns::from_messages(&contents.messages)
        .map_err(|e| smm_err(format!("{}: {e}", path.display())))?;
    let metadata = PyDict::new(py);
    for (name, record) in &contents.metadata {
        let d = PyDict::new(py);
        for (k, v) in record {
            d.set_item(k, v)?;
        }
        metadata.set_item(name, d)?;
    }
    let (summary, _) = contents.summary_or_recomputed();
    PyRun::new(
        py,
        columns,
        Some(&summary),
        None,
        metadata.into_any().unbind(),
        contents.complete(),
        Some(path),
    )
}

/// Adds the functions and the class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRun>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(read_mcap, m)?)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_rows_are_nan() {
        let mut c = Columns::default();
        let k = c.push_time(0.0);
        c.number("a", k, &[2], &[1.0, 2.0]).unwrap();
        let k = c.push_time(0.1);
        c.number("b", k, &[], &[3.0]).unwrap();
        c.text("s", k, "x");
        c.push_time(0.2);
        c.finish();
        let a = &c.numbers["a"].1;
        assert_eq!(&a[..2], &[1.0, 2.0]);
        assert!(a[2..].iter().all(|x| x.is_nan()) && a.len() == 6);
        let b = &c.numbers["b"].1;
        assert!(b[0].is_nan() && b[1] == 3.0 && b[2].is_nan());
        assert_eq!(c.texts["s"], vec![None, Some("x".into()), None]);
    }

    #[test]
    fn shape_changes_are_refused() {
        let mut c = Columns::default();
        let k = c.push_time(0.0);
        c.number("a", k, &[2], &[1.0, 2.0]).unwrap();
        let k = c.push_time(0.1);
        assert!(c.number("a", k, &[3], &[1.0, 2.0, 3.0]).is_err());
        assert!(c.number("a", k, &[2], &[1.0]).is_err());
    }

    #[test]
    fn json_arrays_flatten_with_their_shape() {
        let v: Value = serde_json::from_str("[[1, 2], [3, 4], [5, 6]]").unwrap();
        assert_eq!(
            flatten(&v).unwrap(),
            (vec![3, 2], vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
        );
        let ragged: Value = serde_json::from_str("[[1], [2, 3]]").unwrap();
        assert!(flatten(&ragged).is_err());
    }

    #[test]
    fn transforms_become_poses() {
        let v: Value = serde_json::from_str(
            r#"{"translation": {"x": 1, "y": 2, "z": 3}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}"#,
        )
        .unwrap();
        let q = transform_pose(&v).unwrap();
        assert_eq!(q.translation_reference(), Vector3::new(1.0, 2.0, 3.0));
    }
}
