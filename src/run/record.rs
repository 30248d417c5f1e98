//! What a run measures: the [`Sample`] of a log instant, and the [`Summary`] accumulated over
//! control and log instants.

use dq::DualQuaternion;
use smm_control::maneuver::Phase;
use smm_control::settings::AllocationSettings;
use smm_control::{PoseTracker, QpSource};
use smm_dynamics::diagnostics::{center_of_mass, dual_momentum, kinetic_energy};
use smm_dynamics::{Input, State, frame_jacobian, joint_reactions, manipulability};

use super::{RunError, Simulation};
use crate::sample::{BarrierSample, QpSample, Sample, TrackingSample};
use crate::scenario::Scenario;
use crate::summary::{Drift, Summary};

impl Simulation {
    /// The sample at `t`: kinematics, the dynamics at the held command (for Γ̇, and the
    /// reactions from its accelerations by [`joint_reactions`]), the diagnostics (2.71)–(2.72), (5.4), and the controller's errors, barriers
    /// and QP report. At a control instant the dynamics reuse the controller's factorization of
    /// the same state ([`smm_control::ClosedLoop::evaluate`]) and the sample reads that
    /// workspace.
    pub(super) fn sample(&mut self, scenario: &Scenario, t: f64) -> Result<Sample, RunError> {
        self.closed.evaluate().map_err(|e| RunError::Integration {
            t,
            source: e.into(),
        })?;
        let closed = &self.closed;
        let (model, state) = (closed.model(), closed.state());
        let (ws, _) = closed.evaluation();
        let controller = closed.controller();
        let held = closed.held();
        let gamma_dot: Vec<f64> = ws.gamma_dot().iter().copied().collect();
        let mut reactions = vec![0.0; model.n_reactions()];
        joint_reactions(model, ws, &mut reactions).map_err(|e| RunError::Integration {
            t,
            source: e.into(),
        })?;
        let (end_effector, offset) =
            end_effector(scenario).unwrap_or((model.n_bodies() - 1, DualQuaternion::IDENTITY));
        frame_jacobian(
            model,
            ws,
            state.gamma(),
            end_effector,
            &offset,
            &mut self.jacobian,
        );
        let mut sample = Sample {
            t,
            gamma: state.gamma().to_vec(),
            joint_actuation: held.joint_actuation.iter().copied().collect(),
            base_wrench: array(held.base_wrench.to_vec6().as_slice()),
            reactions,
            body_poses: (0..model.n_bodies()).map(|i| ws.body_pose(i)).collect(),
            joint_frame_poses: (0..model.n_joints())
                .map(|j| ws.joint_frame_pose(j))
                .collect(),
            kinetic_energy: kinetic_energy(model, state),
            dual_momentum: array(dual_momentum(model, ws, state).to_vec8().as_slice()),
            center_of_mass: array(center_of_mass(model, ws).as_slice()),
            manipulability: manipulability(&self.jacobian),
            ..Sample::default()
        };
        sample.phase = controller.and_then(|c| c.phase()).map(phase_name);
        if let Some(tracker) = controller.and_then(|c| c.tracker()) {
            let [base, hand] = *tracker.errors();
            sample.tracking = Some(TrackingSample {
                bodies: [tracker.base(), tracker.end_effector()],
                dual_pose_error: [
                    array(base.pose.to_vec8().as_slice()),
                    array(hand.pose.to_vec8().as_slice()),
                ],
                dual_velocity_error: [
                    array(base.velocity.to_vec8().as_slice()),
                    array(hand.velocity.to_vec8().as_slice()),
                ],
                position_error: [base.position(), hand.position()],
                attitude_error: [base.attitude(), hand.attitude()],
                lyapunov: tracker.lyapunov(),
            });
            sample.task_sigma_min = Some(task_sigma_min(tracker));
            if let Some(qp) = tracker.qp() {
                let names = barrier_names(scenario);
                sample.barriers = qp
                    .barriers()
                    .iter()
                    .zip(names)
                    .map(|(b, name)| BarrierSample {
                        name: name.to_owned(),
                        h: b.h(state.gamma()),
                        value: b.value(state.gamma(), &gamma_dot),
                    })
                    .collect();
            }
            if let Some(report) = tracker.command().qp {
                sample.qp = Some(QpSample {
                    status: format!("{:?}", report.status),
                    source: format!("{:?}", report.source),
                    iterations: report.iterations,
                    delta: report.delta,
                    solve_time_us: self.step_time,
                });
            }
        }
        sample.monitors = self.monitors.iter().map(|h| h.h(state.gamma())).collect();
        sample.gamma_dot = gamma_dot;
        Ok(sample)
    }
}

/// σ_min of the tracker's `E` (3.104), each tracked body's six rows divided by its weight.
fn task_sigma_min(tracker: &PoseTracker) -> f64 {
    let mut e = tracker.task_matrix().clone();
    for (slot, gains) in tracker.gains().into_iter().enumerate() {
        e.rows_mut(6 * slot, 6).scale_mut(1.0 / gains.weight);
    }
    e.singular_values().min()
}

/// The log's name of the maneuver's `phase`.
fn phase_name(phase: Phase) -> &'static str {
    match phase {
        Phase::Relocating => "Relocating",
        Phase::Settling => "Settling",
        Phase::Tracking => "Tracking",
    }
}

/// `v` as a fixed-size array (the length is the caller's to know).
fn array<const N: usize>(v: &[f64]) -> [f64; N] {
    std::array::from_fn(|i| v[i])
}

/// The tracked end effector of the scenario's controller, if it tracks one: its body and the
/// tracked frame's pose in it `q_{e/o_8}`.
fn end_effector(scenario: &Scenario) -> Option<(usize, DualQuaternion)> {
    let t = scenario.control.as_ref()?.controller.tracking()?;
    Some((t.tracker.end_effector, t.tracker.end_effector_offset))
}

/// The names of the QP's barrier rows, in order.
fn barrier_names(scenario: &Scenario) -> impl Iterator<Item = &str> {
    let tracking = scenario
        .control
        .as_ref()
        .and_then(|c| c.controller.tracking());
    let barriers = tracking.and_then(|t| match &t.tracker.allocation {
        AllocationSettings::Qp(qp) => Some(qp.barriers.as_slice()),
        _ => None,
    });
    barriers.unwrap_or(&[]).iter().map(|b| b.name.as_str())
}

/// The summary accumulated over a run.
pub(super) struct Recorder {
    summary: Summary,
    uncontrolled: bool,
    drift: Drift,
}

impl Recorder {
    pub(super) fn new(scenario: &Scenario) -> Self {
        let d = scenario.model.model.dof();
        Self {
            summary: Summary {
                scenario: scenario.name.clone(),
                barrier_min: barrier_names(scenario)
                    .map(|n| (n.to_owned(), f64::INFINITY))
                    .collect(),
                monitor_min: scenario
                    .monitors
                    .iter()
                    .map(|m| (m.name.clone(), f64::INFINITY))
                    .collect(),
                actuation_max: vec![0.0; d],
                ..Summary::default()
            },
            uncontrolled: scenario.control.is_none() && scenario.disturbances.is_empty(),
            drift: Drift::default(),
        }
    }

    /// After a control step at `state` with the command `held`.
    pub(super) fn control(
        &mut self,
        state: &State,
        controller: &dyn smm_control::Controller,
        held: &Input,
    ) {
        let s = &mut self.summary;
        s.steps += 1;
        for (max, u) in s.actuation_max.iter_mut().zip(held.joint_actuation.iter()) {
            *max = max.max(u.abs());
        }
        let Some(tracker) = controller.tracker() else {
            return;
        };
        let hand = tracker.errors()[1];
        let max = |m: Option<f64>, v: f64| Some(m.map_or(v, |m| m.max(v)));
        s.position_error_max = max(s.position_error_max, hand.position());
        s.attitude_error_max = max(s.attitude_error_max, hand.attitude());
        s.position_error_final = Some(hand.position());
        s.attitude_error_final = Some(hand.attitude());
        if let Some(qp) = tracker.qp() {
            for ((_, min), b) in s.barrier_min.iter_mut().zip(qp.barriers()) {
                *min = min.min(b.h(state.gamma()));
            }
        }
        if let Some(report) = tracker.command().qp {
            if !matches!(
                report.source,
                QpSource::Polished | QpSource::Clarabel | QpSource::Reused | QpSource::Exchanged
            ) {
                s.qp_fallbacks += 1;
            }
            if !matches!(report.source, QpSource::Reused | QpSource::Exchanged) {
                s.qp_clarabel += 1;
            }
            if report.delta > 1e-9 {
                s.qp_relaxed += 1;
            }
        }
    }

    /// Integrator steps of an uncontrolled run.
    pub(super) fn integrator_steps(&mut self, steps: u64) {
        self.summary.steps += steps;
    }

    /// At a log instant.
    pub(super) fn sample(&mut self, sample: &Sample) {
        let s = &mut self.summary;
        s.simulated_time = sample.t;
        let min = |m: Option<f64>, v: f64| Some(m.map_or(v, |m| m.min(v)));
        s.manipulability_min = min(s.manipulability_min, sample.manipulability);
        if let Some(sigma) = sample.task_sigma_min {
            s.task_sigma_min = min(s.task_sigma_min, sigma);
        }
        for ((_, min), h) in s.monitor_min.iter_mut().zip(&sample.monitors) {
            *min = min.min(*h);
        }
        if !self.uncontrolled {
            return;
        }
        self.drift.add(sample.kinetic_energy, &sample.dual_momentum);
        s.energy_drift = self.drift.energy();
        s.momentum_drift = self.drift.momentum();
    }

    /// The summary, with how the run ended and its wall time.
    pub(super) fn finish(mut self, outcome: String, wall_time: f64) -> Summary {
        let s = &mut self.summary;
        // A barrier never evaluated (the maneuver stopped before tracking) has no minimum.
        s.barrier_min.retain(|(_, h)| h.is_finite());
        s.monitor_min.retain(|(_, h)| *h != f64::INFINITY);
        s.outcome = outcome;
        s.wall_time = wall_time;
        s.real_time_factor = s.simulated_time / wall_time.max(f64::MIN_POSITIVE);
        self.summary
    }
}
