//! The maneuver logic of Sec. 5.6: relocate the controlled base along its rail toward the target
//! trajectory while the arm holds its configuration, then switch to simultaneous base /
//! end-effector pose tracking.
//!
//! 1. At construction the base's distance from the trajectory's centre `r̄_0` along the rail,
//!    `d = a · (r^I_{o_B/I} − r̄_0)` (`a` the rail's unit direction in inertial axes; the thesis's
//!    X axis), decides: if `|d| > δ/2 + margin` the base is sent to the (5.12) offset
//!    `Δ = −(|d| − δ/2) sign(d)`, i.e. to `r^I_{S/I} = r^I_{o_B/I} + Δ a` (5.13), at distance
//!    `δ/2` from the centre on the side where it starts ([`Phase::Relocating`]); otherwise the
//!    base reference is its current pose ([`Phase::Settling`]).
//! 2. Until the switch, the arm is held at `Γ_d` by the joint-space stabilization (3.75)–(3.82)
//!    (Sec. 3.4.1) while the rail drives the base with the base term of the CLF (3.92) and the
//!    law (3.103), with Table 5.17's `k_B`, `p_B` (see [`ManeuverSettings::rail_gains`]).
//! 3. Once the base is within `δ/2 + margin` of the centre ([`Phase::Settling`]) and the joints
//!    are at rest, `Γ̇ · Γ̇ < 10⁻⁵` (Sec. 5.6), the controller switches, once and for good, to the
//!    tracker (3.83)–(3.106) ([`Phase::Tracking`]) with the base reference `q_{S/I}` of (5.13).
//!
//! Sec. 5.6 gives neither `δ` nor the margin; [`ManeuverSettings::thesis`] documents the values
//! chosen here. (5.13) prints the offset as the pure quaternion `[0, Δx, 0, 0]`: scalar first,
//! that is `Δx` on the X component, the rail's axis in `models/ur10e_rail.toml`.

use dq::DualQuaternion;
use nalgebra::{DVector, Vector3};
use smm_dynamics::{Input, JointType, Model, State, Workspace, forward_kinematics, joint_rates};

use crate::error::ControlError;
use crate::linearization::Actuator;
use crate::reference::{ConstantPose, Reference};
use crate::settings::TrackerSettings;
use crate::stabilization::{JointStabilizer, StabilizationGains};
use crate::tracking::{Command, PoseTracker, TrackingGains};

/// Which controller [`RelocateAndTrack::step`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// The base is farther than `δ/2 + margin` from the centre: it moves toward the (5.13)
    /// target while the arm holds `Γ_d` ((3.82) with the rail term of (3.103)).
    Relocating,
    /// Within `δ/2 + margin`: the same control, until `Γ̇ · Γ̇` falls below the rest threshold.
    Settling,
    /// Simultaneous base / end-effector pose tracking (3.106).
    Tracking,
}

/// The parameters of the maneuver (Sec. 5.6, Table 5.17); a field absent when deserialized is
/// [`Self::thesis`]'s.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default = "ManeuverSettings::thesis")]
pub struct ManeuverSettings {
    /// `δ` of (5.12) \[m\]: the base stops `δ/2` from the trajectory's centre along the rail.
    pub delta: f64,
    /// The tolerance of Sec. 5.6 \[m\]: relocation starts only beyond `δ/2 + margin`, and
    /// tracking only within it.
    pub margin: f64,
    /// The rest threshold on `Γ̇ · Γ̇` (Sec. 5.6: 10⁻⁵, in the mixed units of `Γ̇`).
    pub rest: f64,
    /// `K_p`, `K_v`, `K_s` of (3.75)–(3.81) for every held (non-rail) coordinate.
    pub arm_kp: f64,
    /// See [`Self::arm_kp`].
    pub arm_kv: f64,
    /// See [`Self::arm_kp`].
    pub arm_ks: f64,
    /// `k_B`, `p_B` and `K̃_B` of the base term of (3.92)/(3.103) during relocation.
    pub base: TrackingGains,
}

impl ManeuverSettings {
    /// Table 5.17: `K_v = K_s = K_p = 5`, `k_B = 1`, `p_B = 0.3` (`K̃_B = I`), the rest threshold
    /// `Γ̇ · Γ̇ < 10⁻⁵`, and the two values Sec. 5.6 leaves open:
    ///
    /// - `δ = 1 m`: at Table 5.5's configuration the cart's centre is at `x ≈ 0.010 m`, so the
    ///   circle of Sec. 5.5 (Table 5.12, `r̄_0 = [0.5, 1, −0.08]`), which the thesis tracks from
    ///   that configuration, is 0.49 m from the cart along the rail. `δ/2 = 0.5 m` reproduces
    ///   that relative geometry (to 1 cm) for any centre at the same height and distance from the
    ///   wall: the centre ends ≈ 0.98 m from the cart's centre (0.5 m along X, 0.84 m out of the
    ///   wall), the circle's far side within ≈ 1.2 m, inside the UR10e's 1.3 m reach.
    /// - `margin = 0.05 m`: it must exceed what the rest test leaves of the approach, or the
    ///   base could still be "too far" when the joints are at rest. The rail's closed loop
    ///   `ẍ + ẋ + 0.15 x = 0` (see [`Self::rail_gains`]) ends on its slow mode, rate
    ///   `λ = (1 − √0.4)/2 ≈ 0.184 s⁻¹`, so `Γ̇ · Γ̇ < 10⁻⁵` still leaves up to
    ///   `√10⁻⁵ / λ ≈ 1.7 cm`, which the tracker's base term then closes. 5 cm is three times
    ///   that and small against the reach.
    pub fn thesis() -> Self {
        Self {
            delta: 1.0,
            margin: 0.05,
            rest: 1e-5,
            arm_kp: 5.0,
            arm_kv: 5.0,
            arm_ks: 5.0,
            base: TrackingGains::new(1.0, 0.3),
        }
    }

    /// The joint-space gains `(K_p, K_v, K_s)` on the rail coordinate that make (3.81) the base
    /// term of (3.103) for a base that only slides along the rail: with the pose error a pure
    /// translation, `q_{B/S} = 1 + ε ½ r`, the pull `(q*_{B/S}(q_{B/S} − 1)^S)^S` of (3.103) has
    /// the vector parts `[0; ½ r]` exactly, so its rail component is
    /// `K̃ ẍ = −k_B ẋ − (p_B/2)(x − x_S)`: (3.81) with `K_p = p_B/2`, `K_v = K̃`, `K_s = k_B`
    /// (and the base part of (3.92), `½ K̃ ẋ² + p_B |½ r|²`, is then (3.75)). `K̃` is read along
    /// `rail_body`, the rail's unit direction in the base's axes.
    pub fn rail_gains(&self, rail_body: &Vector3<f64>) -> (f64, f64, f64) {
        let k = self.base.k_tilde.fixed_rows::<3>(3);
        let kv = rail_body
            .iter()
            .zip(k.iter())
            .map(|(b, k)| b * b * k)
            .sum::<f64>();
        (0.5 * self.base.p, kv, self.base.k)
    }
}

/// The controller of Sec. 5.6: a [`JointStabilizer`] over the rail and the arm, then a
/// [`PoseTracker`], with every buffer it needs.
#[derive(Debug)]
pub struct RelocateAndTrack {
    stabilizer: JointStabilizer,
    tracker: PoseTracker,
    ws: Workspace,
    settings: ManeuverSettings,
    rail: usize,
    axis: Vector3<f64>,
    center: Vector3<f64>,
    base_ref: ConstantPose,
    offset: f64,
    phase: Phase,
    switch_time: Option<f64>,
    distance: f64,
    rest: f64,
    command: Command,
}

impl RelocateAndTrack {
    /// The maneuver of Sec. 5.6 built from settings: the tracker of `tracker` (joint
    /// actuators only, the rail among them), `gamma_d` held while relocating, toward the
    /// trajectory centred at `center`, with `settings`.
    ///
    /// The rail is the prismatic joint carrying the tracker's base and must be among the
    /// actuators, all of which are joint actuators. `gamma_d` (length D) holds `Γ_d` of every
    /// other actuated coordinate (the thesis: Table 5.5's configuration); its rail entry is
    /// ignored and replaced by the (5.12)–(5.13) target. The relocation's base gains take no
    /// weight (it is 1): a weight ranks the tracked bodies' tasks against each other.
    pub fn from_settings(
        model: &Model,
        state: &State,
        tracker: &TrackerSettings,
        gamma_d: &[f64],
        center: Vector3<f64>,
        settings: ManeuverSettings,
    ) -> Result<Self, ControlError> {
        let tracking = PoseTracker::from_settings(model, tracker)?;
        Self::new(
            model,
            state,
            tracking,
            &tracker.actuators,
            gamma_d,
            center,
            settings,
        )
    }

    /// The maneuver from `state` toward a trajectory centred at `center` (inertial axes), with
    /// `tracker`, built with `actuators` in the same order, for the last phase.
    fn new(
        model: &Model,
        state: &State,
        tracker: PoseTracker,
        actuators: &[Actuator],
        gamma_d: &[f64],
        center: Vector3<f64>,
        settings: ManeuverSettings,
    ) -> Result<Self, ControlError> {
        let settings_error = |s: String| Err(ControlError::Settings(s));
        if !(settings.delta >= 0.0
            && settings.margin >= 0.0
            && settings.rest > 0.0
            && settings.delta.is_finite()
            && settings.margin.is_finite())
        {
            return settings_error(format!(
                "maneuver settings need δ ≥ 0, margin ≥ 0, rest > 0; got {}, {}, {}",
                settings.delta, settings.margin, settings.rest
            ));
        }
        if settings.base.weight != 1.0 {
            return settings_error(format!(
                "the relocation's base gains take no weight (got {}): a weight belongs to the \
                 tracked bodies' gains, and the relocation tracks the base alone",
                settings.base.weight
            ));
        }
        if gamma_d.len() != model.dof() || state.dof() != model.dof() {
            return settings_error(format!(
                "Γ_d has {} entries and the state {}, the model {}",
                gamma_d.len(),
                state.dof(),
                model.dof()
            ));
        }
        let base = tracker.base();
        let rail_joint = match model.parent_joint(base) {
            Some(j) if model.joints()[j].kind == JointType::Prismatic => &model.joints()[j],
            _ => {
                return settings_error(format!(
                    "the tracked base (body {base}) does not ride on a prismatic joint"
                ));
            }
        };
        let rail = rail_joint.gamma_offset;
        let mut controlled = Vec::with_capacity(actuators.len());
        for a in actuators {
            match *a {
                Actuator::Joint(k) => controlled.push(k),
                Actuator::Base(_) => {
                    return settings_error(
                        "the maneuver's stabilization needs joint actuators only".into(),
                    );
                }
            }
        }
        if !controlled.contains(&rail) {
            return settings_error(format!("the rail (Γ[{rail}]) is not actuated"));
        }

        // The rail's direction: r^I of the base per unit Γ_rail, by kinematics (exact for P).
        let mut ws = Workspace::new(model);
        let mut probe = state.clone();
        forward_kinematics(model, &mut ws, &probe);
        let pose = ws.body_pose(base);
        let r0 = pose.translation_reference();
        probe.gamma_mut()[rail] += 1.0;
        forward_kinematics(model, &mut ws, &probe);
        let step = ws.body_pose(base).translation_reference() - r0;
        let rate = step.norm();
        let axis = step / rate;

        // (5.12)–(5.13)
        let distance = axis.dot(&(r0 - center));
        let relocate = distance.abs() > 0.5 * settings.delta + settings.margin;
        let offset = if relocate {
            -(distance.abs() - 0.5 * settings.delta) * distance.signum()
        } else {
            0.0
        };
        let target = DualQuaternion::from_rotation_translation_reference(
            pose.rotation(),
            r0 + axis * offset,
        );
        let base_ref = ConstantPose::new(target)
            .map_err(|e| ControlError::Settings(format!("the (5.13) base target: {e}")))?;

        let m = controlled.len();
        let mut gains =
            StabilizationGains::uniform(m, settings.arm_kp, settings.arm_kv, settings.arm_ks);
        let mut hold = DVector::zeros(m);
        let rail_body = pose
            .rotation()
            .to_local(dq::Quaternion::pure(axis))
            .vector();
        let (kp, kv, ks) = settings.rail_gains(&rail_body);
        for (r, &k) in controlled.iter().enumerate() {
            if k == rail {
                hold[r] = state.gamma()[rail] + offset / rate;
                (gains.kp[r], gains.kv[r], gains.ks[r]) = (kp, kv, ks);
            } else {
                hold[r] = gamma_d[k];
            }
        }
        let stabilizer = JointStabilizer::new(model, actuators, &controlled, hold, gains)?;
        Ok(Self {
            stabilizer,
            tracker,
            ws,
            settings,
            rail,
            axis,
            center,
            base_ref,
            offset,
            phase: if relocate {
                Phase::Relocating
            } else {
                Phase::Settling
            },
            switch_time: None,
            distance,
            rest: f64::INFINITY,
            command: Command {
                u: DVector::zeros(m),
                qp: None,
            },
        })
    }

    /// The command at `state` and time `t`: before the switch, `ũ` of (3.82) with the rail row
    /// of (3.103) (see [`ManeuverSettings::rail_gains`]); from the switch on, [`PoseTracker::step`]
    /// (3.106) tracking `q_{S/I}` (5.13) with the base and `end_effector_ref` (sampled at `t`)
    /// with the end effector. The phase is updated first: Relocating → Settling once
    /// `|d| ≤ δ/2 + margin`, Settling → Tracking once `Γ̇ · Γ̇ <` [`ManeuverSettings::rest`]
    /// (Sec. 5.6); the switch happens once. `ũ` is in the order of the tracker settings'
    /// actuators given to [`Self::from_settings`]. No allocation in our code (with the QP,
    /// Clarabel's timers make one small allocation per solve).
    pub fn step(
        &mut self,
        model: &Model,
        state: &State,
        t: f64,
        end_effector_ref: &dyn Reference,
    ) -> Result<&Command, ControlError> {
        if self.phase != Phase::Tracking {
            forward_kinematics(model, &mut self.ws, state);
            joint_rates(model, &mut self.ws, state);
            let r = self
                .ws
                .body_pose(self.tracker.base())
                .translation_reference();
            self.distance = self.axis.dot(&(r - self.center));
            self.rest = self.ws.gamma_dot().norm_squared();
            if self.phase == Phase::Relocating
                && self.distance.abs() <= 0.5 * self.settings.delta + self.settings.margin
            {
                self.phase = Phase::Settling;
            }
            if self.phase == Phase::Settling && self.rest < self.settings.rest {
                self.phase = Phase::Tracking;
                self.switch_time = Some(t);
            }
        }
        if self.phase == Phase::Tracking {
            return self
                .tracker
                .step(model, state, t, &self.base_ref, end_effector_ref);
        }
        let u = self.stabilizer.step(model, state)?;
        self.command.u.copy_from(u);
        Ok(&self.command)
    }

    /// Writes the last command into the actuation of `input`.
    pub fn apply(&self, input: &mut Input) {
        match self.phase {
            Phase::Tracking => self.tracker.apply(input),
            _ => self.stabilizer.apply(input),
        }
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The time passed to the [`Self::step`] that switched to tracking, if it has happened.
    pub fn switch_time(&self) -> Option<f64> {
        self.switch_time
    }

    /// `Δ` of (5.12) \[m\], along the rail's direction (0 when no relocation was needed).
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// The base reference `q_{S/I}` of (5.13).
    pub fn base_reference(&self) -> &ConstantPose {
        &self.base_ref
    }

    /// The rail's unit direction in inertial axes (the thesis: X).
    pub fn rail_axis(&self) -> Vector3<f64> {
        self.axis
    }

    /// The rail coordinate's index in `Γ`.
    pub fn rail(&self) -> usize {
        self.rail
    }

    /// The base's signed distance from the centre along the rail, `d` of (5.12) \[m\], at the last
    /// step before the switch (it is no longer updated while tracking).
    pub fn distance(&self) -> f64 {
        self.distance
    }

    /// `Γ̇ · Γ̇` at the last step before the switch.
    pub fn rest_measure(&self) -> f64 {
        self.rest
    }

    /// The settings.
    pub fn settings(&self) -> &ManeuverSettings {
        &self.settings
    }

    /// The joint stabilizer of the first phases (its `target` is `Γ_d` with the rail target).
    pub fn stabilizer(&self) -> &JointStabilizer {
        &self.stabilizer
    }

    /// The tracker of the last phase (its errors, the QP's report, …).
    pub fn tracker(&self) -> &PoseTracker {
        &self.tracker
    }
}
