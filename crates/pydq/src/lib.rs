//! Python bindings (PyO3) for the smm crates: the `pydq` wheel (`crates/pydq/pyproject.toml`,
//! built by maturin), imported as `import pydq`.
//!
//! - [`algebra`]: `pydq.Quaternion`, `pydq.DualQuaternion` over the `dq` crate.
//! - [`model`]: `pydq.Model`, a model file with its dynamics, kinematics and diagnostics.
//! - [`kinematics`]: `pydq.Kinematics`, one state's forward kinematics, computed once, read
//!   many times.
//! - [`run`]: `pydq.simulate`, `pydq.read_mcap` and their `pydq.Run`.
//! - [`scenario`]: `pydq.Scenario`, a scenario as a value (overrides, dicts, pickling).
//! - [`campaign`]: the Rust side of `pydq.campaign` (draws, one run as one row).
//! - [`control`]: the controllers, one step at a time.
//!
//! Arrays cross as numpy float64; [`arrays`] checks their dtype (TypeError) and shape
//! (ValueError). Every error of the Rust crates is raised as `pydq.SmmError`, a `ValueError`
//! subclass, carrying the Rust message.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pub mod algebra;
pub mod arrays;
pub mod campaign;
pub mod control;
pub mod kinematics;
pub mod model;
pub mod run;
pub mod scenario;

create_exception!(
    pydq,
    SmmError,
    PyValueError,
    "An error reported by smm's Rust crates (model or scenario files, dynamics, control, logs)."
);

/// A Rust error on its way to Python as `SmmError`. `impl From<ForeignError> for PyErr` is
/// refused by the orphan rule, so every foreign error passes through this local type.
#[derive(Debug, Clone, PartialEq)]
pub struct Error(pub String);

impl Error {
    /// The error of anything displayable.
    pub fn new(e: impl std::fmt::Display) -> Self {
        Self(e.to_string())
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> Self {
        SmmError::new_err(e.0)
    }
}

/// `SmmError` carrying `e`'s message.
pub fn smm_err(e: impl std::fmt::Display) -> PyErr {
    Error::new(e).into()
}

/// This crate's version, as Cargo knows it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The extension module `pydq._pydq`; `pydq/__init__.py` re-exports it.
#[pymodule]
fn _pydq(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", VERSION)?;
    m.add("SmmError", py.get_type::<SmmError>())?;
    algebra::register(m)?;
    model::register(m)?;
    kinematics::register(m)?;
    run::register(m)?;
    scenario::register(m)?;
    campaign::register(m)?;
    control::register(m)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_keeps_the_message() {
        let e = Error::new(format_args!("bad {}", 3));
        assert_eq!(e.to_string(), "bad 3");
        assert_eq!(e, Error("bad 3".into()));
    }
}
