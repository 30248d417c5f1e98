//! The state equation `ẋ = f(x, u, w)` (2.96) and two integrators: fixed-step RK4 and adaptive
//! Dormand–Prince 5(4). Both keep the base pose on the unit dual-quaternion set after every
//! step and own their stage buffers, so stepping does not allocate.

use nalgebra::DVector;
use thiserror::Error;

use crate::dynamics::{Poses, forward_dynamics_with};
use crate::error::DynamicsError;
use crate::{Input, Model, State, Terms, Workspace, forward_dynamics, solve};

/// `ẋ = f(x, u, w)` (2.96): `[q̇_{o_1/I} = ½ q_{o_1/I} ω^{o_1} (2.43), Γ̇ (2.58), 𝒴̇ (2.95)]`,
/// written into `x_dot` (length of the state).
pub fn state_derivative(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    input: &Input,
    x_dot: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    forward_dynamics(model, ws, state, input)?;
    write_state_derivative(model, ws, state, x_dot);
    Ok(())
}

/// [`state_derivative`] for an integrator's stage: the same `ẋ`, bit for bit, but the
/// workspace's inertial poses ([`Workspace::body_pose`], [`Workspace::joint_frame_pose`]) are
/// not made — they keep those of the last kinematics evaluation — which saves two
/// dual-quaternion products per joint. For a right-hand side whose caller reads nothing of
/// the workspace but `ẋ`.
pub fn stage_derivative(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    input: &Input,
    x_dot: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    forward_dynamics_with(model, ws, state, input, Poses::Skipped)?;
    write_state_derivative(model, ws, state, x_dot);
    Ok(())
}

/// [`state_derivative`] from the last [`factorize`](crate::factorize) of `ws`, which must
/// have been at `state`: one [`solve`], no factorization. For a controller that has just
/// factorized the dynamics at the state the integrator starts from (RK4's first stage at a
/// control instant).
pub fn state_derivative_factorized(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    input: &Input,
    x_dot: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    solve(model, ws, state, input, Terms::DriftAndInput)?;
    write_state_derivative(model, ws, state, x_dot);
    Ok(())
}

/// Packs (2.96) from the dynamics just solved in `ws`.
fn write_state_derivative(model: &Model, ws: &Workspace, state: &State, x_dot: &mut DVector<f64>) {
    let q_dot = state.q_base().derivative_local(state.y(0));
    x_dot.fixed_rows_mut::<8>(0).copy_from(&q_dot.to_vec8());
    let d = model.dof();
    x_dot.rows_mut(8, d).copy_from(ws.gamma_dot());
    for i in 0..model.n_bodies() {
        x_dot
            .fixed_rows_mut::<8>(8 + d + 8 * i)
            .copy_from(&ws.y_dot(i).to_vec8());
    }
}

/// Why integration stopped.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum IntegrationError {
    /// The right-hand side failed.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The adaptive step fell below its minimum: the tolerances cannot be met.
    #[error("step size {h:e} s at t = {t} s fell below the minimum {h_min:e} s")]
    StepTooSmall {
        /// Time reached.
        t: f64,
        /// Step that was refused.
        h: f64,
        /// The minimum.
        h_min: f64,
    },
    /// The adaptive step was rejected `rejected` times in a row without one accepted: the
    /// state equation is too stiff or not smooth for the tolerances.
    #[error("{rejected} steps rejected in a row at t = {t} s (step size {h:e} s)")]
    TooManyRejections {
        /// Time reached.
        t: f64,
        /// The last step size tried.
        h: f64,
        /// Consecutive rejections.
        rejected: usize,
    },
    /// The caller's `stop` asked to end the integration (a signal, a step budget).
    #[error("stopped at t = {t} s")]
    Stopped {
        /// Time reached: the state is the one at this time.
        t: f64,
    },
    /// A bad setting.
    #[error("{0}")]
    Settings(&'static str),
}

/// Classic fourth-order Runge–Kutta with a fixed step.
#[derive(Clone, Debug)]
pub struct Rk4 {
    k: [DVector<f64>; 4],
    stage: State,
}

impl Rk4 {
    /// Buffers for states of `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.state_len();
        Self {
            k: std::array::from_fn(|_| DVector::zeros(n)),
            stage: State::new(model),
        }
    }

    /// One step of size `h` from `t`: `x ← x + h/6 (k₁ + 2k₂ + 2k₃ + k₄)`, then the base pose is
    /// projected onto the unit set. `f(t, x, ẋ)` evaluates the state equation.
    pub fn step<F>(
        &mut self,
        mut f: F,
        state: &mut State,
        t: f64,
        h: f64,
    ) -> Result<(), IntegrationError>
    where
        F: FnMut(f64, &State, &mut DVector<f64>) -> Result<(), DynamicsError>,
    {
        let [k1, k2, k3, k4] = &mut self.k;
        f(t, state, k1)?;
        self.stage.x.copy_from(&state.x);
        self.stage.x.axpy(0.5 * h, k1, 1.0);
        f(t + 0.5 * h, &self.stage, k2)?;
        self.stage.x.copy_from(&state.x);
        self.stage.x.axpy(0.5 * h, k2, 1.0);
        f(t + 0.5 * h, &self.stage, k3)?;
        self.stage.x.copy_from(&state.x);
        self.stage.x.axpy(h, k3, 1.0);
        f(t + h, &self.stage, k4)?;
        state.x.axpy(h / 6.0, k1, 1.0);
        state.x.axpy(h / 3.0, k2, 1.0);
        state.x.axpy(h / 3.0, k3, 1.0);
        state.x.axpy(h / 6.0, k4, 1.0);
        state.normalize_base();
        Ok(())
    }
}

/// Counters of an adaptive integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Evaluations of the state equation.
    pub evaluations: usize,
}

// Dormand & Prince (1980), "A family of embedded Runge-Kutta formulae", the 5(4) pair.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order weights (the last row of `A`, FSAL) minus the embedded fourth-order ones.
const E: [f64; 7] = [
    35.0 / 384.0 - 5179.0 / 57600.0,
    0.0,
    500.0 / 1113.0 - 7571.0 / 16695.0,
    125.0 / 192.0 - 393.0 / 640.0,
    -2187.0 / 6784.0 + 92097.0 / 339200.0,
    11.0 / 84.0 - 187.0 / 2100.0,
    -1.0 / 40.0,
];

/// Smallest step [`DormandPrince`] takes by default \[s\].
pub const DEFAULT_H_MIN: f64 = 1e-12;
/// Consecutive rejected steps after which [`DormandPrince`] gives up by default.
pub const DEFAULT_MAX_REJECTED: usize = 100;

/// Adaptive Dormand–Prince 5(4) with a mixed error test `|e_i| ≤ atol + rtol |x_i|` (RMS norm).
#[derive(Clone, Debug)]
pub struct DormandPrince {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Smallest step allowed \[s\]: a step the error control shrinks below it, accepted or not,
    /// ends the integration ([`IntegrationError::StepTooSmall`]); the last step of an interval,
    /// shortened to land on its end, is exempt.
    pub h_min: f64,
    /// Largest step allowed \[s\].
    pub h_max: f64,
    /// Consecutive rejections allowed ([`IntegrationError::TooManyRejections`] beyond).
    pub max_rejected: usize,
    h: f64,
    k: [DVector<f64>; 7],
    stage: State,
    stats: StepStats,
}

impl DormandPrince {
    /// Buffers for states of `model`, with the tolerances `rtol` and `atol`.
    pub fn new(model: &Model, rtol: f64, atol: f64) -> Self {
        let n = model.state_len();
        Self {
            rtol,
            atol,
            h_min: DEFAULT_H_MIN,
            h_max: f64::INFINITY,
            max_rejected: DEFAULT_MAX_REJECTED,
            h: 0.0,
            k: std::array::from_fn(|_| DVector::zeros(n)),
            stage: State::new(model),
            stats: StepStats::default(),
        }
    }

    /// Counters since construction.
    pub fn stats(&self) -> StepStats {
        self.stats
    }

    /// Integrates from `*t` to exactly `t_end` (the last step is shortened to land on it), with
    /// steps chosen to meet the tolerances; `*t` is advanced. After every accepted step the base
    /// pose is projected onto the unit set and `on_step(t, state)` runs; it may change the state
    /// (e.g. [`crate::project_velocities`]), since each step starts from a fresh derivative. A
    /// controller at a fixed rate calls this once per period with its command held (zero-order
    /// hold).
    pub fn advance<F, S>(
        &mut self,
        f: F,
        state: &mut State,
        t: &mut f64,
        t_end: f64,
        on_step: S,
    ) -> Result<(), IntegrationError>
    where
        F: FnMut(f64, &State, &mut DVector<f64>) -> Result<(), DynamicsError>,
        S: FnMut(f64, &mut State),
    {
        self.advance_or_stop(f, state, t, t_end, on_step, |_| false)
    }

    /// [`Self::advance`], asking `stop(t)` before every attempted step: when it answers true the
    /// integration ends with [`IntegrationError::Stopped`] at the last accepted step (`*t` and
    /// `state` are that step's). So a signal or a budget ends even a step size that has
    /// collapsed, between two attempts.
    pub fn advance_or_stop<F, S, P>(
        &mut self,
        mut f: F,
        state: &mut State,
        t: &mut f64,
        t_end: f64,
        mut on_step: S,
        mut stop: P,
    ) -> Result<(), IntegrationError>
    where
        F: FnMut(f64, &State, &mut DVector<f64>) -> Result<(), DynamicsError>,
        S: FnMut(f64, &mut State),
        P: FnMut(f64) -> bool,
    {
        if !(self.rtol > 0.0 && self.atol >= 0.0) {
            return Err(IntegrationError::Settings(
                "Dormand-Prince needs rtol > 0 and atol >= 0",
            ));
        }
        if self.h <= 0.0 {
            self.h = (1e-3 * (t_end - *t)).clamp(self.h_min, 1e-2);
        }
        let mut rejected = 0;
        while *t < t_end {
            if stop(*t) {
                return Err(IntegrationError::Stopped { t: *t });
            }
            let remaining = t_end - *t;
            let last = self.h >= remaining;
            let h = if last {
                remaining
            } else {
                self.h.min(self.h_max)
            };
            let err = self.attempt(&mut f, state, *t, h)?;
            self.stats.evaluations += 7;
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                self.stats.accepted += 1;
                rejected = 0;
                *t = if last { t_end } else { *t + h };
                std::mem::swap(&mut state.x, &mut self.stage.x);
                state.normalize_base();
                on_step(*t, state);
                if !last {
                    self.h = (h * factor).min(self.h_max);
                }
                if self.h < self.h_min {
                    return Err(IntegrationError::StepTooSmall {
                        t: *t,
                        h: self.h,
                        h_min: self.h_min,
                    });
                }
            } else {
                self.stats.rejected += 1;
                rejected += 1;
                // A NaN error norm (a diverged stage) shrinks the step like a large one.
                self.h = h * if factor.is_nan() {
                    0.2
                } else {
                    factor.min(1.0)
                };
                if self.h < self.h_min {
                    return Err(IntegrationError::StepTooSmall {
                        t: *t,
                        h: self.h,
                        h_min: self.h_min,
                    });
                }
                if rejected >= self.max_rejected {
                    return Err(IntegrationError::TooManyRejections {
                        t: *t,
                        h: self.h,
                        rejected,
                    });
                }
            }
        }
        Ok(())
    }

    /// One trial step of size `h`: leaves the fifth-order solution in `self.stage` and returns
    /// the scaled error norm (≤ 1 to accept).
    fn attempt<F>(&mut self, f: &mut F, state: &State, t: f64, h: f64) -> Result<f64, DynamicsError>
    where
        F: FnMut(f64, &State, &mut DVector<f64>) -> Result<(), DynamicsError>,
    {
        for s in 0..7 {
            self.stage.x.copy_from(&state.x);
            for (r, &a) in A[s].iter().enumerate().take(s) {
                if a != 0.0 {
                    self.stage.x.axpy(h * a, &self.k[r], 1.0);
                }
            }
            f(t + C[s] * h, &self.stage, &mut self.k[s])?;
        }
        // Stage 7 was evaluated at the fifth-order solution itself (A's last row = b).
        let mut sum = 0.0;
        let n = state.x.len();
        for i in 0..n {
            let e: f64 = (0..7).map(|s| E[s] * self.k[s][i]).sum::<f64>() * h;
            if e != 0.0 {
                let scale = self.atol + self.rtol * state.x[i].abs().max(self.stage.x[i].abs());
                sum += (e / scale).powi(2);
            }
        }
        Ok((sum / n as f64).sqrt())
    }
}
