//! numpy arrays in and out: float64 only (TypeError otherwise), shapes checked (ValueError).
//! Python sequences of numbers are accepted too and converted with `numpy.asarray(…, float)`;
//! numpy arrays of another dtype are refused rather than cast silently.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayMethods};
use numpy::{PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

/// The float64 values of `obj` in C order, with its shape.
pub fn read(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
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
        let converted = np
            .call_method1("asarray", (obj, np.getattr("float64")?))
            .map_err(|e| {
                PyTypeError::new_err(format!(
                    "{name}: expected a float64 array or a sequence of numbers ({e})"
                ))
            })?;
        owned = converted
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| PyTypeError::new_err(format!("{name}: expected a float64 array")))?;
        &owned
    } else {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected a float64 numpy array, got {}",
            obj.get_type().name()?
        )));
    };
    let ro = arr
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("{name}: the array cannot be read ({e})")))?;
    let view = ro.as_array();
    let shape = view.shape().to_vec();
    Ok((view.iter().copied().collect(), shape))
}

fn shape_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// A vector of `len` float64 values.
pub fn vector(obj: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<Vec<f64>> {
    let (v, shape) = read(obj, name)?;
    if shape != [len] {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape ({len},), got {}",
            shape_text(&shape)
        )));
    }
    Ok(v)
}

/// A `rows × cols` matrix, row-major.
pub fn matrix(obj: &Bound<'_, PyAny>, name: &str, rows: usize, cols: usize) -> PyResult<Vec<f64>> {
    let (v, shape) = read(obj, name)?;
    if shape != [rows, cols] {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape ({rows}, {cols}), got {}",
            shape_text(&shape)
        )));
    }
    Ok(v)
}

/// A float, for arguments given as numbers.
pub fn scalar(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    obj.extract::<f64>()
        .map_err(|_| PyTypeError::new_err(format!("{name}: expected a number")))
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
    Array2::from_shape_vec((rows, cols), v)
        .expect("rows × cols values")
        .into_pyarray(py)
}

/// A 3-D array from C-order data.
pub fn out3<'py>(
    py: Python<'py>,
    shape: (usize, usize, usize),
    v: Vec<f64>,
) -> Bound<'py, PyArray3<f64>> {
    Array3::from_shape_vec(shape, v)
        .expect("the shape's count of values")
        .into_pyarray(py)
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
