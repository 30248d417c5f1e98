//! Quaternion and dual-quaternion algebra for the kinematics and dynamics of multibody
//! spacecraft, after Sec. 2.2 of the thesis that seeds `smm` (equation numbers are the
//! thesis's).
//!
//! - [`Quaternion`]: the operations of Table 2.2, the operators `[s]×`, `[[a]]_L`, `[[a]]_R`
//!   (2.12), (2.14), frame changes (2.11), attitude kinematics (2.15), exp and log.
//! - [`DualQuaternion`]: the operations of Table 2.4, the operators (2.18), (2.20), poses
//!   (2.25), (3.83), position recovery (2.46), dual-vector frame changes (2.27), pose
//!   kinematics (2.28), wrench transport (2.30), (2.32), exp, log and ScLERP, projection onto the
//!   unit set.
//! - [`dual_inertia`] (2.60) and [`h_operator`] (2.65)–(2.67).
//! - Conversions to and from nalgebra's `UnitDualQuaternion`, `Isometry3` and `Matrix4`.
//!
//! Conventions (`docs/design.md` of the repository): Hamilton product; `q_{Z/X} = q_{Y/X} q_{Z/Y}` (2.26); the
//! 8-vector layout `[r0, r1, r2, r3, d0, d1, d2, d3]`; a dual velocity in a body's own frame is
//! `ω + ε v`, `v` the velocity of the frame's origin in body axes.
//!
//! ```
//! use dq::{DualQuaternion, Quaternion};
//! use nalgebra::Vector3;
//!
//! // Frame B is 1 m along X of frame I and turned 90° about z.
//! let q_b_i = DualQuaternion::from_rotation_translation_reference(
//!     Quaternion::from_axis_angle(Vector3::z(), core::f64::consts::FRAC_PI_2),
//!     Vector3::x(),
//! );
//! let p_i = q_b_i.transform_point(&Vector3::x()); // B's x axis points along I's y
//! assert!((p_i - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-15);
//! ```
//!
//! The crate never allocates and builds without `std` (disable the default `std` feature and
//! enable `libm`). The `serde` feature derives `Serialize`/`Deserialize`.
#![cfg_attr(not(feature = "std"), no_std)]

pub mod cholesky;
mod convert;
mod dual_quaternion;
mod error;
mod exp_log;
mod inertia;
#[cfg(feature = "std")]
pub mod lu;
mod math;
mod pose;
mod quaternion;
mod wrench;

pub use convert::RIGID_TOLERANCE;
pub use dual_quaternion::DualQuaternion;
pub use error::DqError;
pub use inertia::{dual_inertia, h_operator};
pub use quaternion::{Quaternion, skew};

/// An 8×8 matrix acting on dual quaternions as 8-vectors (the thesis's `⋆` product).
pub type Matrix8 = nalgebra::SMatrix<f64, 8, 8>;
/// A dual quaternion as an 8-vector, `[r0, r1, r2, r3, d0, d1, d2, d3]`.
pub type Vector8 = nalgebra::SVector<f64, 8>;
/// A vector dual quaternion as its "tilde" 6-vector `[r1, r2, r3, d1, d2, d3]`.
pub type Vector6 = nalgebra::SVector<f64, 6>;

/// This crate's version, as Cargo knows it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
