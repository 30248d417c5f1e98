//! Dual-quaternion Newton–Euler dynamics of spacecraft-mounted manipulators (thesis Secs. 2.3–2.4).
//!
//! Not yet implemented: this crate reserves its place in the layering of `DESIGN.md`
//! (`dq` → `smm-dynamics` → `smm-control` → `smm`).

/// This crate's version, as Cargo knows it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
