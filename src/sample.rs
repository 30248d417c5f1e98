//! One logged instant of a run: what the runner measures and the MCAP log writes
//! (`docs/mcap.md`). Units SI, angles in radians, dual quaternions as `[w, x, y, z]` of the real
//! part then of the dual part.

use dq::DualQuaternion;

/// The state, inputs and diagnostics at one log instant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sample {
    /// Simulated time \[s\].
    pub t: f64,
    /// Γ (D) [rad or m].
    pub gamma: Vec<f64>,
    /// Γ̇ (D) [rad/s or m/s].
    pub gamma_dot: Vec<f64>,
    /// The joint actuation applied (held) since the last control instant (D, Table 2.11 order)
    /// [N·m or N].
    pub joint_actuation: Vec<f64>,
    /// The base actuation wrench in base axes `[f_x, f_y, f_z, τ_x, τ_y, τ_z]` [N, N·m].
    pub base_wrench: [f64; 6],
    /// The joint reaction wrenches (2.95), all joints' constrained components in order.
    pub reactions: Vec<f64>,
    /// `q_{o_i/I}` of every body (N).
    pub body_poses: Vec<DualQuaternion>,
    /// `q_{i/I}` of every joint frame (R), on the parent side.
    pub joint_frame_poses: Vec<DualQuaternion>,
    /// Kinetic energy (2.72) \[J\].
    pub kinetic_energy: f64,
    /// Dual momentum about the inertial origin, inertial axes (2.71): real part the linear
    /// momentum [N·s], dual part the angular momentum [N·m·s].
    pub dual_momentum: [f64; 8],
    /// The system's centre of mass \[m\].
    pub center_of_mass: [f64; 3],
    /// The manipulability index (5.4) of the end effector (the tracked one, else the last body).
    pub manipulability: f64,
    /// Pose tracking, when a tracker runs.
    pub tracking: Option<TrackingSample>,
    /// The QP's barriers, in row order.
    pub barriers: Vec<BarrierSample>,
    /// The QP's last solve, when the QP allocates.
    pub qp: Option<QpSample>,
    /// The maneuver's phase (`Relocating`, `Settling`, `Tracking`), when it runs.
    pub phase: Option<&'static str>,
    /// The smallest singular value of the tracker's `E` (3.104) at its last step, each tracked
    /// body's rows without their weight (`TrackingGains::weight`), when a tracker runs. For the
    /// summary; not logged.
    pub task_sigma_min: Option<f64>,
    /// `h(Γ)` of each `[[monitor]]`, in the scenario's order. For the summary; not logged.
    pub monitors: Vec<f64>,
}

/// Errors of the two tracked bodies, `[base, end effector]` (3.86)–(3.88).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrackingSample {
    /// The tracked bodies' indices.
    pub bodies: [usize; 2],
    /// `q_{X/R}` (8 each).
    pub dual_pose_error: [[f64; 8]; 2],
    /// `ω^X_{X/R}` (8 each).
    pub dual_velocity_error: [[f64; 8]; 2],
    /// `|r_{X/R}|` \[m\].
    pub position_error: [f64; 2],
    /// Rotation angle of `q_{X/R}` \[rad\].
    pub attitude_error: [f64; 2],
    /// The CLF (3.92).
    pub lyapunov: f64,
}

/// One barrier at the sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BarrierSample {
    /// Its name in the scenario.
    pub name: String,
    /// `h(Γ)` (4.34).
    pub h: f64,
    /// The barrier's own scalar: `B` (4.38) for the reciprocal condition, `h − h_min` for the
    /// exponential one.
    pub value: f64,
}

/// The QP's last solve.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QpSample {
    /// Clarabel's status (`QpStatus` as text).
    pub status: String,
    /// What produced the answer (`QpSource` as text).
    pub source: String,
    /// Interior-point iterations.
    pub iterations: u32,
    /// The CLF relaxation δ.
    pub delta: f64,
    /// Wall time of the whole controller step \[µs\].
    pub solve_time_us: f64,
}
