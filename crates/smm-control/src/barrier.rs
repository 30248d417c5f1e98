//! Configuration barriers of relative degree 2 (thesis Sec. 4.3.3) as rows `a ũ ≤ b` of the
//! CLF-CBF-QP (4.48).
//!
//! A barrier guards a configuration function `h(Γ)` (4.34), positive in the safe set (4.33) and
//! zero on its boundary. `h` depends on the joint coordinates only, so the input first appears
//! in its second derivative (relative degree ρ = 2):
//!
//! ```text
//! ḣ = ∇h · Γ̇,    ḧ = ∇h · Γ̈ + Γ̇ᵀ ∇²h Γ̇,    Γ̈ = Δ + (H V_map) ũ      (3.49)
//! ```
//!
//! with `Δ` and `H V_map` from [`Linearization`](crate::Linearization). For a function of one
//! coordinate θ = Γ_k this is `ḣ = h'(θ) θ̇`, `ḧ = h'(θ) θ̈ + h''(θ) θ̇²`.
//!
//! - [`Configuration`]: the function `h` with its analytic gradient and Hessian.
//!   [`JointFunction`] holds the built-ins of one coordinate: the thesis's elbow
//!   `h_e = sin²θ` and wrist `h_w = sin²(θ/2)` (4.34), a wrist function `sin²θ` that guards both
//!   θ = 0 and θ = π, the distance `|θ − kπ|` from the nearest of those angles, and joint limits
//!   `(θ − θ_min)(θ_max − θ)`. [`FnConfiguration`] takes a
//!   closure.
//! - [`Barrier`]: one QP row from `Γ, Γ̇, Δ, H V_map`. Two conditions implement it:
//!   [`Reciprocal`], the thesis's `Ḃ ≤ γ/B` on `B = −log(h/(1+h)) + α b ḣ²/(1 + b ḣ²)`
//!   (4.35)–(4.44), and [`Exponential`], a high-order (exponential) CBF
//!   `ḧ + k₁ ḣ + k₀ (h − h_min) ≥ 0` that keeps a guaranteed margin `h ≥ h_min`.
//!
//! On the thesis model (`models/ur10e_rail.toml`, Γ = [rail, pan, lift, elbow, wrist 1,
//! wrist 2, wrist 3]) the thesis's θ₃ and θ₅ (joints 3 and 5 of the arm, Table 4.1) are
//! `Γ[3]` and `Γ[5]` ([`crate::thesis::ELBOW_COORDINATE`],
//! [`crate::thesis::WRIST_COORDINATE`]).
//!
//! ```
//! use nalgebra::{DMatrix, DVector};
//! use smm_control::barrier::{Barrier, Reciprocal};
//! use smm_control::{DenseQp, thesis};
//!
//! // Seven joint coordinates, m = 7 inputs, and the QP's eighth variable δ (4.48).
//! let (d, m) = (7, 7);
//! let gamma = [0.0, 0.1, 0.2, 1.0, 0.3, 0.4, 0.0];
//! let gamma_dot = [0.0, 0.0, 0.0, 0.0, 0.0, -0.5, 0.0];
//! let drift = DVector::<f64>::zeros(d); // Δ(x)
//! let input_map = DMatrix::<f64>::identity(d, m); // H(x) V_map
//! let mut qp = DenseQp::zeros(m + 1, 3);
//!
//! let wrist = Reciprocal::thesis_wrist(thesis::WRIST_COORDINATE);
//! let mut row = qp.a.row_mut(2);
//! qp.b[2] = wrist
//!     .write_row(&gamma, &gamma_dot, drift.as_slice(), input_map.as_view(), row.columns_mut(0, m))
//!     .unwrap();
//! // Only the wrist's own input appears. The wrist closes in on θ = 0 (ḣ < 0), so ∂B/∂ḣ < 0
//! // and a < 0: the row is a lower bound on ũ₅, the acceleration away from the singularity.
//! assert!(qp.a[(2, 5)] < 0.0);
//! assert_eq!(qp.a[(2, 0)], 0.0);
//! ```

use crate::thesis;
use nalgebra::{DMatrixView, Dyn, MatrixViewMut, U1};
use thiserror::Error;

mod manipulability;
mod sampled;
pub use manipulability::TaskManipulability;
pub use sampled::Sampled;

/// A mutable row of `m` entries, as `DMatrix::row_mut(i)` (and `.columns_mut(0, m)` of it)
/// gives: the place where [`Barrier::write_row`] writes `a` of the row `a ũ ≤ b` of (4.48).
pub type RowMut<'a> = MatrixViewMut<'a, f64, U1, Dyn, U1, Dyn>;

/// Why a barrier could not be built or could not write its row of (4.48).
#[derive(Clone, Debug, Error, PartialEq)]
pub enum BarrierError {
    /// An argument's length does not match Γ's (or `a`'s does not match the input map's columns).
    #[error("{what} has length {found}, expected {expected}")]
    Shape {
        /// "Γ̇", "Δ", "H V_map" (rows) or "a" (the input map's columns).
        what: &'static str,
        /// The length expected.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// The configuration function reads a coordinate that Γ does not have.
    #[error("the function reads Γ[{index}] but Γ has {len} coordinates")]
    Coordinate {
        /// The coordinate read.
        index: usize,
        /// Γ's length.
        len: usize,
    },
    /// The reciprocal barrier (4.38) is defined only inside the safe set, `h > 0`.
    #[error(
        "h = {h} is not positive: the reciprocal barrier (4.38) is undefined outside the safe set"
    )]
    Outside {
        /// The value of h.
        h: f64,
    },
    /// An input read, or the row computed from it, is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// "Γ", "Γ̇", "Δ", "H V_map" or "row".
        what: &'static str,
    },
    /// A parameter of a barrier or configuration function is out of its range.
    #[error("{name} = {value}: {reason}")]
    Parameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
}

/// A configuration function `h(Γ)` of (4.34), the foundation of a barrier (4.35): smooth,
/// positive in the safe set (4.33), zero on its boundary, reading a few coordinates of Γ. Its
/// gradient and Hessian are given analytically, for `ḣ = ∇h · Γ̇` and
/// `ḧ = ∇h · Γ̈ + Γ̇ᵀ ∇²h Γ̇` (the relative-degree-2 derivatives of (4.9)–(4.10)).
///
/// [`Barrier::write_row`] checks that Γ holds every index of [`Self::coordinates`] before it
/// calls the other methods; called directly with a shorter Γ, the built-ins return NaN.
pub trait Configuration {
    /// The indices of Γ that `h` reads.
    fn coordinates(&self) -> &[usize];
    /// `h(Γ)` (4.34).
    fn h(&self, gamma: &[f64]) -> f64;
    /// Calls `f(k, ∂h/∂Γ_k)` for each coordinate `k` that `h` reads: the gradient of (4.34).
    fn gradient(&self, gamma: &[f64], f: &mut dyn FnMut(usize, f64));
    /// `vᵀ ∇²h(Γ) v`: with `v = Γ̇`, the part of `ḧ` that the input does not touch.
    fn curvature(&self, gamma: &[f64], v: &[f64]) -> f64;
}

impl<T: Configuration + ?Sized> Configuration for &T {
    fn coordinates(&self) -> &[usize] {
        (**self).coordinates()
    }
    fn h(&self, gamma: &[f64]) -> f64 {
        (**self).h(gamma)
    }
    fn gradient(&self, gamma: &[f64], f: &mut dyn FnMut(usize, f64)) {
        (**self).gradient(gamma, f)
    }
    fn curvature(&self, gamma: &[f64], v: &[f64]) -> f64 {
        (**self).curvature(gamma, v)
    }
}

impl<T: Configuration + ?Sized> Configuration for Box<T> {
    fn coordinates(&self) -> &[usize] {
        (**self).coordinates()
    }
    fn h(&self, gamma: &[f64]) -> f64 {
        (**self).h(gamma)
    }
    fn gradient(&self, gamma: &[f64], f: &mut dyn FnMut(usize, f64)) {
        (**self).gradient(gamma, f)
    }
    fn curvature(&self, gamma: &[f64], v: &[f64]) -> f64 {
        (**self).curvature(gamma, v)
    }
}

/// The shape of a built-in configuration function of one coordinate θ, `h(θ)` with its
/// analytic `h'` and `h''` (4.34).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// `h = sin²θ`, zero at θ = kπ: the thesis's elbow function `h_e` (4.34), and the wrist
    /// function that guards both singularities θ₅ = 0 and θ₅ = π. `h' = sin 2θ`,
    /// `h'' = 2 cos 2θ`.
    SinSquared,
    /// `h = sin²(θ/2)`, zero at θ = 2kπ only: the thesis's wrist function `h_w` (4.34), which
    /// leaves θ₅ = π unguarded although the wrist is singular there too. `h' = ½ sin θ`,
    /// `h'' = ½ cos θ`.
    SinSquaredHalf,
    /// `h = (θ − min)(max − θ)`, positive strictly between the limits: a joint-limit barrier.
    /// `h' = min + max − 2θ`, `h'' = −2`.
    Limits {
        /// The lower limit θ_min.
        min: f64,
        /// The upper limit θ_max.
        max: f64,
    },
    /// `h = |θ − kπ|`, the distance \[rad\] from θ to the nearest multiple kπ of π: zero where
    /// `sin²θ` is, so `h ≥ θ_m` is the same set as `sin²θ ≥ sin²θ_m` (θ_m ≤ π/2), but with
    /// `h' = ±1` and `h'' = 0` between the kinks at θ = π/2 + kπ, the points farthest from
    /// both singular angles. Why it exists: at the top of `sin²θ` (θ = π/2) the gradient
    /// vanishes while the curvature term `h'' θ̇² = −2θ̇²` does not, so a second-order condition
    /// such as [`Exponential`]'s `ḧ + k₁ ḣ + k₀ (h − h_min) ≥ 0` loses its input there
    /// (`a → 0`) while its right-hand side stays positive whenever `2θ̇² > k₀ (1 − h_min)`:
    /// the QP then asks for unbounded torques far from any singularity. On this function the
    /// row's input term `h' θ̈` never vanishes (docs/study.md, "The hump").
    SingularDistance,
}

impl Shape {
    /// `[h(θ), h'(θ), h''(θ)]` for (4.34) and the limits above.
    pub fn eval(&self, theta: f64) -> [f64; 3] {
        match *self {
            Shape::SinSquared => {
                let s = theta.sin();
                let (s2, c2) = (2.0 * theta).sin_cos();
                [s * s, s2, 2.0 * c2]
            }
            Shape::SinSquaredHalf => {
                let s = (0.5 * theta).sin();
                let (st, ct) = theta.sin_cos();
                [s * s, 0.5 * st, 0.5 * ct]
            }
            Shape::Limits { min, max } => {
                [(theta - min) * (max - theta), min + max - 2.0 * theta, -2.0]
            }
            Shape::SingularDistance => {
                let r = theta - std::f64::consts::PI * (theta / std::f64::consts::PI).round();
                [r.abs(), r.signum(), 0.0]
            }
        }
    }
}

/// A built-in configuration function of one coordinate θ = `Γ[index]` (4.34).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointFunction {
    index: [usize; 1],
    shape: Shape,
}

impl JointFunction {
    /// The thesis's elbow function `h_e(θ₃) = sin²θ₃` (4.34) on `Γ[index]` (the thesis model's
    /// elbow is [`thesis::ELBOW_COORDINATE`]); zero at θ₃ = kπ (4.33).
    pub fn elbow(index: usize) -> Self {
        Self {
            index: [index],
            shape: Shape::SinSquared,
        }
    }

    /// The thesis's wrist function `h_w(θ₅) = sin²(θ₅/2)` (4.34) on `Γ[index]` (the thesis
    /// model's wrist 2 is [`thesis::WRIST_COORDINATE`]); zero at θ₅ = 2kπ only (4.33), so the
    /// singularity at θ₅ = π is not guarded. Prefer [`Self::wrist`].
    pub fn thesis_wrist(index: usize) -> Self {
        Self {
            index: [index],
            shape: Shape::SinSquaredHalf,
        }
    }

    /// A wrist function `sin²θ₅` on `Γ[index]` that vanishes at both wrist singularities
    /// θ₅ = 0 and θ₅ = π (the form of the thesis's `h_e` (4.34), applied to the wrist).
    pub fn wrist(index: usize) -> Self {
        Self {
            index: [index],
            shape: Shape::SinSquared,
        }
    }

    /// The distance `|θ − kπ|` \[rad\] of `Γ[index]` from the nearest multiple of π
    /// ([`Shape::SingularDistance`]): the wrist's or elbow's singular angles as `sin²θ` guards
    /// them, without its vanishing gradient at θ = π/2.
    pub fn singular_distance(index: usize) -> Self {
        Self {
            index: [index],
            shape: Shape::SingularDistance,
        }
    }

    /// A joint-limit function `(θ − min)(max − θ)` on `Γ[index]`. Refuses limits that are not
    /// finite or not `min < max`.
    pub fn limits(index: usize, min: f64, max: f64) -> Result<Self, BarrierError> {
        if !min.is_finite() {
            return Err(parameter("min", min, "must be finite"));
        }
        if !(max.is_finite() && max > min) {
            return Err(parameter("max", max, "must be finite and above min"));
        }
        Ok(Self {
            index: [index],
            shape: Shape::Limits { min, max },
        })
    }

    /// Any [`Shape`] on `Γ[index]`. The limits of [`Shape::Limits`] are not checked here.
    pub fn new(index: usize, shape: Shape) -> Self {
        Self {
            index: [index],
            shape,
        }
    }

    /// The coordinate θ = `Γ[index]` that h (4.34) reads.
    pub fn index(&self) -> usize {
        self.index[0]
    }

    /// The shape of h (4.34).
    pub fn shape(&self) -> Shape {
        self.shape
    }

    fn eval(&self, gamma: &[f64]) -> [f64; 3] {
        self.shape
            .eval(gamma.get(self.index[0]).copied().unwrap_or(f64::NAN))
    }
}

/// `Configuration` for a function of one coordinate θ = `Γ[index[0]]` whose `eval(Γ)` gives
/// `[h(θ), h'(θ), h''(θ)]`: `∇h` has the one entry `h'`, and `vᵀ∇²h v = h'' v_k²`.
macro_rules! one_coordinate_configuration {
    ($($generics:tt)*) => {
        $($generics)* {
            fn coordinates(&self) -> &[usize] {
                &self.index
            }
            fn h(&self, gamma: &[f64]) -> f64 {
                self.eval(gamma)[0]
            }
            fn gradient(&self, gamma: &[f64], f: &mut dyn FnMut(usize, f64)) {
                f(self.index[0], self.eval(gamma)[1]);
            }
            fn curvature(&self, gamma: &[f64], v: &[f64]) -> f64 {
                let w = v.get(self.index[0]).copied().unwrap_or(f64::NAN);
                self.eval(gamma)[2] * w * w
            }
        }
    };
}

one_coordinate_configuration!(impl Configuration for JointFunction);

/// A configuration function of one coordinate θ = `Γ[index]` from a closure returning
/// `[h(θ), h'(θ), h''(θ)]`, for any `h` of the kind (4.34) that the built-ins do not cover.
#[derive(Clone, Copy)]
pub struct FnConfiguration<F> {
    index: [usize; 1],
    f: F,
}

impl<F: Fn(f64) -> [f64; 3]> FnConfiguration<F> {
    /// `h` on `Γ[index]`, `f(θ) = [h(θ), h'(θ), h''(θ)]`.
    pub fn new(index: usize, f: F) -> Self {
        Self { index: [index], f }
    }

    fn eval(&self, gamma: &[f64]) -> [f64; 3] {
        match gamma.get(self.index[0]) {
            Some(&theta) => (self.f)(theta),
            None => [f64::NAN; 3],
        }
    }
}

impl<F> std::fmt::Debug for FnConfiguration<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FnConfiguration")
            .field("index", &self.index[0])
            .finish_non_exhaustive()
    }
}

one_coordinate_configuration!(impl<F: Fn(f64) -> [f64; 3]> Configuration for FnConfiguration<F>);

/// A barrier of relative degree 2 on the joint coordinates: it turns the state into one row
/// `a ũ ≤ b` of the CLF-CBF-QP (4.48) (the rows of (4.44)). Object safe, so a controller can
/// hold `Vec<Box<dyn Barrier>>`.
pub trait Barrier {
    /// `h(Γ)` (4.34), for logging; NaN if Γ lacks a coordinate h reads.
    fn h(&self, gamma: &[f64]) -> f64;

    /// `ḣ = ∇h(Γ) · Γ̇`, for logging; NaN if Γ or Γ̇ lacks a coordinate h reads.
    fn h_dot(&self, gamma: &[f64], gamma_dot: &[f64]) -> f64;

    /// The barrier's own scalar, for logging: `B` (4.38) for [`Reciprocal`] (+∞ when h ≤ 0),
    /// `h − h_min` for [`Exponential`].
    fn value(&self, gamma: &[f64], gamma_dot: &[f64]) -> f64;

    /// Writes `a` (length m) and returns `b` so that `a ũ ≤ b` is the barrier condition, given
    /// Γ and Γ̇ (length D), the drift `Δ = Γ̈|_{ũ=0}` (length D) and the input map `H V_map`
    /// (D × m) of (3.49). Allocates nothing. If h's coordinates do not move with the input
    /// (`∇hᵀ H V_map = 0`, the relative degree is not 2) `a` is zero and the row is
    /// `0 ≤ b`, which the QP may find infeasible.
    fn write_row(
        &self,
        gamma: &[f64],
        gamma_dot: &[f64],
        drift: &[f64],
        input_map: DMatrixView<'_, f64>,
        a: RowMut<'_>,
    ) -> Result<f64, BarrierError>;
}

/// `h`, `ḣ`, `∇h · Δ + Γ̇ᵀ ∇²h Γ̇` (the drift of `ḧ`), and `a ← ∇hᵀ H V_map`: every term of
/// `ḧ = ∇h · (Δ + H V_map ũ) + Γ̇ᵀ ∇²h Γ̇`, from one pass over the gradient. Checks shapes and
/// the finiteness of what it reads first.
struct Jet {
    h: f64,
    h_dot: f64,
    h_ddot_drift: f64,
    /// `∇h · Δ`, the part of `h_ddot_drift` that depends on the model's dynamics.
    grad_drift: f64,
}

fn jet<C: Configuration + ?Sized>(
    config: &C,
    gamma: &[f64],
    gamma_dot: &[f64],
    drift: &[f64],
    input_map: &DMatrixView<'_, f64>,
    a: &mut RowMut<'_>,
) -> Result<Jet, BarrierError> {
    let d = gamma.len();
    let m = input_map.ncols();
    for (what, found) in [
        ("Γ̇", gamma_dot.len()),
        ("Δ", drift.len()),
        ("H V_map", input_map.nrows()),
    ] {
        if found != d {
            return Err(BarrierError::Shape {
                what,
                expected: d,
                found,
            });
        }
    }
    if a.ncols() != m {
        return Err(BarrierError::Shape {
            what: "a",
            expected: m,
            found: a.ncols(),
        });
    }
    for &k in config.coordinates() {
        if k >= d {
            return Err(BarrierError::Coordinate { index: k, len: d });
        }
        for (what, ok) in [
            ("Γ", gamma[k].is_finite()),
            ("Γ̇", gamma_dot[k].is_finite()),
            ("Δ", drift[k].is_finite()),
            ("H V_map", input_map.row(k).iter().all(|v| v.is_finite())),
        ] {
            if !ok {
                return Err(BarrierError::NonFinite { what });
            }
        }
    }
    a.fill(0.0);
    let (mut h_dot, mut grad_drift) = (0.0, 0.0);
    config.gradient(gamma, &mut |k, g| {
        h_dot += g * gamma_dot[k];
        grad_drift += g * drift[k];
        for j in 0..m {
            a[j] += g * input_map[(k, j)];
        }
    });
    Ok(Jet {
        h: config.h(gamma),
        h_dot,
        h_ddot_drift: grad_drift + config.curvature(gamma, gamma_dot),
        grad_drift,
    })
}

fn h_dot_of<C: Configuration + ?Sized>(config: &C, gamma: &[f64], gamma_dot: &[f64]) -> f64 {
    if config
        .coordinates()
        .iter()
        .any(|&k| k >= gamma.len() || k >= gamma_dot.len())
    {
        return f64::NAN;
    }
    let mut h_dot = 0.0;
    config.gradient(gamma, &mut |k, g| h_dot += g * gamma_dot[k]);
    h_dot
}

fn finite_row(a: &RowMut<'_>, b: f64) -> Result<f64, BarrierError> {
    if b.is_finite() && a.iter().all(|v| v.is_finite()) {
        Ok(b)
    } else {
        Err(BarrierError::NonFinite { what: "row" })
    }
}

fn parameter(name: &'static str, value: f64, reason: &'static str) -> BarrierError {
    BarrierError::Parameter {
        name,
        value,
        reason,
    }
}

/// The tunable scalars of the thesis's reciprocal barrier: `α`, `b` of `E(ḣ)` (4.37) and `γ`
/// of the condition `Ḃ ≤ γ/B` (4.44). Table 5.15 calls them `a`, `b`, `c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReciprocalGains {
    /// `α` of (4.37), Table 5.15's `a`: the height of `E(ḣ)`.
    pub alpha: f64,
    /// `b` of (4.37), Table 5.15's `b`: how fast `E(ḣ)` saturates in ḣ.
    pub b: f64,
    /// `γ` of (4.44), Table 5.15's `c`.
    pub gamma: f64,
}

/// The thesis's reciprocal barrier condition (4.35)–(4.44) on a configuration function h:
///
/// ```text
/// B(h, ḣ) = −log(h / (1 + h)) + α b ḣ² / (1 + b ḣ²)        (4.36)–(4.38)
/// Ḃ ≤ γ / B                                                 (4.44), (4.48)
/// ```
///
/// Derivation of the row. With `∂B/∂h = −1 / (h (1 + h))` and
/// `∂B/∂ḣ = 2 α b ḣ / (1 + b ḣ²)²`,
///
/// ```text
/// Ḃ = ∂B/∂h ḣ + ∂B/∂ḣ ḧ,    ḧ = h' θ̈ + h'' θ̇²,    θ̈ = Δ_k + (H V_map)_k ũ
/// ```
///
/// (for a function of more coordinates, `h' θ̈ + h'' θ̇²` becomes `∇h · Γ̈ + Γ̇ᵀ ∇²h Γ̇`), so
/// `Ḃ = L_f B + L_g B ũ` (4.43) with
///
/// ```text
/// a = L_g B = ∂B/∂ḣ h' (H V_map)_k
/// b = γ/B − L_f B = γ/B − (∂B/∂h ḣ + ∂B/∂ḣ (h' Δ_k + h'' θ̇²)).
/// ```
///
/// The thesis writes the condition with a strict `<` (4.44); the row here is `a ũ ≤ b`, as the
/// QP (4.48) needs a closed feasible set.
///
/// B is defined for `h > 0` only: [`Barrier::write_row`] refuses `h ≤ 0`
/// ([`BarrierError::Outside`]). When `ḣ = 0`, `∂B/∂ḣ = 0` and the row is `0 ≤ γ/B`, always
/// satisfied (the case discussed under (4.16)). In continuous time the condition keeps
/// `h > 0`, but it lets B grow without bound (like √(2γt)) while the nominal control pushes
/// toward the boundary, so h can come arbitrarily close to 0 (`docs/thesis-errata.md`); see
/// [`Exponential`] for a guaranteed margin. Close to the boundary the active row gives
/// `ũ = b/a` with `a ∝ ∂B/∂ḣ → 0` as ḣ → 0, a stiff closed loop: on the double integrator of
/// `tests/barrier.rs` the distance reached depends on the integration step down to 1e-5 s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reciprocal<C = JointFunction> {
    config: C,
    gains: ReciprocalGains,
}

impl<C: Configuration> Reciprocal<C> {
    /// The reciprocal barrier (4.38) on `config`. Refuses gains that are not finite and
    /// positive.
    pub fn new(config: C, gains: ReciprocalGains) -> Result<Self, BarrierError> {
        for (name, value) in [
            ("alpha", gains.alpha),
            ("b", gains.b),
            ("gamma", gains.gamma),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(parameter(name, value, "must be finite and positive"));
            }
        }
        Ok(Self { config, gains })
    }

    /// The configuration function h (4.34) under B (4.38).
    pub fn config(&self) -> &C {
        &self.config
    }

    /// The gains α, b of (4.37) and γ of (4.44).
    pub fn gains(&self) -> ReciprocalGains {
        self.gains
    }

    /// `[B, ∂B/∂h, ∂B/∂ḣ]` of (4.38) at `(h, ḣ)`, for `h > 0`.
    fn partials(&self, h: f64, h_dot: f64) -> [f64; 3] {
        let ReciprocalGains { alpha, b, .. } = self.gains;
        let s = 1.0 + b * h_dot * h_dot;
        [
            (1.0 / h).ln_1p() + alpha * b * h_dot * h_dot / s,
            -1.0 / (h * (1.0 + h)),
            2.0 * alpha * b * h_dot / (s * s),
        ]
    }
}

impl Reciprocal<JointFunction> {
    /// The thesis's elbow barrier `B_e` (4.39) on `Γ[index]` (`h_e = sin²θ₃`), with Table 5.15's
    /// elbow values `a_e = b_e = c_e = 1`.
    pub fn thesis_elbow(index: usize) -> Self {
        Self {
            config: JointFunction::elbow(index),
            gains: thesis::ELBOW_GAINS,
        }
    }

    /// The thesis's wrist barrier `B_w` (4.40) on `Γ[index]` (`h_w = sin²(θ₅/2)`, which leaves
    /// θ₅ = π unguarded), with Table 5.15's wrist values `a_w = 150`, `b_w = 50`, `c_w = 10`.
    pub fn thesis_wrist(index: usize) -> Self {
        Self {
            config: JointFunction::thesis_wrist(index),
            gains: thesis::WRIST_GAINS,
        }
    }
}

impl<C: Configuration> Barrier for Reciprocal<C> {
    fn h(&self, gamma: &[f64]) -> f64 {
        self.config.h(gamma)
    }

    fn h_dot(&self, gamma: &[f64], gamma_dot: &[f64]) -> f64 {
        h_dot_of(&self.config, gamma, gamma_dot)
    }

    fn value(&self, gamma: &[f64], gamma_dot: &[f64]) -> f64 {
        let h = self.config.h(gamma);
        if h > 0.0 {
            self.partials(h, h_dot_of(&self.config, gamma, gamma_dot))[0]
        } else if h.is_nan() {
            f64::NAN
        } else {
            f64::INFINITY
        }
    }

    /// The row of (4.44): `a = ∂B/∂ḣ ∇hᵀ H V_map`,
    /// `b = γ/B − ∂B/∂h ḣ − ∂B/∂ḣ (∇h · Δ + Γ̇ᵀ ∇²h Γ̇)`.
    fn write_row(
        &self,
        gamma: &[f64],
        gamma_dot: &[f64],
        drift: &[f64],
        input_map: DMatrixView<'_, f64>,
        mut a: RowMut<'_>,
    ) -> Result<f64, BarrierError> {
        let j = jet(&self.config, gamma, gamma_dot, drift, &input_map, &mut a)?;
        if j.h.is_nan() || j.h <= 0.0 {
            return Err(BarrierError::Outside { h: j.h });
        }
        let [b_value, db_dh, db_dh_dot] = self.partials(j.h, j.h_dot);
        a *= db_dh_dot;
        let b = self.gains.gamma / b_value - (db_dh * j.h_dot + db_dh_dot * j.h_ddot_drift);
        finite_row(&a, b)
    }
}

/// An exponential (high-order) control barrier function on `e = h − h_min`, beyond the
/// thesis:
///
/// ```text
/// ë + k₁ ė + k₀ e = ḧ + k₁ ḣ + k₀ (h − h_min) ≥ 0,      k₁, k₀ > 0,
/// ```
///
/// the relative-degree-2 exponential CBF (Nguyen & Sreenath 2016). With
/// `ḧ = ∇h · (Δ + H V_map ũ) + Γ̇ᵀ ∇²h Γ̇` (for one coordinate, `h' θ̈ + h'' θ̇²`), the row
/// `a ũ ≤ b` is the condition with its sign turned:
///
/// ```text
/// a = −∇hᵀ H V_map               (one coordinate: −h' (H V_map)_k)
/// b = ∇h · Δ + Γ̇ᵀ ∇²h Γ̇ + k₁ ḣ + k₀ (h − h_min),
/// ```
///
/// so `a ũ − b = −(ḧ + k₁ ḣ + k₀ (h − h_min))`.
///
/// Guarantee. Choose `k₁² ≥ 4 k₀` (recommended; [`Self::critically_damped`] takes
/// `k₁ = 2λ, k₀ = λ²`): then `s² + k₁ s + k₀ = (s + λ₁)(s + λ₂)` with real `λ₁ ≥ λ₂ > 0`, and
/// with `z = ė + λ₁ e` the condition reads `ż + λ₂ z ≥ 0`. So if the state starts in the set
/// `e ≥ 0, ė + λ₁ e ≥ 0` ([`Self::in_invariant_set`]), z stays ≥ 0, hence `ė ≥ −λ₁ e` and
/// `h ≥ h_min` for all time. With `k₁² < 4 k₀` the impulse response of the comparison system
/// oscillates and no such set exists in this simple form. Unlike [`Reciprocal`], the row is
/// defined for any h (below h_min it pushes back), so a discretization overshoot is repaired
/// rather than refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exponential<C = JointFunction> {
    config: C,
    h_min: f64,
    k1: f64,
    k0: f64,
}

impl<C: Configuration> Exponential<C> {
    /// The exponential CBF `ḧ + k₁ ḣ + k₀ (h − h_min) ≥ 0` on `config`. Refuses a non-finite
    /// `h_min` and gains that are not finite and positive (it does not insist on
    /// `k₁² ≥ 4 k₀`; see the type's documentation).
    pub fn new(config: C, h_min: f64, k1: f64, k0: f64) -> Result<Self, BarrierError> {
        if !h_min.is_finite() {
            return Err(parameter("h_min", h_min, "must be finite"));
        }
        for (name, value) in [("k1", k1), ("k0", k0)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(parameter(name, value, "must be finite and positive"));
            }
        }
        Ok(Self {
            config,
            h_min,
            k1,
            k0,
        })
    }

    /// The exponential CBF with the double root `λ`: `k₁ = 2λ`, `k₀ = λ²` (`k₁² = 4k₀`, the
    /// fastest non-oscillating choice for a given `k₀`).
    pub fn critically_damped(config: C, h_min: f64, lambda: f64) -> Result<Self, BarrierError> {
        if !(lambda.is_finite() && lambda > 0.0) {
            return Err(parameter("lambda", lambda, "must be finite and positive"));
        }
        Self::new(config, h_min, 2.0 * lambda, lambda * lambda)
    }

    /// The configuration function h (4.34) under the condition.
    pub fn config(&self) -> &C {
        &self.config
    }

    /// The margin `h_min` of `ḧ + k₁ ḣ + k₀ (h − h_min) ≥ 0`.
    pub fn h_min(&self) -> f64 {
        self.h_min
    }

    /// The gains `(k₁, k₀)` of `ḧ + k₁ ḣ + k₀ (h − h_min) ≥ 0`.
    pub fn gains(&self) -> (f64, f64) {
        (self.k1, self.k0)
    }

    /// The larger root `λ₁ = (k₁ + √(k₁² − 4k₀)) / 2` of `s² + k₁ s + k₀`, if both roots are
    /// real (`k₁² ≥ 4k₀`); `None` otherwise.
    pub fn certified_rate(&self) -> Option<f64> {
        let disc = self.k1 * self.k1 - 4.0 * self.k0;
        (disc >= 0.0).then(|| 0.5 * (self.k1 + disc.sqrt()))
    }

    /// Whether `(Γ, Γ̇)` lies in the forward-invariant set `h − h_min ≥ 0`,
    /// `ḣ + λ₁ (h − h_min) ≥ 0` that the condition certifies (see the type's documentation).
    /// Always false when `k₁² < 4k₀` or when Γ lacks a coordinate.
    pub fn in_invariant_set(&self, gamma: &[f64], gamma_dot: &[f64]) -> bool {
        let Some(lambda) = self.certified_rate() else {
            return false;
        };
        let e = self.config.h(gamma) - self.h_min;
        e >= 0.0 && h_dot_of(&self.config, gamma, gamma_dot) + lambda * e >= 0.0
    }
}

impl<C: Configuration> Barrier for Exponential<C> {
    fn h(&self, gamma: &[f64]) -> f64 {
        self.config.h(gamma)
    }

    fn h_dot(&self, gamma: &[f64], gamma_dot: &[f64]) -> f64 {
        h_dot_of(&self.config, gamma, gamma_dot)
    }

    fn value(&self, gamma: &[f64], _gamma_dot: &[f64]) -> f64 {
        self.config.h(gamma) - self.h_min
    }

    /// The row `a = −∇hᵀ H V_map`, `b = ∇h · Δ + Γ̇ᵀ ∇²h Γ̇ + k₁ ḣ + k₀ (h − h_min)`.
    fn write_row(
        &self,
        gamma: &[f64],
        gamma_dot: &[f64],
        drift: &[f64],
        input_map: DMatrixView<'_, f64>,
        mut a: RowMut<'_>,
    ) -> Result<f64, BarrierError> {
        let j = jet(&self.config, gamma, gamma_dot, drift, &input_map, &mut a)?;
        a.neg_mut();
        let b = j.h_ddot_drift + self.k1 * j.h_dot + self.k0 * (j.h - self.h_min);
        finite_row(&a, b)
    }
}
