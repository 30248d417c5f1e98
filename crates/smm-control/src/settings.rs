//! The controllers' settings as plain data: what [`PoseTracker::from_settings`] and
//! [`JointStabilizer::from_settings`] build from, with serde derives so that a scenario file,
//! a JSON document or a Python dict can carry them. Nothing is checked here: each controller
//! validates its settings once, when it is built.
//!
//! [`Default`] gives the thesis's configuration on `models/ur10e_rail.toml`: the cart and the
//! last body tracked with the rail and the six revolute joints (Sec. 5.5), Table 5.13's gains,
//! and the CLF-CBF-QP with Table 5.15's `p_δ` and its elbow and wrist barriers.
//!
//! ```
//! use smm_control::settings::{AllocationSettings, TrackerSettings};
//!
//! let thesis = TrackerSettings::default();
//! let AllocationSettings::Qp(qp) = &thesis.allocation else { unreachable!() };
//! assert_eq!(qp.barriers.len(), 2); // Table 5.15: the elbow and the wrist
//! let json = serde_json::to_string(&thesis)?;
//! assert_eq!(serde_json::from_str::<TrackerSettings>(&json)?, thesis);
//! # Ok::<(), serde_json::Error>(())
//! ```
//!
//! [`PoseTracker::from_settings`]: crate::PoseTracker::from_settings
//! [`JointStabilizer::from_settings`]: crate::JointStabilizer::from_settings

use dq::DualQuaternion;
use serde::{Deserialize, Serialize};
use smm_dynamics::Model;

use crate::allocation::SvdMethod;
use crate::barrier::{
    Barrier, BarrierError, Configuration, Exponential, JointFunction, Reciprocal, ReciprocalGains,
    Sampled, TaskManipulability,
};
use crate::clf_cbf::ClfCbfQp;
use crate::error::ControlError;
use crate::linearization::Actuator;
use crate::maneuver::ManeuverSettings;
use crate::thesis;
use crate::tracking::TrackingGains;

/// The pose tracker's settings (Sec. 3.4.2): which bodies it tracks, with which inputs, gains
/// and allocation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackerSettings {
    /// Index of the controlled base `o_B` (the thesis: the cart, body 1).
    pub base: usize,
    /// Index of the end effector `o_8` (the thesis: the last body, 7).
    pub end_effector: usize,
    /// `q_{e/o_8}`: the pose of the tracked frame `e` in the end effector's body frame, a unit
    /// dual quaternion, constant (a tool centre point: a URDF frame merged by a fixed joint).
    /// The tracker then tracks `q_{e/I} = q_{o_8/I} q_{e/o_8}`. As the 8-array `[r0, r1, r2,
    /// r3, d0, d1, d2, d3]`; the identity (the body's own frame) if absent.
    #[serde(
        default = "body_frame",
        skip_serializing_if = "is_body_frame",
        with = "pose_array"
    )]
    pub end_effector_offset: DualQuaternion,
    /// The actuated inputs, in the order of `ũ` (the thesis: the rail and the six joints).
    pub actuators: Vec<Actuator>,
    /// Gains of the base (absent: Table 5.13's).
    #[serde(default = "thesis_base_gains")]
    pub base_gains: TrackingGains,
    /// Gains of the end effector (absent: Table 5.13's).
    #[serde(default = "thesis_end_effector_gains")]
    pub end_effector_gains: TrackingGains,
    /// How `ũ` is recovered from `E ũ = b` (3.104).
    pub allocation: AllocationSettings,
}

impl Default for TrackerSettings {
    /// Sec. 5.5 on `models/ur10e_rail.toml` with Table 5.13's gains and Table 5.15's QP.
    fn default() -> Self {
        Self {
            base: thesis::CART,
            end_effector: thesis::HAND,
            end_effector_offset: DualQuaternion::IDENTITY,
            actuators: (0..thesis::COORDINATES).map(Actuator::Joint).collect(),
            base_gains: thesis_base_gains(),
            end_effector_gains: thesis_end_effector_gains(),
            allocation: AllocationSettings::Qp(QpSettings::default()),
        }
    }
}

/// Table 5.13's `k_B`, `p_B`.
fn thesis_base_gains() -> TrackingGains {
    TrackingGains::new(thesis::BASE_GAINS.0, thesis::BASE_GAINS.1)
}

/// Table 5.13's `k_E`, `p_E`.
fn thesis_end_effector_gains() -> TrackingGains {
    TrackingGains::new(thesis::END_EFFECTOR_GAINS.0, thesis::END_EFFECTOR_GAINS.1)
}

/// The end effector's own frame: no offset.
fn body_frame() -> DualQuaternion {
    DualQuaternion::IDENTITY
}

/// Whether `c` is the end effector's own frame (then not written).
fn is_body_frame(c: &DualQuaternion) -> bool {
    *c == DualQuaternion::IDENTITY
}

/// A pose as its 8-array `[r0, r1, r2, r3, d0, d1, d2, d3]`.
mod pose_array {
    use dq::DualQuaternion;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub(super) fn serialize<S: Serializer>(q: &DualQuaternion, s: S) -> Result<S::Ok, S::Error> {
        let v: [f64; 8] = q.to_vec8().into();
        v.serialize(s)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<DualQuaternion, D::Error> {
        let v = <[f64; 8]>::deserialize(d)?;
        Ok(DualQuaternion::from_vec8(&v.into()))
    }
}

/// How `ũ` is recovered from `E ũ = b` (3.104): one choice, with its own parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum AllocationSettings {
    /// `ũ = E⁺ b` (Sec. 5.5.1).
    Pseudoinverse,
    /// Singular Direction Avoidance (4.27)–(4.30).
    Sda {
        /// `α₀` of (4.30) (Table 5.14).
        alpha0: f64,
        /// `k_σ` of (4.30) (Table 5.14).
        k_sigma: f64,
    },
    /// The CLF-CBF-QP (4.48)–(4.53).
    Qp(QpSettings),
}

impl AllocationSettings {
    /// SDA with Table 5.14's `α₀` and `k_σ`.
    pub fn thesis_sda() -> Self {
        Self::Sda {
            alpha0: thesis::SDA_ALPHA0,
            k_sigma: thesis::SDA_K_SIGMA,
        }
    }

    /// The allocator of the pseudoinverse and SDA (the QP replaces it).
    pub(crate) fn allocator(&self) -> SvdMethod {
        match *self {
            Self::Sda { alpha0, k_sigma } => SvdMethod::Sda { alpha0, k_sigma },
            Self::Pseudoinverse | Self::Qp(_) => SvdMethod::Pseudoinverse,
        }
    }
}

/// The CLF-CBF-QP (4.53): the CLF relaxation's weight, the barrier rows, the torque bounds and
/// the active-set reuse.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QpSettings {
    /// `p_δ`, the weight of the CLF relaxation `δ` (Table 5.15's `H_δ`).
    pub p_delta: f64,
    /// The barrier rows of (4.48), in order.
    #[serde(default)]
    pub barriers: Vec<BarrierSettings>,
    /// `|ũ_j| ≤ τ_j`, one per actuator, if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_bounds: Option<Vec<f64>>,
    /// Whether the QP tries the previous step's active set, and the active-set method from it,
    /// before calling Clarabel.
    #[serde(default = "reuse_by_default")]
    pub reuse_active_set: bool,
}

/// The active set is reused unless the settings say otherwise.
fn reuse_by_default() -> bool {
    true
}

impl Default for QpSettings {
    /// Table 5.15: `p_δ = 10⁻⁵`, the elbow and wrist barriers with the reciprocal condition.
    fn default() -> Self {
        let reciprocal = |g: ReciprocalGains| ConditionSettings::Reciprocal {
            alpha: g.alpha,
            b: g.b,
            gamma: g.gamma,
        };
        Self {
            p_delta: thesis::P_DELTA,
            barriers: vec![
                BarrierSettings {
                    name: "elbow".into(),
                    function: FunctionSettings::Elbow {
                        index: thesis::ELBOW_COORDINATE,
                    },
                    condition: reciprocal(thesis::ELBOW_GAINS),
                },
                BarrierSettings {
                    name: "wrist".into(),
                    function: FunctionSettings::ThesisWrist {
                        index: thesis::WRIST_COORDINATE,
                    },
                    condition: reciprocal(thesis::WRIST_GAINS),
                },
            ],
            torque_bounds: None,
            reuse_active_set: true,
        }
    }
}

impl QpSettings {
    /// The QP for `m` inputs on `model`, its barriers built from their settings, then the
    /// user-defined `extra` rows. Refuses a barrier name that is empty or given twice (the log
    /// names each row by it); what is refused of a barrier is a
    /// [`ControlError::BarrierSettings`] at its position (a repeated name at the later one).
    pub fn build(
        &self,
        model: &Model,
        m: usize,
        extra: Vec<Box<dyn Barrier + Send>>,
    ) -> Result<ClfCbfQp, ControlError> {
        let at = |index: usize, message: String| ControlError::BarrierSettings { index, message };
        for (i, b) in self.barriers.iter().enumerate() {
            if b.name.trim().is_empty() {
                return Err(at(i, format!("barrier {i} has an empty name")));
            }
            if self.barriers[..i].iter().any(|other| other.name == b.name) {
                return Err(at(
                    i,
                    format!("barrier `{}`: the name is used twice", b.name),
                ));
            }
        }
        let mut rows = self
            .barriers
            .iter()
            .enumerate()
            .map(|(i, b)| b.build(model).map_err(|e| at(i, e.to_string())))
            .collect::<Result<Vec<_>, _>>()?;
        rows.extend(extra);
        let qp = ClfCbfQp::new(m, self.p_delta, rows)?.with_active_set_reuse(self.reuse_active_set);
        match &self.torque_bounds {
            Some(bounds) => qp.with_torque_bounds(bounds),
            None => Ok(qp),
        }
    }
}

/// One barrier row of the QP: a configuration function and the condition on it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarrierSettings {
    /// A name for the log (`"elbow"`, `"wrist"`, `"w_T"`, …).
    pub name: String,
    /// The configuration function `h` (4.34).
    pub function: FunctionSettings,
    /// The condition on `h`.
    pub condition: ConditionSettings,
}

impl BarrierSettings {
    /// The barrier on `model`; its errors name it (``barrier `elbow`: …``).
    pub fn build(&self, model: &Model) -> Result<Box<dyn Barrier + Send>, ControlError> {
        let named =
            |e: BarrierError| ControlError::Settings(format!("barrier `{}`: {e}", self.name));
        let h = self.function.build(model).map_err(named)?;
        self.condition.on(h).map_err(named)
    }
}

/// A configuration function `h(Γ)` (4.34).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum FunctionSettings {
    /// `sin²Γ[index]` (the thesis's elbow).
    Elbow {
        /// Coordinate of Γ.
        index: usize,
    },
    /// `sin²(Γ[index]/2)` (the thesis's wrist).
    ThesisWrist {
        /// Coordinate of Γ.
        index: usize,
    },
    /// `sin²Γ[index]` for a wrist (guards 0 and π).
    Wrist {
        /// Coordinate of Γ.
        index: usize,
    },
    /// `|Γ[index] − kπ|`, the distance \[rad\] from the nearest multiple of π.
    SingularDistance {
        /// Coordinate of Γ.
        index: usize,
    },
    /// `(Γ[index] − min)(max − Γ[index])`.
    Limits {
        /// Coordinate of Γ.
        index: usize,
        /// Lower limit \[rad or m\].
        min: f64,
        /// Upper limit \[rad or m\].
        max: f64,
    },
    /// The task manipulability `w_T` of the listed bodies.
    TaskManipulability {
        /// Bodies whose Jacobians are stacked.
        bodies: Vec<usize>,
    },
}

impl FunctionSettings {
    /// The coordinate of Γ a joint function reads (`None` for `task_manipulability`).
    pub fn index(&self) -> Option<usize> {
        match *self {
            Self::Elbow { index }
            | Self::ThesisWrist { index }
            | Self::Wrist { index }
            | Self::SingularDistance { index }
            | Self::Limits { index, .. } => Some(index),
            Self::TaskManipulability { .. } => None,
        }
    }

    /// The function `h(Γ)` (4.34) on `model`: a barrier's, or a monitor's (evaluated, not
    /// enforced). Refuses a coordinate that `model` does not have.
    pub fn build(&self, model: &Model) -> Result<Box<dyn Configuration + Send>, BarrierError> {
        if let Some(index) = self.index()
            && index >= model.dof()
        {
            return Err(BarrierError::Coordinate {
                index,
                len: model.dof(),
            });
        }
        Ok(match self {
            Self::Elbow { index } => Box::new(JointFunction::elbow(*index)),
            Self::ThesisWrist { index } => Box::new(JointFunction::thesis_wrist(*index)),
            Self::Wrist { index } => Box::new(JointFunction::wrist(*index)),
            Self::SingularDistance { index } => Box::new(JointFunction::singular_distance(*index)),
            Self::Limits { index, min, max } => {
                Box::new(JointFunction::limits(*index, *min, *max)?)
            }
            Self::TaskManipulability { bodies } => {
                Box::new(TaskManipulability::new(model, bodies)?)
            }
        })
    }
}

/// The barrier condition on `h`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ConditionSettings {
    /// The thesis's `Ḃ ≤ γ/B` (4.44) with `α`, `b`, `γ` (Table 5.15's `a`, `b`, `c`).
    Reciprocal {
        /// `α` (a).
        alpha: f64,
        /// `b`.
        b: f64,
        /// `γ` (c).
        gamma: f64,
    },
    /// `ḧ + k₁ ḣ + k₀ (h − h_min) ≥ 0`.
    Exponential {
        /// The margin `h_min`.
        h_min: f64,
        /// `k₁` \[1/s\].
        k1: f64,
        /// `k₀` \[1/s²\].
        k0: f64,
    },
    /// `ḧ + k₁ ḣ + k₀ (h − h_min) ≥ 0` and its discrete-time condition over the control
    /// period `period` ([`crate::barrier::Sampled`]): `h ≥ h_min` at every control instant.
    SampledExponential {
        /// The margin `h_min`.
        h_min: f64,
        /// `k₁` \[1/s\].
        k1: f64,
        /// `k₀` \[1/s²\].
        k0: f64,
        /// The control period `T` \[s\].
        period: f64,
        /// The relative model error `ε` the row is made robust to
        /// ([`Sampled::with_model_error`]); 0 (omitted) for none.
        #[serde(default, skip_serializing_if = "is_zero")]
        model_error: f64,
    },
}

/// Whether a model error is the default, none (for serde).
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl ConditionSettings {
    /// This condition on the configuration function `h`.
    fn on<C: Configuration + Send + 'static>(
        self,
        h: C,
    ) -> Result<Box<dyn Barrier + Send>, BarrierError> {
        Ok(match self {
            Self::Reciprocal { alpha, b, gamma } => {
                Box::new(Reciprocal::new(h, ReciprocalGains { alpha, b, gamma })?)
            }
            Self::Exponential { h_min, k1, k0 } => Box::new(Exponential::new(h, h_min, k1, k0)?),
            Self::SampledExponential {
                h_min,
                k1,
                k0,
                period,
                model_error,
            } => Box::new(
                Sampled::new(Exponential::new(h, h_min, k1, k0)?, period)?
                    .with_model_error(model_error)?,
            ),
        })
    }
}

/// The joint stabilizer's settings (3.75)–(3.82): the controlled coordinates, each actuated by
/// its own joint, their targets and uniform gains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilizerSettings {
    /// The controlled (and actuated) coordinates of Γ.
    pub actuated: Vec<usize>,
    /// `Γ_d` of the controlled coordinates \[rad or m\].
    pub target: Vec<f64>,
    /// `K_p` of every coordinate (absent: Table 5.17's).
    #[serde(default = "thesis_kp")]
    pub kp: f64,
    /// `K_v` of every coordinate (absent: Table 5.17's).
    #[serde(default = "thesis_kv")]
    pub kv: f64,
    /// `K_s` of every coordinate (absent: Table 5.17's).
    #[serde(default = "thesis_ks")]
    pub ks: f64,
}

/// Table 5.17's `K_p`.
fn thesis_kp() -> f64 {
    ManeuverSettings::thesis().arm_kp
}

/// Table 5.17's `K_v`.
fn thesis_kv() -> f64 {
    ManeuverSettings::thesis().arm_kv
}

/// Table 5.17's `K_s`.
fn thesis_ks() -> f64 {
    ManeuverSettings::thesis().arm_ks
}
