//! numpy arrays in and out: float64 only (TypeError otherwise), shapes checked (ValueError),
//! every entry finite (`SmmError` otherwise). Python sequences of numbers (ints or floats) are
//! accepted too and converted to float64; a sequence holding anything else (`None`, a string)
//! is a TypeError, as `float(None)` is, and numpy arrays of another dtype are refused rather
//! than cast silently. Results go through [`finite_output`]: a NaN or infinite result (an
//! overflow of finite inputs) is an `SmmError`, never returned.

use numpy::ndarray::{ArrayView2, ArrayView3};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayMethods};
use numpy::{PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

use crate::smm_err;

/// The float64 values of `obj` in C order, refused unless its shape is `shape`; finite or not.
fn values(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let owned;
    let arr = if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        a
    } else if let Ok(a) = obj.cast::<PyUntypedArray>() {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected a float64 array, got dtype {} (convert with .astype(float))",
            a.dtype()
        )));
    } else if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let np = py.import("numpy")?;
        let converted = np.call_method1("asarray", (obj,)).map_err(|e| {
            PyTypeError::new_err(format!(
                "{name}: expected a float64 array or a sequence of numbers ({e})"
            ))
        })?;
        let kind: String = converted.getattr("dtype")?.getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "i" | "u" | "f") {
            return Err(PyTypeError::new_err(format!(
                "{name}: expected a sequence of numbers, got one numpy reads as dtype {} \
                 (an entry such as None, a bool or a string is not a number)",
                converted.getattr("dtype")?
            )));
        }
        owned = converted
            .call_method1("astype", (np.getattr("float64")?,))?
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| PyTypeError::new_err(format!("{name}: expected a float64 array")))?;
        &owned
    } else {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected a float64 numpy array, got {}",
            obj.get_type().name()?
        )));
    };
    if arr.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {}, got {}",
            shape_text(shape),
            shape_text(arr.shape())
        )));
    }
    // A C-contiguous array is copied at once (under the GIL, so nothing can write it
    // meanwhile); another (Fortran order, a strided view) entry by entry in C order, through a
    // checked borrow.
    let contiguous = if arr.is_c_contiguous() {
        arr.to_vec().ok()
    } else {
        None
    };
    let values: Vec<f64> = match contiguous {
        Some(values) => values,
        None => {
            let ro = arr.try_readonly().map_err(|e| {
                PyValueError::new_err(format!("{name}: the array cannot be read ({e})"))
            })?;
            ro.as_array().iter().copied().collect()
        }
    };
    Ok(values)
}

/// [`values`], refused (`SmmError`) with a NaN or infinite entry.
fn read(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let values = values(obj, name, shape)?;
    if let Some(k) = non_finite(&values) {
        return Err(smm_err(format!(
            "{name}: entry {k} (C order) is non-finite ({})",
            values[k]
        )));
    }
    Ok(values)
}

/// The first non-finite entry of `v`, looked for only when the one-pass check
/// (`smm_dynamics::all_finite`) fails.
fn non_finite(v: &[f64]) -> Option<usize> {
    if smm_dynamics::all_finite(v) {
        None
    } else {
        v.iter().position(|x| !x.is_finite())
    }
}

fn shape_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// A vector of `len` finite float64 values.
pub fn vector(obj: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<Vec<f64>> {
    read(obj, name, &[len])
}

/// A vector of `len` float64 values, finite or not: for a caller whose own type refuses
/// non-finite values (a `State`), which would otherwise check them twice.
pub fn any_vector(obj: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<Vec<f64>> {
    values(obj, name, &[len])
}

/// A `rows × cols` matrix, row-major.
pub fn matrix(obj: &Bound<'_, PyAny>, name: &str, rows: usize, cols: usize) -> PyResult<Vec<f64>> {
    read(obj, name, &[rows, cols])
}

/// `x`, a number argument, refused (`SmmError`) if NaN or infinite.
pub fn finite(x: f64, name: &str) -> PyResult<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(smm_err(format!("{name}: must be finite, got {x}")))
    }
}

/// Refuses (`SmmError`) a result `v` of `what` with a NaN or infinite entry: finite inputs that
/// overflow.
pub fn finite_output(v: &[f64], what: &str) -> PyResult<()> {
    match non_finite(v) {
        None => Ok(()),
        Some(k) => Err(smm_err(format!(
            "{what}: the result has a non-finite entry ({} at entry {k}): the inputs overflow \
             float64",
            v[k]
        ))),
    }
}

/// A 1-D array.
pub fn out1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A 2-D array from row-major data.
pub fn out2<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    v: Vec<f64>,
) -> Bound<'py, PyArray2<f64>> {
    // Copied into an array numpy owns: cheaper than handing it the vector, which needs a
    // container object to keep it alive.
    let view = ArrayView2::from_shape((rows, cols), &v).expect("rows × cols values");
    PyArray2::from_array(py, &view)
}

/// A 3-D array from C-order data.
pub fn out3<'py>(
    py: Python<'py>,
    shape: (usize, usize, usize),
    v: Vec<f64>,
) -> Bound<'py, PyArray3<f64>> {
    let view = ArrayView3::from_shape(shape, &v).expect("the shape's count of values");
    PyArray3::from_array(py, &view)
}

/// A 2-D array from a column-major nalgebra matrix.
pub fn out_matrix<'py, R, C, S>(
    py: Python<'py>,
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>>
where
    R: nalgebra::Dim,
    C: nalgebra::Dim,
    S: nalgebra::RawStorage<f64, R, C>,
{
    let (rows, cols) = m.shape();
    let mut v = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            v.push(m[(i, j)]);
        }
    }
    out2(py, rows, cols, v)
}
