//! Feedback-linearizing controllers and CLF-CBF-QP singularity avoidance (thesis Chapters 3–4),
//! built to sit in a real-time loop: controllers own their buffers and their steps allocate
//! nothing.
//!
//! - [`linearization`]: `Φ, Ψ V_map` (3.38)–(3.40) and `Δ, H V_map` (3.49), from one
//!   factorization of the dynamics and one solve per input.
//! - [`stabilization`]: joint-space stabilization (3.75)–(3.82).
//! - [`reference`](mod@reference): reference poses with dual velocity and acceleration: the thesis's circle
//!   (5.7)–(5.11), a constant pose, a minimum-jerk ScLERP move.
//! - [`qp`]: the CLF-CBF-QP (4.53) on Clarabel, and an exact active-set solver.
//! - [`tracking`]: simultaneous base / end-effector pose tracking (3.83)–(3.106), with
//!   [`allocation`]: pseudoinverse and SDA (4.27)–(4.30), or [`clf_cbf`]: the CLF-CBF-QP
//!   (4.48)–(4.53) with the configuration barriers of [`barrier`] (the thesis's reciprocal
//!   condition (4.35)–(4.44), or an exponential CBF with a guaranteed margin) and optional
//!   torque bounds.
//! - [`settings`]: the controllers' settings as plain data (serde), `Default` the thesis's
//!   tables.
//! - [`controller`]: one [`Controller`] interface for the three controllers, and
//!   [`closed_loop`]: a model and a controller held between its samples, integrated by RK4 or
//!   Dormand–Prince with disturbances.
//! - [`maneuver`]: the maneuver logic of Sec. 5.6, (5.12)–(5.13): relocate the base along its
//!   rail while the arm holds its configuration, then switch to pose tracking.
//! - [`mismatch`]: a controller on its own model, driving a plant with other masses, inertias
//!   and centres of mass.
//! - [`disturbance`]: the sinusoidal force (5.14) of Sec. 5.6.1 and constant wrenches, in
//!   inertial axes on any body.
//!
//! On the thesis's circle, the thesis's elbow and wrist barriers leave the arm free to run
//! into a singularity neither of them sees, and the faithful QP breaks down there
//! (`tests/circle_tracking.rs`). The recommended configuration adds an exponential CBF on the
//! task manipulability, [`TaskManipulability`] `≥ 5e-3`, which vanishes at every singularity
//! of `E` (3.104).

pub mod allocation;
pub mod barrier;
pub mod clf_cbf;
pub mod closed_loop;
pub mod controller;
pub mod disturbance;
mod error;
pub mod linearization;
pub mod maneuver;
pub mod mismatch;
pub mod qp;
pub mod reference;
pub mod settings;
pub mod stabilization;
pub mod thesis;
pub mod tracking;

pub use allocation::{SvdMethod, SvdSolver};
pub use barrier::{
    Barrier, BarrierError, Configuration, Exponential, JointFunction, Reciprocal,
    TaskManipulability,
};
pub use clf_cbf::{ClfCbfQp, QpReport};
pub use closed_loop::{Advance, ClosedLoop, Integrator};
pub use controller::Controller;
pub use disturbance::{Disturbance, DisturbanceError};
pub use error::ControlError;
pub use linearization::{Actuator, Linearization, write_command};
pub use maneuver::{ManeuverSettings, Phase, RelocateAndTrack};
pub use qp::{ActiveSetSolver, ClarabelSolver, DenseQp, QpError, QpSolution, QpSource, QpStatus};
pub use reference::{
    Circle, ConstantPose, Delayed, PointToPoint, Reference, ReferenceError, ReferenceSample,
};
pub use stabilization::{JointStabilizer, StabilizationGains};
pub use tracking::{Command, PoseTracker, TrackingDeviation, TrackingGains};

/// This crate's version, as Cargo knows it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
