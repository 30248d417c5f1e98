//! Dual-quaternion Newton–Euler dynamics of spacecraft-mounted manipulators: any tree of rigid
//! bodies rooted at a free-floating base, joined by R, P, S, C and U joints (thesis Secs.
//! 2.3–2.4; equation numbers are the thesis's).
//!
//! - [`Model`] (built and validated by [`ModelBuilder`]) is what the robot is; [`Workspace`]
//!   holds every buffer one evaluation needs, so evaluations never allocate (Pinocchio's
//!   Model/Data split).
//! - [`State`] is `x = [q_{o_1/I}, Γ, 𝒴]` of (2.97); [`Input`] holds the actuation (2.98) and
//!   the exogenous wrenches (2.99).
//! - Algorithms are free functions: [`forward_kinematics`], [`joint_rates`],
//!   [`set_body_velocities`] (and [`state_from_joints`]), [`body_jacobian`], [`manipulability`], [`forward_dynamics`]
//!   (linear in the number of bodies; also as one [`factorize`] and any number of [`solve`]s)
//!   and [`dense::forward_dynamics_dense`] (the thesis's Algorithm 1), [`state_derivative`],
//!   the integrators [`Rk4`] and [`DormandPrince`], and the diagnostics of [`diagnostics`].
//!
//! Conventions (`docs/design.md`): a body frame sits at its center of mass; its dual velocity is
//! `ω + ε v` in its own axes, `v` the velocity of its origin.

pub mod cad;
pub mod dense;
pub mod diagnostics;
mod dynamics;
mod error;
mod integrate;
mod inverse6;
mod joint;
mod kinematics;
mod model;
mod state;
mod workspace;

pub use dynamics::{Terms, factorize, forward_dynamics, solve};
pub use error::{DynamicsError, ModelError};
pub use integrate::{
    DEFAULT_H_MIN, DEFAULT_MAX_REJECTED, DormandPrince, IntegrationError, Rk4, StepStats,
    state_derivative, state_derivative_factorized,
};
pub use joint::{JointType, UnknownJointType, euler_rate_inverse, euler_rate_matrix};
pub use kinematics::{
    body_jacobian, forward_kinematics, joint_rates, manipulability, project_velocities,
    set_body_velocities, state_from_joints,
};
pub use model::{
    Body, Joint, JointSpec, MAX_INERTIA, MAX_LENGTH, MAX_MASS, Model, ModelBuilder,
    TRIANGLE_TOLERANCE, UNIT_TOLERANCE,
};
pub use state::{Input, POSE_TOLERANCE, State, unit_deviation};
pub use workspace::Workspace;

/// This crate's version, as Cargo knows it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
