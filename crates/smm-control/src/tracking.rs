//! Simultaneous base / end-effector pose tracking (Sec. 3.4.2, (3.83)–(3.106)) with the CLF
//! (3.92).
//!
//! For each tracked body `X` (the controlled base `o_B`, the end effector `o_8`) and its
//! reference `R` (S, E): the pose error `q_{X/R} = q*_{R/I} q_{X/I}` (3.86), the reference
//! velocity in body axes `a = q*_{X/I} ω^I_{R/I} q_{X/I}` (3.85) and the velocity error
//! `ω_e = ω^X_{X/I} − a` (3.88). The linearized input (3.103) is
//! `μ = K̃⁻¹ (−k ω̃_e − p vec~((q*_{X/R} (q_{X/R} − 1)^S)^S))`, and `E ũ = μ − Ξ` (3.104)–(3.105).
//!
//! One deliberate difference from the print: (3.89) takes the error acceleration as
//! `ω̇^X_{X/I} − q* ω̇^I_{R/I} q`, but the time derivative of `ω_e` also has the term
//! `−a × ω^X_{X/I}` (the reference velocity seen from the turning body; it vanishes when
//! `ω_e = 0`). Without it `V̇` of (3.95) picks up `ω_e ∘ (a × ω_e)`, which is not zero, so `Ξ`
//! here includes it and `V̇ = −k_B|ω̃_{e,B}|² − k_8|ω̃_{e,8}|²` holds exactly when `E ũ = b` is
//! solvable.

use dq::{DualQuaternion, Vector6};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use smm_dynamics::{Input, Model, State};

use crate::allocation::{SvdMethod, SvdSolver};
use crate::barrier::Barrier;
use crate::clf_cbf::{ClfCbfQp, QpReport};
use crate::error::ControlError;
use crate::linearization::{Linearization, write_command};
use crate::reference::Reference;
use crate::settings::{AllocationSettings, TrackerSettings};

/// Gains of one tracked body: `k`, `p` of (3.92)–(3.103) and the diagonal of `K̃` (the thesis
/// prints `K̃` as 3×3 identities; it is 6×6, the tilde of the 8×8 `K` of (3.92)), acting on
/// `[ω; v]` as in (3.103); and the weight of the body's task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "GainsData", into = "GainsData")]
pub struct TrackingGains {
    /// `k`, the velocity-error gain.
    pub k: f64,
    /// `p`, the pose-error gain.
    pub p: f64,
    /// The diagonal of `K̃`.
    pub k_tilde: Vector6,
    /// `β`, the weight of this body's six rows of `E ũ = b` (3.104), 1 in the thesis: the
    /// allocation sees `β E_X ũ = β b_X`, so where `E ũ = b` cannot hold exactly (a tall `E`, a
    /// barrier or torque bound active in the QP) a body of smaller weight gives way first, and
    /// the CLF (3.92) weighs its share by `β²` (`V = Σ β_X² V_X`). A square `E` of full rank
    /// solved exactly is unchanged.
    pub weight: f64,
}

impl TrackingGains {
    /// `k`, `p`, `K̃ = I₆` and weight 1, as Table 5.13.
    pub fn new(k: f64, p: f64) -> Self {
        Self {
            k,
            p,
            k_tilde: Vector6::from_element(1.0),
            weight: 1.0,
        }
    }
}

/// [`TrackingGains`] as serde reads and writes them: `K̃` as an array, `I₆` if absent; the
/// weight 1 if absent (and then not written).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GainsData {
    k: f64,
    p: f64,
    #[serde(default = "unit_k_tilde")]
    k_tilde: [f64; 6],
    #[serde(default = "unit_weight", skip_serializing_if = "is_unit_weight")]
    weight: f64,
}

/// The diagonal of `K̃ = I₆`.
fn unit_k_tilde() -> [f64; 6] {
    [1.0; 6]
}

/// The thesis's weight of a tracked body's task, 1.
fn unit_weight() -> f64 {
    1.0
}

/// Whether `w` is [`unit_weight`].
fn is_unit_weight(w: &f64) -> bool {
    *w == 1.0
}

impl From<GainsData> for TrackingGains {
    fn from(g: GainsData) -> Self {
        Self {
            k: g.k,
            p: g.p,
            k_tilde: Vector6::from(g.k_tilde),
            weight: g.weight,
        }
    }
}

impl From<TrackingGains> for GainsData {
    fn from(g: TrackingGains) -> Self {
        Self {
            k: g.k,
            p: g.p,
            k_tilde: g.k_tilde.into(),
            weight: g.weight,
        }
    }
}

/// The pose and velocity errors of one tracked body, (3.86)–(3.88).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingDeviation {
    /// `q_{X/R}`, 1 when on the reference.
    pub pose: DualQuaternion,
    /// `ω^X_{X/R}`, 0 when on the reference.
    pub velocity: DualQuaternion,
}

impl TrackingDeviation {
    /// Position error (m): `|r_{X/R}|`, from (2.46).
    pub fn position(&self) -> f64 {
        self.pose.translation_local().norm()
    }

    /// Attitude error (rad): the rotation angle of `q_{X/R}`.
    pub fn attitude(&self) -> f64 {
        2.0 * self.pose.r.vector().norm().atan2(self.pose.r.w.abs())
    }
}

/// What one [`PoseTracker::step`] decided.
#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    /// `ũ` of (3.106): one entry per actuator, in the order the tracker was built with.
    pub u: DVector<f64>,
    /// With the CLF-CBF-QP: its status, what produced the answer (Clarabel, polished, or a
    /// documented fallback), iterations and `δ`. `None` for the pseudoinverse and SDA.
    pub qp: Option<QpReport>,
}

/// The pose `q_{e/I}`, dual velocity `ω^e_{e/I}` and drift `(Φ̃(x))_e` of the frame `e` fixed to
/// `body` at `offset = q_{e/o_b}` (the body's own frame if `None`), at the linearization's
/// state. With `c = q_{e/o_b}` constant, `q_{e/I} = q_{o_b/I} c`, and every dual velocity and
/// acceleration of the body, in its axes about its origin, moves to `e` by the frame change
/// (2.27) `c* ω^{o_b} c` (`ω^{o_b}_{e/o_b} = 0`, and `c` commutes with `d/dt`) — as the input
/// map's columns do.
fn frame_motion(
    lin: &Linearization,
    state: &State,
    body: usize,
    offset: Option<DualQuaternion>,
) -> (DualQuaternion, DualQuaternion, Vector6) {
    let (q, w, drift) = (lin.body_pose(body), state.y(body), lin.body_drift(body));
    match offset {
        None => (q, w, drift),
        Some(c) => (q * c, c.to_local(w), to_frame(&c, &drift)),
    }
}

/// A tilde dual velocity or acceleration of a body moved to the frame `c = q_{e/o_b}` (2.27).
fn to_frame(c: &DualQuaternion, v: &Vector6) -> Vector6 {
    c.to_local(DualQuaternion::from_vec6(v)).to_vec6()
}

/// The pose-tracking controller of (3.106), with every buffer it needs.
///
/// A base actuated by its six wrench components carries a hand on a Cartesian and a spherical
/// joint: twelve inputs for the twelve tracked components, so `E ũ = b` (3.104) is solved
/// exactly and the CLF (3.92) falls as `V̇ = −k_B|ω̃_{e,B}|² − k_8|ω̃_{e,8}|²`. The base holds
/// its pose while the hand moves to a new one, the command held between the control instants:
///
/// ```
/// use dq::{DualQuaternion, Quaternion};
/// use nalgebra::{Matrix3, Vector3};
/// use smm_control::settings::{AllocationSettings, TrackerSettings};
/// use smm_control::{Actuator, ConstantPose, PoseTracker, TrackingGains};
/// use smm_dynamics::{
///     Body, Input, JointSpec, JointType, ModelBuilder, Rk4, State, Workspace, state_derivative,
/// };
///
/// let body = |name: &str, mass: f64| Body {
///     name: name.into(),
///     mass,
///     inertia: Matrix3::identity() * mass * 0.05,
/// };
/// let joint = |name: &str, kind, parent: &str, child: &str, x: f64| JointSpec {
///     name: name.into(),
///     kind,
///     parent: parent.into(),
///     child: child.into(),
///     q_joint_parent: Quaternion::IDENTITY,
///     r_joint_parent: Vector3::new(x, 0.0, 0.0),
///     q_child_joint: Quaternion::IDENTITY,
///     r_child_joint: Vector3::new(0.1, 0.0, 0.0),
/// };
/// let model = ModelBuilder::new()
///     .body(body("base", 20.0))
///     .body(body("slider", 2.0))
///     .body(body("hand", 1.0))
///     .joint(joint("slide", JointType::Cartesian, "base", "slider", 0.9))
///     .joint(joint("wrist", JointType::Spherical, "slider", "hand", 0.1))
///     .build()?;
/// let (base, hand) = (0, 2); // the hand starts at (1.2, 0, 0), unturned
///
/// let actuators: Vec<_> = (0..6)
///     .map(Actuator::Base)
///     .chain((0..model.dof()).map(Actuator::Joint))
///     .collect();
/// // Near the reference the error obeys ë ≈ −k ė − (p/2) e: critically damped at p = k²/2.
/// let gains = TrackingGains::new(6.0, 18.0);
/// let settings = TrackerSettings {
///     base,
///     end_effector: hand,
///     end_effector_offset: DualQuaternion::IDENTITY,
///     actuators,
///     base_gains: gains.clone(),
///     end_effector_gains: gains,
///     allocation: AllocationSettings::Pseudoinverse,
/// };
/// let mut tracker = PoseTracker::from_settings(&model, &settings)?;
/// let stay = ConstantPose::new(DualQuaternion::IDENTITY)?;
/// let target = ConstantPose::new(DualQuaternion::from_rotation_translation_reference(
///     Quaternion::from_axis_angle(Vector3::z(), 0.3),
///     Vector3::new(1.4, 0.1, 0.0),
/// ))?;
///
/// let (mut state, mut input) = (State::new(&model), Input::zero(&model));
/// let (mut ws, mut rk4) = (Workspace::new(&model), Rk4::new(&model));
/// let h = 0.01; // [s], the control period and the integration step
/// let mut lyapunov = Vec::new();
/// for k in 0..600 {
///     let t = k as f64 * h;
///     tracker.step(&model, &state, t, &stay, &target)?;
///     if k == 0 {
///         // The hand's position error |r_{X/R}| is its distance to the target.
///         let start = Vector3::<f64>::new(1.4 - 1.2, 0.1, 0.0).norm();
///         assert!((tracker.errors()[1].position() - start).abs() < 1e-12);
///     }
///     // V̇ + W = 0: the command linearizes the error dynamics exactly.
///     assert!(tracker.clf_margin().abs() < 1e-9);
///     lyapunov.push(tracker.lyapunov());
///     tracker.apply(&mut input);
///     let f = |_t: f64, x: &State, x_dot: &mut _| {
///         state_derivative(&model, &mut ws, x, &input, x_dot)
///     };
///     rk4.step(f, &mut state, t, h)?;
/// }
/// // V never rises (but for the hold's error between the instants) and both bodies end on
/// // their references: after 6 s, six time constants of 1/3 s, both errors are negligible.
/// assert!(lyapunov.windows(2).all(|v| v[1] - v[0] < 1e-6 * lyapunov[0]));
/// let [base_error, hand_error] = tracker.errors();
/// assert!(base_error.position() < 1e-6 && base_error.attitude() < 1e-6);
/// assert!(hand_error.position() < 1e-5 && hand_error.attitude() < 1e-5);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct PoseTracker {
    lin: Linearization,
    base: usize,
    end_effector: usize,
    /// `q_{e/o_8}` of the tracked frame, `None` for the body's own frame.
    end_effector_offset: Option<DualQuaternion>,
    base_gains: TrackingGains,
    end_effector_gains: TrackingGains,
    allocator: SvdMethod,
    allocation: SvdSolver,
    e: DMatrix<f64>,
    b: DVector<f64>,
    command: Command,
    errors: [TrackingDeviation; 2],
    exogenous: Vec<DualQuaternion>,
    clf_weights: DVector<f64>,
    psi0: f64,
    qp: Option<ClfCbfQp>,
}

impl PoseTracker {
    /// The tracker of `settings` on `model`, with its QP and barriers when the allocation is
    /// [`AllocationSettings::Qp`]; every setting is checked here, once.
    pub fn from_settings(model: &Model, settings: &TrackerSettings) -> Result<Self, ControlError> {
        Self::with_barriers(model, settings, Vec::new())
    }

    /// As [`Self::from_settings`], with user-defined barrier rows of the QP after those of the
    /// settings (refused unless the allocation is [`AllocationSettings::Qp`]).
    pub fn with_barriers(
        model: &Model,
        settings: &TrackerSettings,
        extra: Vec<Box<dyn Barrier + Send>>,
    ) -> Result<Self, ControlError> {
        let TrackerSettings {
            base,
            end_effector,
            end_effector_offset,
            actuators,
            base_gains,
            end_effector_gains,
            allocation,
        } = settings;
        let (base, end_effector) = (*base, *end_effector);
        let allocator = allocation.allocator();
        for (what, b) in [("base", base), ("end effector", end_effector)] {
            if b >= model.n_bodies() {
                return Err(ControlError::Settings(format!(
                    "{what} body {b} does not exist (N = {})",
                    model.n_bodies()
                )));
            }
        }
        if base == end_effector {
            return Err(ControlError::Settings(format!(
                "the base and the end effector must be different bodies (both are body {base})"
            )));
        }
        let deviation = smm_dynamics::unit_deviation(end_effector_offset);
        if deviation.is_nan() || deviation > smm_dynamics::POSE_TOLERANCE {
            return Err(ControlError::Settings(format!(
                "the end effector offset q_{{e/o_8}} must be a unit dual quaternion (deviation \
                 {deviation:e} from the unit set, tolerance {:e})",
                smm_dynamics::POSE_TOLERANCE
            )));
        }
        if actuators.is_empty() {
            return Err(ControlError::Settings(
                "the tracker needs at least one actuated input".into(),
            ));
        }
        allocator.check()?;
        // E of (3.104) is 12 × m: with more inputs than rows EᵀE is singular, which the
        // pseudoinverse refuses and SDA's single regularized direction does not repair.
        if actuators.len() > 12 && !matches!(allocation, AllocationSettings::Qp(_)) {
            return Err(ControlError::Settings(format!(
                "{} actuated inputs, but the pseudoinverse and SDA need at most 12 (two tracked \
                 poses): E of (3.104) is 12 × m and must keep full column rank",
                actuators.len()
            )));
        }
        let positive = |x: f64| x > 0.0 && x.is_finite();
        for (whose, g) in [("base", base_gains), ("end_effector", end_effector_gains)] {
            if !(positive(g.k)
                && positive(g.p)
                && g.k_tilde.iter().all(|&x| positive(x))
                && positive(g.weight))
            {
                return Err(ControlError::Settings(format!(
                    "{whose}_gains: tracking gains k, p, K̃ and the weight must be positive and \
                     finite (got k = {}, p = {}, K̃ = {:?}, weight = {})",
                    g.k,
                    g.p,
                    g.k_tilde.as_slice(),
                    g.weight
                )));
            }
        }
        let m = actuators.len();
        let zero = TrackingDeviation {
            pose: DualQuaternion::IDENTITY,
            velocity: DualQuaternion::ZERO,
        };
        let qp = match allocation {
            AllocationSettings::Qp(qp) => Some(qp.build(model, m, extra)?),
            AllocationSettings::Pseudoinverse | AllocationSettings::Sda { .. }
                if extra.is_empty() =>
            {
                None
            }
            AllocationSettings::Pseudoinverse | AllocationSettings::Sda { .. } => {
                return Err(ControlError::Settings(
                    "barriers need the CLF-CBF-QP allocation (method = \"qp\")".into(),
                ));
            }
        };
        Ok(Self {
            lin: Linearization::new(model, actuators)?,
            base,
            end_effector,
            end_effector_offset: (*end_effector_offset != DualQuaternion::IDENTITY)
                .then(|| end_effector_offset.normalize()),
            base_gains: base_gains.clone(),
            end_effector_gains: end_effector_gains.clone(),
            allocator,
            allocation: SvdSolver::new(m),
            e: DMatrix::zeros(12, m),
            b: DVector::zeros(12),
            command: Command {
                u: DVector::zeros(m),
                qp: None,
            },
            errors: [zero; 2],
            exogenous: vec![DualQuaternion::ZERO; model.n_bodies()],
            clf_weights: DVector::zeros(12),
            psi0: 0.0,
            qp,
        })
    }

    /// Index of the controlled base `o_B` (the thesis: the cart, body 1).
    pub fn base(&self) -> usize {
        self.base
    }

    /// Index of the end effector `o_8`.
    pub fn end_effector(&self) -> usize {
        self.end_effector
    }

    /// `q_{e/o_8}`, the tracked frame's pose in the end effector's body frame (the identity
    /// for the body's own frame).
    pub fn end_effector_offset(&self) -> DualQuaternion {
        self.end_effector_offset.unwrap_or(DualQuaternion::IDENTITY)
    }

    /// Gains of the base and of the end effector.
    pub fn gains(&self) -> [&TrackingGains; 2] {
        [&self.base_gains, &self.end_effector_gains]
    }

    /// The CLF-CBF-QP, if the tracker allocates with it.
    pub fn qp(&self) -> Option<&ClfCbfQp> {
        self.qp.as_ref()
    }

    /// The command `ũ` of (3.106) at `state` and time `t`, tracking `base_ref` with the base and
    /// `end_effector_ref` with the end effector, with the QP's report when it allocates. No
    /// allocation in our code (Clarabel's timers make one small allocation per solve).
    ///
    /// Refused: a state with a non-finite entry or a base pose off the unit set
    /// ([`State::check_base_pose`]), a reference sample with a non-finite entry or a pose
    /// farther than [`POSE_TOLERANCE`](crate::reference::POSE_TOLERANCE) from the unit set
    /// ([`ReferenceSample::check`](crate::ReferenceSample::check)), and a command with a
    /// non-finite entry ([`ControlError::NonFiniteCommand`]): a command with NaN is never
    /// returned.
    pub fn step(
        &mut self,
        model: &Model,
        state: &State,
        t: f64,
        base_ref: &dyn Reference,
        end_effector_ref: &dyn Reference,
    ) -> Result<&Command, ControlError> {
        state.check_finite()?;
        state.check_base_pose()?;
        let samples = [base_ref.sample(t), end_effector_ref.sample(t)];
        samples[0].check("the base reference's sample")?;
        samples[1].check("the end effector reference's sample")?;
        self.lin.update(model, state, &self.exogenous)?;
        let tracked = [
            (self.base, None, samples[0], self.base_gains.clone()),
            (
                self.end_effector,
                self.end_effector_offset,
                samples[1],
                self.end_effector_gains.clone(),
            ),
        ];
        self.psi0 = 0.0;
        for (slot, (body, offset, sample, gains)) in tracked.into_iter().enumerate() {
            let (q, w, drift) = frame_motion(&self.lin, state, body, offset);
            let a = q.to_local(sample.velocity); // (3.85)
            let a_dot = q.to_local(sample.acceleration); // (3.85)
            let pose = sample.pose.conj() * q; // (3.86)
            let velocity = w - a; // (3.88)
            self.errors[slot] = TrackingDeviation { pose, velocity };
            // (3.103)
            let pull = (pose.conj() * (pose - DualQuaternion::IDENTITY).swap()).swap();
            let mu = (velocity.to_vec6() * -gains.k - pull.to_vec6() * gains.p)
                .component_div(&gains.k_tilde);
            // (3.105), with the error acceleration's a × ω term (see the module docs)
            let xi = drift - a_dot.to_vec6() - a.cross(&w).to_vec6();
            // The body's rows weighted by β (`TrackingGains::weight`).
            let beta = gains.weight;
            self.b
                .fixed_rows_mut::<6>(6 * slot)
                .copy_from(&((mu - xi) * beta));
            let mut rows = self.e.rows_mut(6 * slot, 6);
            rows.copy_from(&self.lin.body_input_map(body));
            if let Some(c) = offset {
                for mut column in rows.column_iter_mut() {
                    let moved = to_frame(&c, &Vector6::from_iterator(column.iter().copied()));
                    column.copy_from(&moved);
                }
            }
            rows.scale_mut(beta);
            // The CLF row of (4.47): V̇ + W = ψ₀ + ψ₁ᵀ ũ (see `clf_cbf`), the body's share
            // weighted by β², of which the weighted rows of E carry one β.
            let w_e = velocity.to_vec6();
            let weights = w_e.component_mul(&gains.k_tilde);
            self.clf_weights
                .fixed_rows_mut::<6>(6 * slot)
                .copy_from(&(weights * beta));
            self.psi0 += beta
                * beta
                * (weights.dot(&xi)
                    + gains.p * w_e.dot(&pull.to_vec6())
                    + gains.k * w_e.norm_squared());
        }
        match &mut self.qp {
            Some(qp) => qp.solve(
                &self.e,
                &self.b,
                &self.clf_weights,
                self.psi0,
                state.gamma(),
                self.lin.joint_rates().as_slice(),
                self.lin.joint_drift().as_slice(),
                self.lin.joint_input_map().as_view(),
                &mut self.command.u,
            )?,
            None => {
                let u = self.allocation.solve(self.allocator, &self.e, &self.b)?;
                self.command.u.copy_from(u);
            }
        }
        self.command.qp = self.qp.as_ref().and_then(ClfCbfQp::report);
        if let Some(k) = self.command.u.iter().position(|x| !x.is_finite()) {
            return Err(ControlError::NonFiniteCommand(k));
        }
        Ok(&self.command)
    }

    /// Writes the last command into the actuation of `input`.
    pub fn apply(&self, input: &mut Input) {
        write_command(self.lin.actuators(), &self.command.u, input);
    }

    /// The last command.
    pub fn command(&self) -> &Command {
        &self.command
    }

    /// The linearization of the last [`Self::step`].
    pub fn linearization(&self) -> &Linearization {
        &self.lin
    }

    /// The linearization of the last [`Self::step`], factorized at its state: its
    /// [`Linearization::state_derivative`] gives the state equation there without a new
    /// factorization.
    pub fn linearization_mut(&mut self) -> &mut Linearization {
        &mut self.lin
    }

    /// The base's and the end effector's errors at the last [`Self::step`].
    pub fn errors(&self) -> &[TrackingDeviation; 2] {
        &self.errors
    }

    /// The CLF (3.92) at the last [`Self::step`], with `K = K̃` on the vector parts, each
    /// body's share weighted by `β²` ([`TrackingGains::weight`]).
    pub fn lyapunov(&self) -> f64 {
        let gains = [&self.base_gains, &self.end_effector_gains];
        self.errors
            .iter()
            .zip(gains)
            .map(|(e, g)| {
                let w = e.velocity.to_vec6();
                let d = e.pose - DualQuaternion::IDENTITY;
                g.weight
                    * g.weight
                    * (0.5 * w.dot(&w.component_mul(&g.k_tilde)) + g.p * d.circle(&d))
            })
            .sum()
    }

    /// `V̇ + W` at the last command, `ψ₀ + ψ₁ᵀ ũ` of (4.47): at most `δ` with the QP, zero when
    /// `E ũ = b` holds exactly.
    pub fn clf_margin(&self) -> f64 {
        let e_u = |r: usize| {
            self.e
                .row(r)
                .iter()
                .zip(self.command.u.iter())
                .map(|(a, u)| a * u)
                .sum::<f64>()
        };
        self.psi0 + (0..12).map(|r| self.clf_weights[r] * e_u(r)).sum::<f64>()
    }

    /// `E` of (3.104) at the last step, 12 × m, as the allocation saw it: each tracked body's
    /// six rows multiplied by its weight ([`TrackingGains::weight`]).
    pub fn task_matrix(&self) -> &DMatrix<f64> {
        &self.e
    }

    /// `b` of (3.104) at the last step, 12, weighted as [`Self::task_matrix`].
    pub fn task_rhs(&self) -> &DVector<f64> {
        &self.b
    }

    /// The smallest singular value of `E(x)` (3.104) at the last step (pseudoinverse and SDA).
    pub fn smallest_singular_value(&self) -> f64 {
        self.allocation.smallest_singular_value()
    }
}
