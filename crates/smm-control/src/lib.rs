//! Feedback-linearizing controllers and CLF-CBF-QP singularity avoidance (thesis Chapters 3–4).
//!
//! Not yet implemented: this crate reserves its place in the layering of `DESIGN.md`
//! (`dq` → `smm-dynamics` → `smm-control` → `smm`).

mod error;
pub mod linearization;
pub mod qp;
pub mod reference;
pub mod stabilization;

pub use error::ControlError;
pub use linearization::{Actuator, Linearization, write_command};
pub use qp::{ActiveSetSolver, ClarabelSolver, DenseQp, QpError, QpSolution, QpSource, QpStatus};
pub use reference::{
    Circle, ConstantPose, PointToPoint, Reference, ReferenceError, ReferenceSample,
};
pub use stabilization::{JointStabilizer, StabilizationGains};

/// This crate's version, as Cargo knows it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
