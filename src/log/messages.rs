//! The `smm.*` messages of the log, one type per channel: [`McapLog`](super::McapLog) writes
//! them and `schemas` derives each channel's JSON Schema from the same type, so layout and
//! schema cannot drift. The doc comments of the types and their fields are the schema's
//! descriptions (with their units); what depends on the model (the length and entries of Γ,
//! of 𝒯) is added by `schemas`. Vectors are flat arrays: Foxglove's Plot cannot index nested
//! arrays.

use schemars::JsonSchema;
use serde::Serialize;
use serde::ser::Serializer;

use crate::sample::BarrierSample;

/// Joint coordinates Γ and their rates Γ̇ (2.36), (2.58).
#[derive(Serialize, JsonSchema)]
pub(crate) struct Joints<'a> {
    /// Simulated time t \[s\] (the message's log time is t in ns).
    pub t: f64,
    /// Γ, joint coordinates, in Γ's order.
    pub gamma: &'a [f64],
    /// Γ̇, joint rates, in Γ's order.
    pub gamma_dot: &'a [f64],
}

/// The actuation applied (held since the last control instant).
#[derive(Serialize, JsonSchema)]
pub(crate) struct Actuation<'a> {
    /// Simulated time t \[s\] (the message's log time is t in ns).
    pub t: f64,
    /// Joint torques and forces, in Γ's order.
    pub joint_actuation: &'a [f64],
    /// Base actuation wrench in base axes \[f_x, f_y, f_z, τ_x, τ_y, τ_z\] \[N, N, N, N·m, N·m,
    /// N·m\].
    pub base_wrench: &'a [f64; 6],
}

/// Joint reaction wrenches (2.95): every joint's constrained components.
#[derive(Serialize, JsonSchema)]
pub(crate) struct Reactions<'a> {
    /// Simulated time t \[s\] (the message's log time is t in ns).
    pub t: f64,
    /// Reduced reaction wrenches 𝒯 (2.57), per joint the constrained components of its wrench
    /// in joint axes, forces \[N\] then torques \[N·m\].
    pub reactions: &'a [f64],
}

/// Pose tracking errors of the two tracked bodies and the CLF.
///
/// Dual quaternions are \[r0, r1, r2, r3, d0, d1, d2, d3\]: real part then dual part, scalar
/// first.
#[derive(Serialize, JsonSchema)]
pub(crate) struct Tracking<'a> {
    /// Simulated time t \[s\] (the message's log time is t in ns).
    pub t: f64,
    /// Name of tracked body 0 (index 0 of the tracker's \[base, end effector\] pair,
    /// (3.86)–(3.88)).
    pub body_0: &'a str,
    /// Name of tracked body 1 (index 1 of the tracker's \[base, end effector\] pair,
    /// (3.86)–(3.88)).
    pub body_1: &'a str,
    /// Dual pose error q_{X/R} of tracked body 0 (3.86), as a dual quaternion \[r0, r1, r2, r3,
    /// d0, d1, d2, d3\]; real part \[-\], dual part \[m\] (½ q r).
    pub dual_pose_error_0: &'a [f64; 8],
    /// Dual velocity error ω^X_{X/R} of tracked body 0 (3.87), as a dual quaternion \[r0, r1,
    /// r2, r3, d0, d1, d2, d3\]; real part angular \[rad/s\], dual part linear \[m/s\];
    /// scalars 0.
    pub dual_velocity_error_0: &'a [f64; 8],
    /// Position error |r_{X/R}| of tracked body 0 \[m\].
    pub position_error_0: f64,
    /// Attitude error of tracked body 0: rotation angle of q_{X/R} \[rad\].
    pub attitude_error_0: f64,
    /// Dual pose error q_{X/R} of tracked body 1 (3.86), as a dual quaternion \[r0, r1, r2, r3,
    /// d0, d1, d2, d3\]; real part \[-\], dual part \[m\] (½ q r).
    pub dual_pose_error_1: &'a [f64; 8],
    /// Dual velocity error ω^X_{X/R} of tracked body 1 (3.87), as a dual quaternion \[r0, r1,
    /// r2, r3, d0, d1, d2, d3\]; real part angular \[rad/s\], dual part linear \[m/s\];
    /// scalars 0.
    pub dual_velocity_error_1: &'a [f64; 8],
    /// Position error |r_{X/R}| of tracked body 1 \[m\].
    pub position_error_1: f64,
    /// Attitude error of tracked body 1: rotation angle of q_{X/R} \[rad\].
    pub attitude_error_1: f64,
    /// The control Lyapunov function V (3.92) \[mixed: a gain-weighted sum of squared pose and
    /// velocity errors\].
    pub lyapunov: f64,
}

/// Kinetic energy, dual momentum about the inertial origin, and the system's CoM.
#[derive(Serialize, JsonSchema)]
pub(crate) struct Energy<'a> {
    /// Simulated time t \[s\] (the message's log time is t in ns).
    pub t: f64,
    /// Kinetic energy (2.72) \[J\].
    pub kinetic_energy: f64,
    /// Dual momentum about the inertial origin (2.71), as a dual quaternion \[r0, r1, r2, r3,
    /// d0, d1, d2, d3\]: \[0, P; 0, L\] with the linear momentum P \[N·s\] in the real part and
    /// the angular momentum L \[N·m·s\] in the dual part, in inertial axes.
    pub dual_momentum: &'a [f64; 8],
    /// The system's centre of mass \[x, y, z\] in the inertial frame \[m\].
    pub center_of_mass: &'a [f64; 3],
}

/// The manipulability index (5.4) of the end effector.
#[derive(Serialize, JsonSchema)]
pub(crate) struct Manipulability {
    /// Simulated time t \[s\] (the message's log time is t in ns).
    pub t: f64,
    /// Manipulability index w = √det(J Jᵀ) (5.4) of the end effector (the tracked one, else
    /// the last body) \[mixed: the product of the Jacobian's row units\].
    pub manipulability: f64,
}

/// The QP's control barrier functions, in row order; names\[i\] goes with h\[i\] and
/// value\[i\].
#[derive(Serialize, JsonSchema)]
pub(crate) struct Barriers<'a> {
    /// Simulated time t \[s\] (the message's log time is t in ns).
    pub t: f64,
    /// Each barrier's name in the scenario.
    #[schemars(with = "Vec<String>")]
    pub names: Column<'a, &'a str>,
    /// h(Γ) (4.34) of each barrier \[the unit of its constrained quantity: rad, m or the
    /// manipulability's\].
    #[schemars(with = "Vec<f64>")]
    pub h: Column<'a, f64>,
    /// Each barrier's own scalar: B (4.38) for the reciprocal condition \[1/unit of h\], h −
    /// h_min for the exponential one \[unit of h\].
    #[schemars(with = "Vec<f64>")]
    pub value: Column<'a, f64>,
}

/// One field of every barrier, serialized as a flat array.
pub(crate) struct Column<'a, T>(pub &'a [BarrierSample], pub fn(&'a BarrierSample) -> T);

impl<'a, T: Serialize> Serialize for Column<'a, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(self.1))
    }
}

/// The CLF-CBF-QP's (4.53) last solve.
#[derive(Serialize, JsonSchema)]
pub(crate) struct Qp<'a> {
    /// Simulated time t \[s\] (the message's log time is t in ns).
    pub t: f64,
    /// Clarabel's status \[text\].
    pub status: &'a str,
    /// What produced the applied answer (polished, raw or a fallback) \[text\].
    pub source: &'a str,
    /// Interior-point iterations \[count\].
    pub iterations: u32,
    /// The CLF relaxation δ \[units of V̇\].
    pub delta: f64,
    /// Wall time of the whole controller step \[µs\].
    pub solve_time_us: f64,
}

/// The maneuver's phase.
#[derive(Serialize, JsonSchema)]
pub(crate) struct Phase<'a> {
    /// Simulated time t \[s\] (the message's log time is t in ns).
    pub t: f64,
    /// Relocating, Settling or Tracking \[text\].
    pub phase: &'a str,
}
