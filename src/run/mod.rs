//! The simulation runner: the scenario's controller sampled at its rate with the command held
//! between samples (zero-order hold), the dynamics (2.96) integrated between control and log
//! instants with the disturbances applied at every evaluation, and a [`Sample`] handed to the
//! caller at every log instant. The run always ends with a [`Summary`], also when it fails,
//! diverges or is interrupted.

mod controller;
mod logged;
mod record;
mod watch;

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use smm_control::ControlError;
use smm_dynamics::{
    DormandPrince, DynamicsError, Input, IntegrationError, Model, Rk4, State, Workspace,
    state_derivative, state_from_joints,
};
use thiserror::Error;

use crate::sample::Sample;
use crate::scenario::{Integrator, Scenario};
use crate::summary::Summary;

use controller::Active;
pub use logged::{LogTarget, LoggedRun, simulate_logged};
use record::Recorder;
use watch::Watch;

/// Why a run stopped before its end.
#[derive(Debug, Error)]
pub enum RunError {
    /// The scenario's controller could not be built.
    #[error("building the controller: {0}")]
    Setup(String),
    /// The controller refused a step.
    #[error("t = {t:.4} s: the controller failed: {source}")]
    Control {
        /// Simulated time \[s\].
        t: f64,
        /// What failed.
        source: ControlError,
    },
    /// The integrator or the dynamics failed.
    #[error("t = {t:.4} s: the simulation failed: {source}")]
    Integration {
        /// Simulated time \[s\].
        t: f64,
        /// What failed.
        source: IntegrationError,
    },
    /// The state or the command stopped being finite.
    #[error("t = {t:.4} s: {what} is not finite: the run diverged")]
    Diverged {
        /// Simulated time \[s\].
        t: f64,
        /// "the state" or "the command".
        what: &'static str,
    },
    /// The run took more integration steps than `[limits] steps` allows (an adaptive step
    /// that collapsed).
    #[error("t = {t:.4} s: {steps} integration steps, the limit of `[limits] steps`")]
    Budget {
        /// Simulated time \[s\].
        t: f64,
        /// Steps taken.
        steps: f64,
    },
    /// The caller's sink (the log) refused a sample.
    #[error("t = {t:.4} s: {message}")]
    Sink {
        /// Simulated time \[s\].
        t: f64,
        /// The sink's message.
        message: String,
    },
}

/// What a run returns: its summary, and the error that stopped it early, if any.
#[derive(Debug)]
pub struct RunOutput {
    /// The figures of the run (`outcome` says how it ended).
    pub summary: Summary,
    /// The error that stopped the run, if one did.
    pub error: Option<RunError>,
}

/// The initial state (2.97) of `scenario`: base pose and velocity, Γ, and every body's
/// velocity from the base's and Γ̇ by (5.6).
pub fn initial_state(scenario: &Scenario) -> State {
    let initial = &scenario.initial;
    state_from_joints(
        &scenario.model.model,
        &initial.base_pose,
        &initial.base_velocity,
        initial.gamma.as_slice(),
        initial.gamma_dot.as_slice(),
    )
}

/// Runs `scenario` to its end, or until `interrupt` is set, handing every log instant's
/// sample to `sink` and the fraction of the run done to `progress`. `interrupt` is read before
/// every integration step (RK4) or attempted step (Dormand–Prince), and `progress` is called at
/// every log instant and at least every 50 ms of wall time in between (it may set `interrupt`).
pub fn simulate(
    scenario: &Scenario,
    interrupt: &AtomicBool,
    sink: &mut dyn FnMut(&Sample) -> Result<(), String>,
    progress: &mut dyn FnMut(f64),
) -> RunOutput {
    let wall = Instant::now();
    let mut recorder = Recorder::new(scenario);
    let mut watch = Watch::new(interrupt, progress, scenario.duration);
    let result = Simulation::new(scenario)
        .and_then(|mut sim| sim.run(scenario, &mut watch, &mut recorder, sink));
    let (outcome, error) = match result {
        Ok(true) => ("completed".to_owned(), None),
        Ok(false) => ("interrupted".to_owned(), None),
        Err(e) => (format!("failed: {e}"), Some(e)),
    };
    RunOutput {
        summary: recorder.finish(outcome, wall.elapsed().as_secs_f64()),
        error,
    }
}

/// The state of a run in progress.
struct Simulation<'a> {
    model: &'a Model,
    state: State,
    ws: Workspace,
    controller: Option<Active>,
    /// The command held since the last control instant.
    held: Input,
    /// The input at one evaluation: `held` plus the disturbances.
    evaluated: Input,
    integrator: Stepper,
    x_dot: DVector<f64>,
    jacobian: DMatrix<f64>,
    /// Wall time of the last controller step [µs].
    step_time: f64,
    /// Integration steps taken (RK4 steps, Dormand–Prince attempts), against `[limits] steps`.
    steps: f64,
}

/// How an integration interval ended.
enum Advanced {
    /// At its end, after this many steps.
    Reached(u64),
    /// Stopped by the interrupt.
    Interrupted,
}

enum Stepper {
    Rk4(Rk4, f64),
    DormandPrince(Box<DormandPrince>),
}

impl<'a> Simulation<'a> {
    fn new(scenario: &'a Scenario) -> Result<Self, RunError> {
        let model = &scenario.model.model;
        let state = initial_state(scenario);
        let controller = scenario
            .control
            .as_ref()
            .map(|c| Active::new(model, &state, &c.controller))
            .transpose()
            .map_err(RunError::Setup)?;
        let integrator = match scenario.integrator {
            Integrator::Rk4 { step } => Stepper::Rk4(Rk4::new(model), step),
            Integrator::DormandPrince { rtol, atol } => {
                let mut dopri = DormandPrince::new(model, rtol, atol);
                dopri.h_min = scenario.min_adaptive_step();
                Stepper::DormandPrince(Box::new(dopri))
            }
        };
        Ok(Self {
            model,
            state,
            ws: Workspace::new(model),
            controller,
            held: Input::zero(model),
            evaluated: Input::zero(model),
            integrator,
            x_dot: DVector::zeros(model.state_len()),
            jacobian: DMatrix::zeros(8, model.dof()),
            step_time: 0.0,
            steps: 0.0,
        })
    }

    /// The loop; `Ok(false)` if interrupted.
    fn run(
        &mut self,
        scenario: &Scenario,
        watch: &mut Watch,
        recorder: &mut Recorder,
        sink: &mut dyn FnMut(&Sample) -> Result<(), String>,
    ) -> Result<bool, RunError> {
        let duration = scenario.duration;
        let control_period = scenario.control.as_ref().map(|c| 1.0 / c.rate);
        let log_period = 1.0 / scenario.log.rate;
        let at = |k: u64, period: f64| k as f64 * period;
        let (mut k_control, mut k_log) = (0_u64, 0_u64);
        let mut t = 0.0;
        loop {
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
            if let Some(period) = control_period
                && close(t, at(k_control, period))
            {
                self.control(t, recorder)?;
                k_control += 1;
            }
            if close(t, at(k_log, log_period)) || close(t, duration) {
                let sample = self.sample(scenario, t)?;
                recorder.sample(&sample);
                sink(&sample).map_err(|message| RunError::Sink { t, message })?;
                if close(t, at(k_log, log_period)) {
                    k_log += 1;
                }
            }
            watch.report(t);
            if close(t, duration) || t > duration {
                return Ok(true);
            }
            if watch.interrupted() {
                return Ok(false);
            }
            let mut next = duration.min(at(k_log, log_period));
            if let Some(period) = control_period {
                next = next.min(at(k_control, period));
            }
            let steps = match self.advance(scenario, watch, t, next)? {
                Advanced::Reached(steps) => steps,
                Advanced::Interrupted => return Ok(false),
            };
            if control_period.is_none() {
                recorder.integrator_steps(steps);
            }
            t = next;
            if !self.state.x.iter().all(|v| v.is_finite()) {
                return Err(RunError::Diverged {
                    t,
                    what: "the state",
                });
            }
        }
    }

    /// A control instant: the controller's step, its command held from now on.
    fn control(&mut self, t: f64, recorder: &mut Recorder) -> Result<(), RunError> {
        let Some(controller) = self.controller.as_mut() else {
            return Ok(());
        };
        let start = Instant::now();
        controller
            .step(self.model, &self.state, t)
            .map_err(|source| RunError::Control { t, source })?;
        self.step_time = start.elapsed().as_secs_f64() * 1e6;
        self.held.base_wrench = dq::DualQuaternion::ZERO;
        self.held.joint_actuation.fill(0.0);
        controller.apply(&mut self.held);
        let finite = self.held.joint_actuation.iter().all(|v| v.is_finite())
            && self
                .held
                .base_wrench
                .to_vec8()
                .iter()
                .all(|v| v.is_finite());
        if !finite {
            return Err(RunError::Diverged {
                t,
                what: "the command",
            });
        }
        recorder.control(&self.state, controller, &self.held);
        Ok(())
    }

    /// Integrates from `t` to `t_end` with the command held; returns the steps taken, or
    /// [`Advanced::Interrupted`]. The first evaluation, at the state the controller has
    /// just linearized, reuses that linearization's factorization
    /// ([`smm_control::Linearization::state_derivative`]). The interrupt and the step budget
    /// are checked before every step.
    fn advance(
        &mut self,
        scenario: &Scenario,
        watch: &mut Watch,
        t: f64,
        t_end: f64,
    ) -> Result<Advanced, RunError> {
        let (model, ws, held, evaluated) =
            (self.model, &mut self.ws, &self.held, &mut self.evaluated);
        let mut factorized = self.controller.as_mut().and_then(|c| c.linearization_mut());
        let mut f = |time: f64, s: &State, dx: &mut DVector<f64>| -> Result<(), DynamicsError> {
            disturbed_input(model, ws, s, held, &scenario.disturbances, time, evaluated)?;
            if let Some(lin) = factorized.take()
                && lin.state_derivative(model, s, evaluated, dx)?
            {
                return Ok(());
            }
            state_derivative(model, ws, s, evaluated, dx)
        };
        let failed = |source| RunError::Integration { t, source };
        let budget = scenario.limits.steps;
        let steps = &mut self.steps;
        match &mut self.integrator {
            Stepper::Rk4(rk4, step) => {
                // The scenario's estimate bounds RK4's steps: only the interrupt can stop it.
                let n = ((t_end - t) / *step - 1e-9).ceil().max(1.0);
                let h = (t_end - t) / n;
                for i in 0..n as u64 {
                    let time = t + i as f64 * h;
                    if watch.stop(time) {
                        return Ok(Advanced::Interrupted);
                    }
                    rk4.step(&mut f, &mut self.state, time, h).map_err(failed)?;
                }
                *steps += n;
                Ok(Advanced::Reached(n as u64))
            }
            Stepper::DormandPrince(dopri) => {
                let before = dopri.stats().accepted;
                let mut time = t;
                let mut over_budget = false;
                let result = dopri.advance_or_stop(
                    &mut f,
                    &mut self.state,
                    &mut time,
                    t_end,
                    |_, _| {},
                    |now| {
                        *steps += 1.0;
                        over_budget = *steps > budget;
                        over_budget || watch.stop(now)
                    },
                );
                match result {
                    Ok(()) => Ok(Advanced::Reached((dopri.stats().accepted - before) as u64)),
                    Err(IntegrationError::Stopped { t }) if over_budget => {
                        Err(RunError::Budget { t, steps: *steps })
                    }
                    Err(IntegrationError::Stopped { .. }) => Ok(Advanced::Interrupted),
                    Err(e) => Err(failed(e)),
                }
            }
        }
    }
}

/// `evaluated` ← the held command `held` plus the disturbances (5.14) at `t`
/// ([`smm_control::disturbance::apply_all`], after the kinematics of `state` in `ws`).
fn disturbed_input(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    held: &Input,
    disturbances: &[smm_control::disturbance::Disturbance],
    t: f64,
    evaluated: &mut Input,
) -> Result<(), DynamicsError> {
    evaluated.base_wrench = held.base_wrench;
    evaluated.joint_actuation.copy_from(&held.joint_actuation);
    evaluated.body_wrenches.copy_from_slice(&held.body_wrenches);
    if disturbances.is_empty() {
        return Ok(());
    }
    smm_dynamics::forward_kinematics(model, ws, state);
    // The scenario validated the disturbances against the model; a refusal here is a
    // non-finite time.
    smm_control::disturbance::apply_all(disturbances, model, ws, t, evaluated).map_err(|_| {
        DynamicsError::NonFinite {
            what: "a disturbance",
        }
    })
}
