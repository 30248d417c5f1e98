//! [`ClosedLoop`]: a model, its state and a [`Controller`] sampled at its rate with the command
//! held between the samples (zero-order hold), the state equation (2.96) integrated between
//! them by RK4 or Dormand–Prince with the disturbances added at every evaluation.
//!
//! ```
//! use dq::{DualQuaternion, Quaternion};
//! use nalgebra::{Matrix3, Vector3};
//! use smm_control::settings::{AllocationSettings, TrackerSettings};
//! use smm_control::{Actuator, ClosedLoop, ConstantPose, Integrator, PoseTracker, TrackingGains};
//! use smm_control::controller::Tracking;
//! use smm_dynamics::{Body, JointSpec, JointType, ModelBuilder, State};
//!
//! let body = |name: &str, mass: f64| Body {
//!     name: name.into(),
//!     mass,
//!     inertia: Matrix3::identity() * mass * 0.05,
//! };
//! let model = ModelBuilder::new()
//!     .body(body("base", 20.0))
//!     .body(body("hand", 1.0))
//!     .joint(JointSpec {
//!         name: "slide".into(),
//!         kind: JointType::Cartesian,
//!         parent: "base".into(),
//!         child: "hand".into(),
//!         q_joint_parent: Quaternion::IDENTITY,
//!         r_joint_parent: Vector3::new(0.5, 0.0, 0.0),
//!         q_child_joint: Quaternion::IDENTITY,
//!         r_child_joint: Vector3::zeros(),
//!     })
//!     .build()?;
//! // The base holds still by its own wrench while the hand slides 0.1 m along Y.
//! let settings = TrackerSettings {
//!     base: 0,
//!     end_effector: 1,
//!     end_effector_offset: DualQuaternion::IDENTITY,
//!     actuators: (0..6).map(Actuator::Base).chain((0..3).map(Actuator::Joint)).collect(),
//!     base_gains: TrackingGains::new(6.0, 18.0),
//!     end_effector_gains: TrackingGains::new(6.0, 18.0),
//!     allocation: AllocationSettings::Pseudoinverse,
//! };
//! let tracker = PoseTracker::from_settings(&model, &settings)?;
//! let target = DualQuaternion::from_rotation_translation_reference(
//!     Quaternion::IDENTITY,
//!     Vector3::new(0.5, 0.1, 0.0),
//! );
//! let references = (
//!     Box::new(ConstantPose::new(DualQuaternion::IDENTITY)?) as _,
//!     Box::new(ConstantPose::new(target)?) as _,
//! );
//! let mut closed = ClosedLoop::new(model.clone(), State::new(&model), Integrator::Rk4 { step: 0.01 })
//!     .with_controller(Box::new(Tracking::new(tracker, references.0, references.1)), 100.0)?;
//! closed.run_until(6.0)?;
//! let hand = closed.controller().and_then(|c| c.tracker()).unwrap().errors()[1];
//! assert!(hand.position() < 1e-5, "{}", hand.position());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use nalgebra::DVector;
use smm_dynamics::{
    DormandPrince, DynamicsError, Input, IntegrationError, Model, Rk4, State, Workspace,
    all_finite, forward_kinematics, stage_derivative, state_derivative,
};

use crate::controller::Controller;
use crate::disturbance::{Disturbance, apply_all};
use crate::error::ControlError;

/// How the closed loop integrates (2.96) between its control instants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Classic RK4; each interval is cut into equal steps of at most `step` \[s\].
    Rk4 {
        /// The largest step \[s\].
        step: f64,
    },
    /// Dormand–Prince 5(4), adaptive, between control instants (its smallest step:
    /// [`ClosedLoop::with_min_step`]).
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// How [`ClosedLoop::advance_to`] ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Advance {
    /// At the end of the interval, after this many (accepted) steps.
    Reached(u64),
    /// Stopped by the caller's `stop` before a step at this time \[s\].
    Stopped(f64),
}

enum Stepper {
    Rk4(Rk4, f64),
    DormandPrince(Box<DormandPrince>),
}

/// A model, its state, a controller held between its samples, and the disturbances.
pub struct ClosedLoop {
    model: Model,
    state: State,
    ws: Workspace,
    controller: Option<Box<dyn Controller>>,
    /// The control period \[s\] (infinite without a controller).
    period: f64,
    /// The next control instant is `k_control · period`.
    k_control: u64,
    disturbances: Vec<Disturbance>,
    /// The command held since the last control instant.
    held: Input,
    /// The input at one evaluation: `held` plus the disturbances.
    evaluated: Input,
    x_dot: DVector<f64>,
    /// Whether the last [`Self::evaluate`] ran in the controller's linearization.
    reused: bool,
    stepper: Stepper,
    t: f64,
}

impl ClosedLoop {
    /// The uncontrolled `model` from `state` at t = 0, integrated by `integrator`.
    pub fn new(model: Model, state: State, integrator: Integrator) -> Self {
        let stepper = match integrator {
            Integrator::Rk4 { step } => Stepper::Rk4(Rk4::new(&model), step),
            Integrator::DormandPrince { rtol, atol } => {
                Stepper::DormandPrince(Box::new(DormandPrince::new(&model, rtol, atol)))
            }
        };
        Self {
            ws: Workspace::new(&model),
            held: Input::zero(&model),
            evaluated: Input::zero(&model),
            x_dot: DVector::zeros(model.state_len()),
            reused: false,
            model,
            state,
            controller: None,
            period: f64::INFINITY,
            k_control: 0,
            disturbances: Vec::new(),
            stepper,
            t: 0.0,
        }
    }

    /// The same loop with `controller` sampled at `rate` \[Hz\] (positive and finite).
    pub fn with_controller(
        mut self,
        controller: Box<dyn Controller>,
        rate: f64,
    ) -> Result<Self, ControlError> {
        if !(rate > 0.0 && rate.is_finite()) {
            return Err(ControlError::Settings(format!(
                "the control rate must be positive and finite, got {rate}"
            )));
        }
        self.controller = Some(controller);
        self.period = 1.0 / rate;
        Ok(self)
    }

    /// The same loop with Dormand–Prince giving up below the step `h_min` \[s\] (default
    /// [`smm_dynamics::DEFAULT_H_MIN`]); RK4 has no smallest step.
    pub fn with_min_step(mut self, h_min: f64) -> Self {
        if let Stepper::DormandPrince(dopri) = &mut self.stepper {
            dopri.h_min = h_min;
        }
        self
    }

    /// The same loop with `disturbances` added to the input at every evaluation (5.14).
    pub fn with_disturbances(mut self, disturbances: Vec<Disturbance>) -> Self {
        self.disturbances = disturbances;
        self
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The state at [`Self::time`].
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The command held since the last control instant.
    pub fn held(&self) -> &Input {
        &self.held
    }

    /// The controller, if any.
    pub fn controller(&self) -> Option<&dyn Controller> {
        self.controller.as_deref()
    }

    /// The next control instant \[s\] (infinite without a controller).
    pub fn next_control_time(&self) -> f64 {
        self.k_control as f64 * self.period
    }

    /// At a control instant, the controller's step and its command held from now on; `false`
    /// (and nothing done) elsewhere. Refuses a command that is not finite
    /// ([`ControlError::Diverged`]).
    pub fn control(&mut self) -> Result<bool, ControlError> {
        let Some(controller) = self.controller.as_mut() else {
            return Ok(false);
        };
        if !same_instant(self.t, self.k_control as f64 * self.period) {
            return Ok(false);
        }
        controller.step(&self.model, &self.state, self.t)?;
        self.held.base_wrench = dq::DualQuaternion::ZERO;
        self.held.joint_actuation.fill(0.0);
        controller.apply(&mut self.held);
        let finite =
            all_finite(self.held.joint_actuation.as_slice()) && self.held.base_wrench.is_finite();
        if !finite {
            return Err(ControlError::Diverged("the command"));
        }
        self.k_control += 1;
        Ok(true)
    }

    /// Integrates to `t_end` with the command held, calling `stop(t)` before every step (RK4)
    /// or attempted step (Dormand–Prince): `true` ends the interval early. The first
    /// evaluation, at the state the controller has just linearized, reuses that
    /// linearization's factorization ([`crate::Linearization::state_derivative`]). Refuses a
    /// state that is not finite at the end of the interval ([`ControlError::Diverged`]).
    pub fn advance_to(
        &mut self,
        t_end: f64,
        stop: &mut dyn FnMut(f64) -> bool,
    ) -> Result<Advance, ControlError> {
        let (model, ws, held, evaluated) =
            (&self.model, &mut self.ws, &self.held, &mut self.evaluated);
        let disturbances = &self.disturbances;
        let mut factorized = self.controller.as_mut().and_then(|c| c.linearization_mut());
        let mut f = |time: f64, s: &State, dx: &mut DVector<f64>| -> Result<(), DynamicsError> {
            disturbed_input(model, ws, s, held, disturbances, time, evaluated)?;
            if let Some(lin) = factorized.take()
                && lin.state_derivative(model, s, evaluated, dx)?
            {
                return Ok(());
            }
            // Nothing reads this stage's inertial poses: the log's samples and the controller
            // evaluate the state they need themselves.
            stage_derivative(model, ws, s, evaluated, dx)
        };
        let t = self.t;
        let advanced = match &mut self.stepper {
            Stepper::Rk4(rk4, step) => {
                let n = ((t_end - t) / *step - 1e-9).ceil().max(1.0);
                let h = (t_end - t) / n;
                let mut stopped = None;
                for i in 0..n as u64 {
                    let time = t + i as f64 * h;
                    if stop(time) {
                        self.t = time;
                        stopped = Some(Advance::Stopped(time));
                        break;
                    }
                    rk4.step(&mut f, &mut self.state, time, h)?;
                }
                stopped.unwrap_or(Advance::Reached(n as u64))
            }
            Stepper::DormandPrince(dopri) => {
                let before = dopri.stats().accepted;
                let mut time = t;
                let result = dopri.advance_or_stop(
                    &mut f,
                    &mut self.state,
                    &mut time,
                    t_end,
                    |_, _| {},
                    stop,
                );
                match result {
                    Ok(()) => Advance::Reached((dopri.stats().accepted - before) as u64),
                    Err(IntegrationError::Stopped { t }) => {
                        self.t = t;
                        Advance::Stopped(t)
                    }
                    Err(e) => return Err(e.into()),
                }
            }
        };
        if let Advance::Reached(_) = advanced {
            self.t = t_end;
            if !self.state.x.iter().all(|v| v.is_finite()) {
                return Err(ControlError::Diverged("the state"));
            }
        }
        Ok(advanced)
    }

    /// One control period: the controller's step (if due) and the integration to the next
    /// control instant (or `dt` \[s\] without a controller).
    pub fn step(&mut self, dt: f64) -> Result<(), ControlError> {
        self.control()?;
        let next = match self.controller {
            Some(_) => self.next_control_time(),
            None => self.t + dt,
        };
        self.advance_to(next, &mut |_| false).map(drop)
    }

    /// Runs to `t_end` \[s\]: the controller at every control instant, the integration in
    /// between.
    pub fn run_until(&mut self, t_end: f64) -> Result<(), ControlError> {
        loop {
            self.control()?;
            if same_instant(self.t, t_end) || self.t > t_end {
                return Ok(());
            }
            let next = t_end.min(self.next_control_time());
            self.advance_to(next, &mut |_| false)?;
        }
    }

    /// Evaluates the state equation at the current state and time with the held command and
    /// the disturbances (at a control instant reusing the controller's factorization of the
    /// same state); [`Self::evaluation`] reads it.
    pub fn evaluate(&mut self) -> Result<(), DynamicsError> {
        let (model, state) = (&self.model, &self.state);
        disturbed_input(
            model,
            &mut self.ws,
            state,
            &self.held,
            &self.disturbances,
            self.t,
            &mut self.evaluated,
        )?;
        let lin = self.controller.as_mut().and_then(|c| c.linearization_mut());
        self.reused = match lin {
            Some(l) => l.state_derivative(model, state, &self.evaluated, &mut self.x_dot)?,
            None => false,
        };
        if !self.reused {
            state_derivative(model, &mut self.ws, state, &self.evaluated, &mut self.x_dot)?;
        }
        Ok(())
    }

    /// What the last [`Self::evaluate`] left: the workspace with the kinematics, `Γ̇` and
    /// reactions of the state, and `ẋ`.
    pub fn evaluation(&self) -> (&Workspace, &DVector<f64>) {
        let reused = self
            .controller
            .as_ref()
            .and_then(|c| c.linearization())
            .filter(|_| self.reused);
        (reused.map_or(&self.ws, |l| l.workspace()), &self.x_dot)
    }
}

/// Whether two instants are the same up to rounding (relative 1e-9, absolute below 1 s): how
/// the closed loop, and the runner's log instants, tell that a sampling instant is reached.
pub fn same_instant(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

/// `evaluated` ← the held command `held` plus the disturbances (5.14) at `t` ([`apply_all`],
/// after the kinematics of `state` in `ws`).
fn disturbed_input(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    held: &Input,
    disturbances: &[Disturbance],
    t: f64,
    evaluated: &mut Input,
) -> Result<(), DynamicsError> {
    evaluated.base_wrench = held.base_wrench;
    evaluated.joint_actuation.copy_from(&held.joint_actuation);
    evaluated.body_wrenches.copy_from_slice(&held.body_wrenches);
    if disturbances.is_empty() {
        return Ok(());
    }
    forward_kinematics(model, ws, state);
    // Disturbances validated against the model refuse only a non-finite time.
    apply_all(disturbances, model, ws, t, evaluated).map_err(|_| DynamicsError::NonFinite {
        what: "a disturbance",
    })
}
