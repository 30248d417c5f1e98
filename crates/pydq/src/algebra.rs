//! `pydq.Quaternion` and `pydq.DualQuaternion`: the `dq` crate's types, numpy in and out.
//!
//! Every value is finite: NaN or infinite inputs are refused (`SmmError`, see [`crate::arrays`])
//! and so is a result that overflows. The operations that assume a unit quaternion (a rotation)
//! or a unit dual quaternion (a pose) refuse one farther than `smm_dynamics::POSE_TOLERANCE`
//! (1e-6, in `|‖q_r‖ − 1|` and `|q_r · q_d|`) from the unit set, with `SmmError`; `normalize`
//! refuses a zero real part. Division by zero is Python's `ZeroDivisionError`.

// PyO3 methods cannot take `self` by value, so `to_array(&self)` it is.
#![allow(clippy::wrong_self_convention)]

use std::ops::{Add, Div, Mul, Sub};

use dq::{DualQuaternion, Quaternion, Vector8};
use nalgebra::{Matrix4, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::PyClass;
use pyo3::exceptions::{PyValueError, PyZeroDivisionError};
use pyo3::prelude::*;
use pyo3::pyclass::boolean_struct::True;
use pyo3::pyclass_init::PyClassInitializer;
use pyo3::types::PyTuple;

use crate::arrays::{finite, finite_output, matrix, out_matrix, out1, vector};
use crate::smm_err;

/// Refuses (`SmmError`) a `q` farther than [`POSE_TOLERANCE`](smm_dynamics::POSE_TOLERANCE)
/// from the unit set, for the operations that assume a unit `kind`.
fn require_unit(q: &DualQuaternion, what: &str, kind: &str) -> PyResult<()> {
    let deviation = smm_dynamics::unit_deviation(q);
    if deviation <= smm_dynamics::POSE_TOLERANCE {
        Ok(())
    } else {
        Err(smm_err(format!(
            "{what}: expected a unit {kind}, got one {deviation:e} from the unit set (tolerance \
             {:e}; normalize it first)",
            smm_dynamics::POSE_TOLERANCE
        )))
    }
}

/// Refuses a quaternion that is not a unit one (a rotation), see [`require_unit`].
fn unit_rotation(q: &Quaternion, what: &str) -> PyResult<()> {
    require_unit(
        &DualQuaternion::new(*q, Quaternion::ZERO),
        what,
        "quaternion",
    )
}

/// Refuses a dual quaternion that is not a unit one (a pose), see [`require_unit`].
fn unit_pose(q: &DualQuaternion, what: &str) -> PyResult<()> {
    require_unit(q, what, "dual quaternion (a pose)")
}

/// A quaternion from an array-like of 4 (`[w, x, y, z]`) or a `Quaternion`.
pub fn quaternion_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Quaternion> {
    if let Ok(q) = obj.cast::<PyQuaternion>() {
        return Ok(q.get().0);
    }
    let v = vector(obj, name, 4)?;
    Ok(Quaternion::new(v[0], v[1], v[2], v[3]))
}

/// A dual quaternion from an array-like of 8 or a `DualQuaternion`.
pub fn dual_quaternion_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<DualQuaternion> {
    if let Ok(q) = obj.cast::<PyDualQuaternion>() {
        return Ok(q.get().0);
    }
    let v = vector(obj, name, 8)?;
    Ok(DualQuaternion::from_vec8(&Vector8::from_column_slice(&v)))
}

/// A 3-vector.
pub fn vector3_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from_column_slice(&vector(obj, name, 3)?))
}

fn q_array(q: &Quaternion) -> [f64; 4] {
    [q.w, q.x, q.y, q.z]
}

/// A quaternion `[w, x, y, z]` (Hamilton product, scalar first).
#[pyclass(name = "Quaternion", module = "pydq", frozen)]
#[derive(Clone, Copy)]
pub struct PyQuaternion(pub Quaternion);

/// `Quaternion` and `DualQuaternion`: a frozen class wrapping a value of the `dq` crate, which
/// the operators below share.
trait Wrapper: PyClass<Frozen = True> + Sync + Into<PyClassInitializer<Self>> {
    type Value: Copy
        + PartialEq
        + Mul<Output = Self::Value>
        + Mul<f64, Output = Self::Value>
        + Div<f64, Output = Self::Value>
        + Add<Output = Self::Value>
        + Sub<Output = Self::Value>;
    fn value(&self) -> Self::Value;
    fn wrap(v: Self::Value) -> Self;
    /// The value's entries, for the finiteness check of [`checked`].
    fn entries(v: &Self::Value) -> Vector8;
}

/// `v` wrapped, refused (`SmmError`) if an entry overflowed to ±∞ or NaN in `what`.
fn checked<C: Wrapper>(v: C::Value, what: &str) -> PyResult<C> {
    finite_output(C::entries(&v).as_slice(), what)?;
    Ok(C::wrap(v))
}

impl Wrapper for PyQuaternion {
    type Value = Quaternion;
    fn value(&self) -> Quaternion {
        self.0
    }
    fn wrap(v: Quaternion) -> Self {
        Self(v)
    }
    fn entries(v: &Quaternion) -> Vector8 {
        DualQuaternion::new(*v, Quaternion::ZERO).to_vec8()
    }
}

impl Wrapper for PyDualQuaternion {
    type Value = DualQuaternion;
    fn value(&self) -> DualQuaternion {
        self.0
    }
    fn wrap(v: DualQuaternion) -> Self {
        Self(v)
    }
    fn entries(v: &DualQuaternion) -> Vector8 {
        v.to_vec8()
    }
}

/// The other operand of a binary operator on a `C`: a `C`'s value or a number.
enum Operand<T> {
    Value(T),
    Scalar(f64),
    Other,
}

fn operand<C: Wrapper>(obj: &Bound<'_, PyAny>) -> Operand<C::Value> {
    if let Ok(q) = obj.cast::<C>() {
        Operand::Value(q.get().value())
    } else if let Ok(s) = obj.extract::<f64>() {
        Operand::Scalar(s)
    } else {
        Operand::Other
    }
}

/// The binary operators, each with the operands it takes: `*` a `C` or a number on either side,
/// `/` a number, `+` and `-` a `C`.
#[derive(Clone, Copy)]
enum BinOp {
    Mul,
    RMul,
    Div,
    Add,
    Sub,
}

/// `a op other` as a new `C`, or `NotImplemented` if `op` does not take `other`. A NaN or
/// infinite number is refused (`SmmError`), division by zero is `ZeroDivisionError`, and so is
/// a result that overflows (`SmmError`).
fn binary<C: Wrapper>(
    py: Python<'_>,
    a: &C,
    op: BinOp,
    other: &Bound<'_, PyAny>,
) -> PyResult<Py<PyAny>> {
    let a = a.value();
    let operand = operand::<C>(other);
    if let Operand::Scalar(s) = operand {
        finite(s, "the number operand")?;
        if s == 0.0 && matches!(op, BinOp::Div) {
            return Err(PyZeroDivisionError::new_err("division by zero"));
        }
    }
    let v = match (op, operand) {
        (BinOp::Mul, Operand::Value(b)) => a * b,
        (BinOp::RMul, Operand::Value(b)) => b * a,
        (BinOp::Mul | BinOp::RMul, Operand::Scalar(s)) => a * s,
        (BinOp::Div, Operand::Scalar(s)) => a / s,
        (BinOp::Add, Operand::Value(b)) => a + b,
        (BinOp::Sub, Operand::Value(b)) => a - b,
        _ => return Ok(py.NotImplemented()),
    };
    Ok(Py::new(py, checked::<C>(v, "the operation")?)?.into_any())
}

/// `a == other`: false unless `other` is a `C`.
fn op_eq<C: Wrapper>(a: &C, other: &Bound<'_, PyAny>) -> bool {
    other
        .cast::<C>()
        .is_ok_and(|o| o.get().value() == a.value())
}

/// `__array__`'s result: `a`, cast to `dtype` if given.
fn array_as<'py>(
    a: Bound<'py, PyArray1<f64>>,
    dtype: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = a.into_any();
    match dtype {
        Some(d) => a.call_method1("astype", (d,)),
        None => Ok(a),
    }
}

#[pymethods]
impl PyQuaternion {
    /// `Quaternion()` is the identity; `Quaternion([w, x, y, z])` from an array-like of 4.
    #[new]
    #[pyo3(signature = (q = None))]
    fn new(q: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Ok(Self(match q {
            Some(q) => quaternion_arg(q, "q")?,
            None => Quaternion::IDENTITY,
        }))
    }

    /// The identity `[1, 0, 0, 0]`.
    #[staticmethod]
    fn identity() -> Self {
        Self(Quaternion::IDENTITY)
    }

    /// The vector quaternion `[0, v]`.
    #[staticmethod]
    fn pure(v: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self(Quaternion::pure(vector3_arg(v, "v")?)))
    }

    /// The rotation by `angle` [rad] about `axis` (normalized here).
    #[staticmethod]
    fn from_axis_angle(axis: &Bound<'_, PyAny>, angle: f64) -> PyResult<Self> {
        let axis = vector3_arg(axis, "axis")?;
        let angle = finite(angle, "angle")?;
        let n = axis.norm();
        if !(n.is_finite() && n > 0.0) {
            return Err(PyValueError::new_err(
                "axis: must be a finite non-zero vector",
            ));
        }
        Ok(Self(Quaternion::from_axis_angle(axis / n, angle)))
    }

    #[getter]
    fn w(&self) -> f64 {
        self.0.w
    }
    #[getter]
    fn x(&self) -> f64 {
        self.0.x
    }
    #[getter]
    fn y(&self) -> f64 {
        self.0.y
    }
    #[getter]
    fn z(&self) -> f64 {
        self.0.z
    }

    /// `[w, x, y, z]`.
    fn to_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &q_array(&self.0))
    }

    /// The 3×3 rotation matrix of a unit quaternion.
    fn to_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        unit_rotation(&self.0, "to_matrix")?;
        Ok(out_matrix(py, &self.0.to_rotation_matrix()))
    }

    /// `[[a]]_L` (2.14): `a b = [[a]]_L b`.
    fn left_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        out_matrix(py, &self.0.left_matrix())
    }

    /// `[[b]]_R` (2.14): `a b = [[b]]_R a`.
    fn right_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        out_matrix(py, &self.0.right_matrix())
    }

    /// The conjugate `[w, −x, −y, −z]`.
    fn conj(&self) -> Self {
        Self(self.0.conj())
    }

    /// `|q|`.
    fn norm(&self) -> PyResult<f64> {
        let n = self.0.norm();
        finite_output(&[n], "norm")?;
        Ok(n)
    }

    /// `q / |q|`; `SmmError` for the zero quaternion.
    fn normalize(&self) -> PyResult<Self> {
        if self.0 == Quaternion::ZERO {
            return Err(smm_err("normalize: the zero quaternion has no direction"));
        }
        checked(self.0.normalize(), "normalize")
    }

    /// The dot product of the 4-vectors (Table 2.2).
    fn dot(&self, other: &Bound<'_, PyAny>) -> PyResult<f64> {
        let d = self.0.dot(&quaternion_arg(other, "other")?);
        finite_output(&[d], "dot")?;
        Ok(d)
    }

    /// The cross product of the vector parts (Table 2.2).
    fn cross(&self, other: &Bound<'_, PyAny>) -> PyResult<Self> {
        checked(self.0.cross(&quaternion_arg(other, "other")?), "cross")
    }

    /// The exponential of the vector part `[0, φ n]`: `[cos φ, n sin φ]`.
    fn exp(&self) -> PyResult<Self> {
        checked(self.0.exp(), "exp")
    }

    /// The logarithm of a unit quaternion, `[0, φ n]` with φ ∈ [0, π].
    fn log(&self) -> PyResult<Self> {
        unit_rotation(&self.0, "log")?;
        checked(self.0.log(), "log")
    }

    /// `q v q*` for a 3-vector `v` and a unit quaternion `q`.
    fn rotate<'py>(
        &self,
        py: Python<'py>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        unit_rotation(&self.0, "rotate")?;
        let v = self.0.to_rotation_matrix() * vector3_arg(v, "v")?;
        finite_output(v.as_slice(), "rotate")?;
        Ok(out1(py, v.as_slice()))
    }

    fn __mul__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(py, self, BinOp::Mul, other)
    }

    fn __rmul__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(py, self, BinOp::RMul, other)
    }

    fn __truediv__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(py, self, BinOp::Div, other)
    }

    fn __add__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(py, self, BinOp::Add, other)
    }

    fn __sub__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(py, self, BinOp::Sub, other)
    }

    fn __neg__(&self) -> Self {
        Self(-self.0)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        op_eq(self, other)
    }

    #[pyo3(signature = (dtype = None, copy = None))]
    fn __array__<'py>(
        &self,
        py: Python<'py>,
        dtype: Option<&Bound<'py, PyAny>>,
        copy: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let _ = copy;
        array_as(out1(py, &q_array(&self.0)), dtype)
    }

    /// Pickled as its entries.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let entries: Vec<f64> = Self::entries(&self.0).iter().take(4).copied().collect();
        let args = (PyTuple::new(py, entries)?,);
        PyTuple::new(
            py,
            [
                py.get_type::<Self>().into_any(),
                args.into_pyobject(py)?.into_any(),
            ],
        )
    }

    fn __repr__(&self) -> String {
        let q = self.0;
        format!("Quaternion([{}, {}, {}, {}])", q.w, q.x, q.y, q.z)
    }
}

/// A dual quaternion `r + ε d` as the 8-vector `[r0, r1, r2, r3, d0, d1, d2, d3]`.
#[pyclass(name = "DualQuaternion", module = "pydq", frozen)]
#[derive(Clone, Copy)]
pub struct PyDualQuaternion(pub DualQuaternion);

#[pymethods]
impl PyDualQuaternion {
    /// `DualQuaternion()` is the identity pose; `DualQuaternion(v)` from an array-like of 8.
    #[new]
    #[pyo3(signature = (q = None))]
    fn new(q: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Ok(Self(match q {
            Some(q) => dual_quaternion_arg(q, "q")?,
            None => DualQuaternion::IDENTITY,
        }))
    }

    /// The identity pose `1 + ε 0`.
    #[staticmethod]
    fn identity() -> Self {
        Self(DualQuaternion::IDENTITY)
    }

    /// `r + ε d` from two quaternions (or array-likes of 4).
    #[staticmethod]
    fn from_parts(real: &Bound<'_, PyAny>, dual: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self(DualQuaternion::new(
            quaternion_arg(real, "real")?,
            quaternion_arg(dual, "dual")?,
        )))
    }

    /// The vector dual quaternion `[0, real] + ε [0, dual]` (a dual velocity or a wrench).
    #[staticmethod]
    fn pure(real: &Bound<'_, PyAny>, dual: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self(DualQuaternion::pure(
            vector3_arg(real, "real")?,
            vector3_arg(dual, "dual")?,
        )))
    }

    /// The pose of a frame Y in a frame X from its attitude `q_{Y/X}` (a unit quaternion) and
    /// the position of Y's origin: in X coordinates with `frame="reference"` (3.83),
    /// `q + ε ½ r^X q`, the default, which matches `to_matrix`; in Y coordinates with
    /// `frame="local"` (2.25), `q + ε ½ q r^Y`.
    #[staticmethod]
    #[pyo3(signature = (rotation, translation, frame = "reference"))]
    fn from_rotation_translation(
        rotation: &Bound<'_, PyAny>,
        translation: &Bound<'_, PyAny>,
        frame: &str,
    ) -> PyResult<Self> {
        let q = quaternion_arg(rotation, "rotation")?;
        unit_rotation(&q, "rotation")?;
        let r = vector3_arg(translation, "translation")?;
        match frame {
            "reference" => checked(
                DualQuaternion::from_rotation_translation_reference(q, r),
                "from_rotation_translation",
            ),
            "local" => checked(
                DualQuaternion::from_rotation_translation_local(q, r),
                "from_rotation_translation",
            ),
            other => Err(PyValueError::new_err(format!(
                "frame: expected \"reference\" or \"local\", got {other:?}"
            ))),
        }
    }

    /// The pose of a 4×4 homogeneous transform `[[R, r], [0, 1]]`; `SmmError` if it is not
    /// rigid within 1e-9.
    #[staticmethod]
    fn from_matrix(m: &Bound<'_, PyAny>) -> PyResult<Self> {
        let v = matrix(m, "m", 4, 4)?;
        let m = Matrix4::from_row_slice(&v);
        DualQuaternion::try_from(&m).map(Self).map_err(smm_err)
    }

    /// The real part.
    #[getter]
    fn real(&self) -> PyQuaternion {
        PyQuaternion(self.0.r)
    }

    /// The dual part.
    #[getter]
    fn dual(&self) -> PyQuaternion {
        PyQuaternion(self.0.d)
    }

    /// The attitude of a pose (its real part).
    fn rotation(&self) -> PyResult<PyQuaternion> {
        unit_pose(&self.0, "rotation")?;
        Ok(PyQuaternion(self.0.rotation()))
    }

    /// The position of a pose `q_{Y/X}`: `2 q_d q_r*` in X coordinates (`frame="reference"`),
    /// or `2 q_r* q_d` in Y coordinates (`frame="local"`).
    #[pyo3(signature = (frame = "reference"))]
    fn translation<'py>(
        &self,
        py: Python<'py>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        unit_pose(&self.0, "translation")?;
        let r = match frame {
            "reference" => self.0.translation_reference(),
            "local" => self.0.translation_local(),
            other => {
                return Err(PyValueError::new_err(format!(
                    "frame: expected \"reference\" or \"local\", got {other:?}"
                )));
            }
        };
        finite_output(r.as_slice(), "translation")?;
        Ok(out1(py, r.as_slice()))
    }

    /// The point `R p + r` for a point `p` given in the pose's own frame.
    fn transform_point<'py>(
        &self,
        py: Python<'py>,
        p: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        unit_pose(&self.0, "transform_point")?;
        let p = self.0.transform_point(&vector3_arg(p, "p")?);
        finite_output(p.as_slice(), "transform_point")?;
        Ok(out1(py, p.as_slice()))
    }

    /// The 8-vector `[r0, r1, r2, r3, d0, d1, d2, d3]`.
    fn to_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.0.to_vec8().as_slice())
    }

    /// The 4×4 homogeneous transform `[[R, r^X], [0, 1]]` of a unit dual quaternion.
    fn to_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        unit_pose(&self.0, "to_matrix")?;
        let m = self.0.to_homogeneous();
        finite_output(m.as_slice(), "to_matrix")?;
        Ok(out_matrix(py, &m))
    }

    /// `[[a]]_L` (2.20), 8×8: `a b = [[a]]_L ⋆ b`.
    fn left_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        out_matrix(py, &self.0.left_matrix())
    }

    /// `[[b]]_R` (2.20), 8×8: `a b = [[b]]_R ⋆ a`.
    fn right_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        out_matrix(py, &self.0.right_matrix())
    }

    /// `[s]×` (2.18), 8×8.
    fn cross_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        out_matrix(py, &self.0.cross_matrix())
    }

    /// The conjugate `r* + ε d*` (Table 2.4).
    fn conj(&self) -> Self {
        Self(self.0.conj())
    }

    /// The swap `d + ε r` (Table 2.4).
    fn swap(&self) -> Self {
        Self(self.0.swap())
    }

    /// The vector part (Table 2.4).
    fn vector(&self) -> Self {
        Self(self.0.vector())
    }

    /// `‖a‖ = √(a ∘ a)` (Table 2.4).
    fn norm(&self) -> PyResult<f64> {
        let n = self.0.norm();
        finite_output(&[n], "norm")?;
        Ok(n)
    }

    /// The projection onto the unit set; `SmmError` for a zero real part.
    fn normalize(&self) -> PyResult<Self> {
        if self.0.r == Quaternion::ZERO {
            return Err(smm_err(
                "normalize: a dual quaternion with a zero real part has no nearest pose",
            ));
        }
        checked(self.0.normalize(), "normalize")
    }

    /// The dot product (Table 2.4), a dual scalar as a dual quaternion with zero vector parts.
    fn dot(&self, other: &Bound<'_, PyAny>) -> PyResult<Self> {
        checked(self.0.dot(&dual_quaternion_arg(other, "other")?), "dot")
    }

    /// The cross product (Table 2.4).
    fn cross(&self, other: &Bound<'_, PyAny>) -> PyResult<Self> {
        checked(self.0.cross(&dual_quaternion_arg(other, "other")?), "cross")
    }

    /// The circle product `a ∘ b` (Table 2.4): the inner product of the 8-vectors.
    fn circle(&self, other: &Bound<'_, PyAny>) -> PyResult<f64> {
        let c = self.0.circle(&dual_quaternion_arg(other, "other")?);
        finite_output(&[c], "circle")?;
        Ok(c)
    }

    /// The exponential of a vector dual quaternion (scalar parts ignored).
    fn exp(&self) -> PyResult<Self> {
        checked(self.0.exp(), "exp")
    }

    /// The logarithm of a unit dual quaternion.
    fn log(&self) -> PyResult<Self> {
        unit_pose(&self.0, "log")?;
        checked(self.0.log(), "log")
    }

    /// `self^τ = exp(τ log self)` of a unit dual quaternion.
    fn powf(&self, tau: f64) -> PyResult<Self> {
        unit_pose(&self.0, "powf")?;
        checked(self.0.powf(finite(tau, "tau")?), "powf")
    }

    /// Screw-linear interpolation from `self` (τ = 0) to `other` (τ = 1), both unit dual
    /// quaternions.
    fn sclerp(&self, other: &Bound<'_, PyAny>, tau: f64) -> PyResult<Self> {
        let other = dual_quaternion_arg(other, "other")?;
        unit_pose(&self.0, "sclerp (self)")?;
        unit_pose(&other, "sclerp (other)")?;
        checked(self.0.sclerp(&other, finite(tau, "tau")?), "sclerp")
    }

    fn __mul__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(py, self, BinOp::Mul, other)
    }

    fn __rmul__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(py, self, BinOp::RMul, other)
    }

    fn __truediv__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(py, self, BinOp::Div, other)
    }

    fn __add__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(py, self, BinOp::Add, other)
    }

    fn __sub__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(py, self, BinOp::Sub, other)
    }

    fn __neg__(&self) -> Self {
        Self(-self.0)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        op_eq(self, other)
    }

    #[pyo3(signature = (dtype = None, copy = None))]
    fn __array__<'py>(
        &self,
        py: Python<'py>,
        dtype: Option<&Bound<'py, PyAny>>,
        copy: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let _ = copy;
        array_as(out1(py, self.0.to_vec8().as_slice()), dtype)
    }

    /// Pickled as its entries.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let entries: Vec<f64> = self.0.to_vec8().iter().copied().collect();
        let args = (PyTuple::new(py, entries)?,);
        PyTuple::new(
            py,
            [
                py.get_type::<Self>().into_any(),
                args.into_pyobject(py)?.into_any(),
            ],
        )
    }

    fn __repr__(&self) -> String {
        let v: Vec<String> = self.0.to_vec8().iter().map(|x| x.to_string()).collect();
        format!("DualQuaternion([{}])", v.join(", "))
    }
}

/// Adds the classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyQuaternion>()?;
    m.add_class::<PyDualQuaternion>()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_array_is_scalar_first() {
        assert_eq!(
            q_array(&Quaternion::new(1.0, 2.0, 3.0, 4.0)),
            [1.0, 2.0, 3.0, 4.0]
        );
    }
}
