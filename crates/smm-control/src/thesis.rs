//! The thesis's numbers, in one place: the parameters of its tables (Chapter 5) and the indices
//! of its testbed, `models/ur10e_rail.toml` (the UR10e on a rail on a free-floating base).
//! Everything else in the crate that stands for "the thesis's configuration" — `Default` of
//! [`crate::settings`], [`crate::Circle::thesis`], [`crate::Disturbance::thesis`] — reads
//! these constants.
//!
//! On `models/ur10e_rail.toml`, `Γ[0]` is the rail and `Γ[1..=6]` are the arm's joints 1–6 of
//! Table 4.1; body 0 is the base, body 1 the cart, body 7 the last link (the end effector).

use crate::barrier::ReciprocalGains;

/// The controlled base `o_B` of Sec. 5.5 on the testbed: the cart, body 1.
pub const CART: usize = 1;

/// The end effector `o_8` of Sec. 5.5 on the testbed: the last body, 7.
pub const HAND: usize = 7;

/// The testbed's joint coordinates, all actuated in Sec. 5.5: the rail and the six revolute
/// joints.
pub const COORDINATES: usize = 7;

/// Index in Γ of the elbow coordinate θ₃ (4.32)–(4.34) on the testbed (the thesis's 1-based
/// Γ₄, 120° in Table 5.5).
pub const ELBOW_COORDINATE: usize = 3;

/// Index in Γ of the wrist coordinate θ₅ (wrist 2) (4.32)–(4.34) on the testbed (the thesis's
/// 1-based Γ₆, 90° in Table 5.5).
pub const WRIST_COORDINATE: usize = 5;

/// The body the disturbance (5.14) acts on: the cart, child of the prismatic joint.
pub const DISTURBED_BODY: usize = 1;

/// Table 5.13's `(k, p)` of the base (the cart).
pub const BASE_GAINS: (f64, f64) = (1.0, 1.0);

/// Table 5.13's `(k, p)` of the end effector.
pub const END_EFFECTOR_GAINS: (f64, f64) = (3.0, 3.0);

/// Table 5.14's `α₀` of SDA (4.30).
pub const SDA_ALPHA0: f64 = 1e-3;

/// Table 5.14's `k_σ` of SDA (4.30).
pub const SDA_K_SIGMA: f64 = 10.0;

/// Table 5.15's `H_δ`: the weight `p_δ` of the CLF relaxation `δ` in (4.53).
pub const P_DELTA: f64 = 1e-5;

/// Table 5.15's elbow values of the reciprocal condition: `a_e = 1`, `b_e = 1`, `c_e = 1`.
pub const ELBOW_GAINS: ReciprocalGains = ReciprocalGains {
    alpha: 1.0,
    b: 1.0,
    gamma: 1.0,
};

/// Table 5.15's wrist values of the reciprocal condition: `a_w = 150`, `b_w = 50`,
/// `c_w = 10`.
pub const WRIST_GAINS: ReciprocalGains = ReciprocalGains {
    alpha: 150.0,
    b: 50.0,
    gamma: 10.0,
};

/// Table 5.12: the centre `r̄_0` of the circle (5.7) \[m\], inertial axes.
pub const CIRCLE_CENTER: [f64; 3] = [0.5, 1.0, -0.08];

/// Table 5.12: the radius `r` of the circle (5.7) \[m\].
pub const CIRCLE_RADIUS: f64 = 0.2;

/// Table 5.12: the angular frequency `ω` of the circle (5.7) \[rad/s\].
pub const CIRCLE_RATE: f64 = 0.2;

/// Table 5.18: the amplitude `A` of the disturbance force (5.14) \[N\].
pub const DISTURBANCE_AMPLITUDE: f64 = 0.25;

/// Table 5.18: the excitation frequency `ω_dis` of (5.14) \[rad/s\].
pub const DISTURBANCE_OMEGA: f64 = 10.0;
