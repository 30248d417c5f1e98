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
//!   [`set_body_velocities`] (and [`state_from_joints`]), [`body_jacobian`], [`manipulability`],
//!   [`forward_dynamics`] (Featherstone's articulated-body algorithm, linear in the number of
//!   bodies; also as one [`factorize`] and any number of [`solve`]s) with the reactions 𝒯 on
//!   request ([`joint_reactions`]), [`state_derivative`], the integrators [`Rk4`] and
//!   [`DormandPrince`], and the diagnostics of [`diagnostics`]. The thesis's own solutions of
//!   (2.79) stay as references: [`tree::forward_dynamics_tree`] (its elimination on the tree)
//!   and [`dense::forward_dynamics_dense`] (Algorithm 1).
//!
//! - Joint couplings `Γ_f = m Γ_l + o` ([`coupling`], a URDF's mimic joints enforced), held by
//!   [`forward_dynamics`] with a workless generalized force.
//!
//! - The dynamics API of rigid-body libraries, in generalized coordinates:
//!   [`inverse_dynamics`] (RNEA), [`mass_matrix`] (CRBA), [`nonlinear_effects`],
//!   [`generalized_forces`], [`momentum_matrix`] and [`generalized_jacobian`].
//!
//! Conventions (`docs/design.md`): a body frame sits at its center of mass; its dual velocity is
//! `ω + ε v` in its own axes, `v` the velocity of its origin.
//!
//! Generalized coordinates (those of Pinocchio's free flyer): the velocity
//! `ν = [v_b (3), ω_b (3), Γ̇ (D)]`, the base's centre-of-mass velocity and angular velocity in
//! base axes, then the joint rates; the generalized force conjugate to it (power `Qᵀ ν`) is
//! `[f_b (3), τ_b (3), Q_Γ (D)]`, the base wrench about its centre of mass in base axes, then
//! per joint `ζ_iᵀ W` of the wrench `W` it transmits (Table 2.8): τ_z for R, f_z for P,
//! `M(Γ)ᵀ τ` for S ((2.51); not `τ` itself), `[τ_z, f_z]` for C (the order of `Γ = [θ, z]`, the
//! reverse of its actuation), f for U.

pub mod cad;
pub mod coupling;
pub mod dense;
pub mod diagnostics;
mod dynamics;
mod error;
mod frame;
mod integrate;
mod inverse;
mod inverse6;
mod joint;
mod kinematics;
mod mass;
mod model;
mod momentum;
mod state;
pub mod tree;
mod workspace;

pub use coupling::{Coupling, CouplingSpec};
pub use dynamics::{
    Terms, UnitInput, factorize, forward_dynamics, joint_reactions, solve, solve_unit,
    solve_unit_into, solve_units_into,
};
pub use error::{DynamicsError, ModelError};
pub use integrate::{
    DEFAULT_H_MIN, DEFAULT_MAX_REJECTED, DormandPrince, IntegrationError, Rk4, StepStats,
    stage_derivative, state_derivative, state_derivative_factorized,
};
pub use inverse::{generalized_forces, inverse_dynamics, nonlinear_effects};
pub use joint::{JointType, UnknownJointType, euler_rate_inverse, euler_rate_matrix};
pub use kinematics::{
    body_jacobian, forward_kinematics, frame_jacobian, frame_pose, joint_rates, manipulability,
    project_velocities, set_body_velocities, state_from_joints,
};
pub use mass::mass_matrix;
pub use model::{
    Body, Joint, JointSpec, MAX_INERTIA, MAX_LENGTH, MAX_MASS, MassProperties, Model, ModelBuilder,
    TRIANGLE_TOLERANCE, UNIT_TOLERANCE,
};
pub use momentum::{generalized_jacobian, momentum_matrix};
pub use state::{Input, POSE_TOLERANCE, State, all_finite, unit_deviation};
pub use workspace::Workspace;

/// This crate's version, as Cargo knows it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
