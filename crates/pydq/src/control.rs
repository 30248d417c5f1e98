//! The controllers, one step at a time.

use pyo3::prelude::*;

/// Adds the classes to the module.
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
