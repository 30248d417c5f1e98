//! A scenario's budget (`[limits]` of `docs/scenarios.md`): how many integration steps and log
//! messages a run may take. A step of 1e-15 s or a log rate of 1e308 Hz is valid TOML and
//! positive, yet would spin for hours or fill the disk; the estimate refuses it before the run.

use toml::Spanned;

use super::error::{ScenarioError, Source};
use super::schema::LimitsToml;
use super::spec::{Integrator, Scenario};

/// Integration steps a run may take unless `[limits] steps` says otherwise: 10⁷ (a few minutes
/// of the thesis model's RK4 at about 20 µs a step; its 40 s tracking runs take 4·10⁴).
pub const DEFAULT_MAX_STEPS: f64 = 1e7;
/// Log messages a run may write unless `[limits] log_messages` says otherwise: 10⁷ (about a
/// gigabyte of log).
pub const DEFAULT_MAX_LOG_MESSAGES: f64 = 1e7;

/// The budget of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Integration steps at most (RK4 steps, or Dormand–Prince attempts, rejected included).
    pub steps: f64,
    /// Log messages at most.
    pub log_messages: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            steps: DEFAULT_MAX_STEPS,
            log_messages: DEFAULT_MAX_LOG_MESSAGES,
        }
    }
}

/// What a run of a scenario will take, estimated before it starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Integration steps: exact for RK4; for Dormand–Prince a lower bound (one step per
    /// control or log interval, the adaptive steps come on top).
    pub steps: f64,
    /// Whether `steps` is exact (RK4) or a lower bound (Dormand–Prince).
    pub steps_exact: bool,
    /// Control instants.
    pub control_steps: f64,
    /// Log instants.
    pub log_instants: f64,
    /// Log messages at most: every selected channel at every log instant, and the summary.
    pub log_messages: f64,
}

impl Scenario {
    /// The steps and log messages a run of `duration` will take.
    pub fn estimate(&self) -> Estimate {
        let instants = |rate: f64| (self.duration * rate).floor() + 1.0;
        let control_steps = self.control.as_ref().map_or(0.0, |c| instants(c.rate));
        let log_instants = instants(self.log.rate);
        let (steps, steps_exact) = match self.integrator {
            Integrator::Rk4 { step } => ((self.duration / step).ceil(), true),
            Integrator::DormandPrince { .. } => (control_steps.max(log_instants), false),
        };
        Estimate {
            steps,
            steps_exact,
            control_steps,
            log_instants,
            log_messages: log_instants * self.log.channels.len() as f64 + 1.0,
        }
    }

    /// The smallest Dormand–Prince step of a run \[s\]: a step that stays this small would spend
    /// the step budget a hundred times over, so a step the error control shrinks below it ends
    /// the run at once instead of after the whole budget.
    pub fn min_adaptive_step(&self) -> f64 {
        (self.duration / self.limits.steps / 100.0).max(smm_dynamics::DEFAULT_H_MIN)
    }

    /// [`Self::estimate`], refused with the budget it exceeds and how to raise it.
    pub fn check_limits(&self) -> Result<Estimate, String> {
        let e = self.estimate();
        if e.log_messages > self.limits.log_messages {
            return Err(format!(
                "{} s at a log rate of {} Hz writes up to {:.3e} log messages, more than the \
                 limit {:.3e}: lower `[log] rate`, select fewer channels, or raise \
                 `[limits] log_messages`",
                self.duration, self.log.rate, e.log_messages, self.limits.log_messages
            ));
        }
        if e.steps > self.limits.steps {
            return Err(format!(
                "{} s needs {}{:.3e} integration steps, more than the limit {:.3e}: make the \
                 step or the rates coarser, the duration shorter, or raise `[limits] steps`",
                self.duration,
                if e.steps_exact { "" } else { "at least " },
                e.steps,
                self.limits.steps
            ));
        }
        Ok(e)
    }
}

/// `[limits]`, defaults for the keys left out; each a positive number (floats like `1e9` are
/// welcome).
pub(super) fn limits(t: Option<&LimitsToml>, src: Source<'_>) -> Result<Limits, ScenarioError> {
    let default = Limits::default();
    let Some(t) = t else {
        return Ok(default);
    };
    let read = |v: &Option<Spanned<f64>>, key: &str, default: f64| match v {
        None => Ok(default),
        Some(v) if v.get_ref().is_finite() && *v.get_ref() >= 1.0 => Ok(*v.get_ref()),
        Some(v) => Err(src.invalid(
            &v.span(),
            format!("`{key}` must be a finite number ≥ 1, got {}", v.get_ref()),
        )),
    };
    Ok(Limits {
        steps: read(&t.steps, "steps", default.steps)?,
        log_messages: read(&t.log_messages, "log_messages", default.log_messages)?,
    })
}
