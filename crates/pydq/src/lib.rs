//! Python bindings (PyO3) for the smm crates.
//!
//! Not yet implemented: the wheel comes after the controller crate (see the issue tracker).

/// This crate's version, as Cargo knows it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
