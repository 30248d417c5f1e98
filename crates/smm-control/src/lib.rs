//! Feedback-linearizing controllers and CLF-CBF-QP singularity avoidance (thesis Chapters 3–4).
//!
//! Not yet implemented: this crate reserves its place in the layering of `DESIGN.md`
//! (`dq` → `smm-dynamics` → `smm-control` → `smm`).

pub mod qp;
pub mod reference;

pub use qp::{ActiveSetSolver, ClarabelSolver, DenseQp, QpError, QpSolution, QpSource, QpStatus};
pub use reference::{
    Circle, ConstantPose, PointToPoint, Reference, ReferenceError, ReferenceSample,
};

/// This crate's version, as Cargo knows it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
