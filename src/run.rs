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

use nalgebra::{DMatrix, Vector3};
use smm_control::barrier::Configuration;
use smm_control::closed_loop::same_instant;
use smm_control::mismatch::{translated, velocity_at};
use smm_control::{Advance, ClosedLoop, ControlError};
use smm_dynamics::{IntegrationError, State, state_from_joints};
use thiserror::Error;

use crate::sample::Sample;
use crate::scenario::{Integrator, Scenario};
use crate::summary::Summary;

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

/// The initial state (2.97) of `scenario`'s plant: base pose and velocity, Γ, and every
/// body's velocity from the base's and Γ̇ by (5.6). `[initial]` gives the base frame of the
/// scenario's model; a plant whose base centre of mass sits `c_1` from it starts at
/// `q_{o_1/I} (1 + ε ½ c_1)` with `ω + ε (v + ω × c_1)`, the same motion
/// ([`smm_control::mismatch`]).
pub fn initial_state(scenario: &Scenario) -> State {
    let initial = &scenario.initial;
    let c = scenario
        .plant
        .as_ref()
        .map_or_else(Vector3::zeros, |p| p.com_offset[0]);
    state_from_joints(
        &scenario.plant_model().model,
        &translated(&initial.base_pose, &c),
        &velocity_at(&initial.base_velocity, &c),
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

/// The state of a run in progress: the closed loop, and what the runner measures of it.
struct Simulation {
    closed: ClosedLoop,
    /// The scenario's `[[monitor]]` functions, on the plant's model.
    monitors: Vec<Box<dyn Configuration + Send>>,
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

impl Simulation {
    fn new(scenario: &Scenario) -> Result<Self, RunError> {
        let model = &scenario.plant_model().model;
        let state = initial_state(scenario);
        let mut closed = ClosedLoop::new(model.clone(), state, scenario.integrator)
            .with_min_step(scenario.min_adaptive_step())
            .with_disturbances(scenario.disturbances.clone());
        if let Some(control) = &scenario.control {
            let controller = if scenario.mismatched() {
                controller::mismatched(scenario, closed.state(), &control.controller)
            } else {
                controller::build(model, closed.state(), &control.controller)
            }
            .map_err(RunError::Setup)?;
            closed = closed
                .with_controller(controller, control.rate)
                .map_err(|e| RunError::Setup(e.to_string()))?;
        }
        let monitors = scenario
            .monitors
            .iter()
            .map(|m| {
                m.function
                    .build(model)
                    .map_err(|e| RunError::Setup(format!("monitor `{}`: {e}", m.name)))
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            closed,
            monitors,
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
        let controlled = scenario.control.is_some();
        let log_period = 1.0 / scenario.log.rate;
        let at = |k: u64, period: f64| k as f64 * period;
        let mut k_log = 0_u64;
        loop {
            let t = self.closed.time();
            self.control(t, recorder)?;
            if same_instant(t, at(k_log, log_period)) || same_instant(t, duration) {
                let sample = self.sample(scenario, t)?;
                recorder.sample(&sample);
                sink(&sample).map_err(|message| RunError::Sink { t, message })?;
                if same_instant(t, at(k_log, log_period)) {
                    k_log += 1;
                }
            }
            watch.report(t);
            if same_instant(t, duration) || t > duration {
                return Ok(true);
            }
            if watch.interrupted() {
                return Ok(false);
            }
            let next = duration
                .min(at(k_log, log_period))
                .min(self.closed.next_control_time());
            let steps = match self.advance(scenario, watch, t, next)? {
                Advanced::Reached(steps) => steps,
                Advanced::Interrupted => return Ok(false),
            };
            if !controlled {
                recorder.integrator_steps(steps);
            }
        }
    }

    /// A control instant: the controller's step, its command held from now on.
    fn control(&mut self, t: f64, recorder: &mut Recorder) -> Result<(), RunError> {
        let start = Instant::now();
        if !self.closed.control().map_err(|e| run_error(t, e))? {
            return Ok(());
        }
        self.step_time = start.elapsed().as_secs_f64() * 1e6;
        if let Some(controller) = self.closed.controller() {
            recorder.control(self.closed.state(), controller, self.closed.held());
        }
        Ok(())
    }

    /// Integrates from `t` to `t_end` with the command held; returns the steps taken, or
    /// [`Advanced::Interrupted`]. The interrupt and (Dormand–Prince) the step budget are
    /// checked before every step.
    fn advance(
        &mut self,
        scenario: &Scenario,
        watch: &mut Watch,
        t: f64,
        t_end: f64,
    ) -> Result<Advanced, RunError> {
        // The scenario's estimate bounds RK4's steps: only the interrupt can stop it.
        let adaptive = matches!(scenario.integrator, Integrator::DormandPrince { .. });
        let budget = scenario.limits.steps;
        let steps = &mut self.steps;
        let mut over_budget = false;
        let advanced = self.closed.advance_to(t_end, &mut |now| {
            *steps += 1.0;
            over_budget = adaptive && *steps > budget;
            over_budget || watch.stop(now)
        });
        let at = |e: &ControlError| match e {
            ControlError::Diverged(_) => t_end,
            _ => t,
        };
        match advanced.map_err(|e| run_error(at(&e), e))? {
            Advance::Reached(n) => Ok(Advanced::Reached(n)),
            Advance::Stopped(t) if over_budget => Err(RunError::Budget {
                t,
                steps: self.steps,
            }),
            Advance::Stopped(_) => Ok(Advanced::Interrupted),
        }
    }
}

/// The runner's error for the closed loop's `error` at `t`.
fn run_error(t: f64, error: ControlError) -> RunError {
    match error {
        ControlError::Integration(source) => RunError::Integration { t, source },
        ControlError::Diverged(what) => RunError::Diverged { t, what },
        source => RunError::Control { t, source },
    }
}
