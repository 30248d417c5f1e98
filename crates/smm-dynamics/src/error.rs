//! Errors of model validation and of dynamics evaluation.

use thiserror::Error;

/// Why a model was refused; each names the body or joint at fault.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ModelError {
    /// The model has no bodies.
    #[error("the model has no bodies")]
    NoBodies,
    /// Two bodies share a name.
    #[error("two bodies are called `{0}`")]
    DuplicateBody(String),
    /// Two joints share a name.
    #[error("two joints are called `{0}`")]
    DuplicateJoint(String),
    /// A mass that is not a positive finite number.
    #[error("body `{body}`: mass must be positive and finite, got {mass}")]
    NonPositiveMass {
        /// The body.
        body: String,
        /// The mass given.
        mass: f64,
    },
    /// A mass above [`crate::MAX_MASS`].
    #[error("body `{body}`: mass {mass:e} kg exceeds the bound of {max:e} kg")]
    MassTooLarge {
        /// The body.
        body: String,
        /// The mass given.
        mass: f64,
        /// [`crate::MAX_MASS`].
        max: f64,
    },
    /// An inertia matrix that is not symmetric.
    #[error("body `{body}`: inertia is not symmetric (largest |I − Iᵀ| entry {asymmetry:e})")]
    InertiaNotSymmetric {
        /// The body.
        body: String,
        /// Largest entry of `|I − Iᵀ|`.
        asymmetry: f64,
    },
    /// An inertia matrix that is not positive definite.
    #[error("body `{body}`: inertia is not positive definite")]
    InertiaNotPositiveDefinite {
        /// The body.
        body: String,
    },
    /// An inertia whose principal moments no rigid body has: the largest exceeds the sum of
    /// the other two (the triangle inequality `I_3 ≤ I_1 + I_2`).
    #[error(
        "body `{body}`: the principal moments of inertia {moments:?} kg m² violate the triangle \
         inequality (the largest exceeds the sum of the other two, which no rigid body does)"
    )]
    InertiaNotPhysical {
        /// The body.
        body: String,
        /// The principal moments, ascending.
        moments: [f64; 3],
    },
    /// An inertia entry above [`crate::MAX_INERTIA`] in magnitude.
    #[error("body `{body}`: inertia entry {entry:e} kg m² exceeds the bound of {max:e} kg m²")]
    InertiaTooLarge {
        /// The body.
        body: String,
        /// The largest entry in magnitude.
        entry: f64,
        /// [`crate::MAX_INERTIA`].
        max: f64,
    },
    /// A joint orientation that is not a unit quaternion.
    #[error("joint `{joint}`: {what} is not a unit quaternion (norm {norm})")]
    NonUnitQuaternion {
        /// The joint.
        joint: String,
        /// Which of its orientations.
        what: &'static str,
        /// Its norm.
        norm: f64,
    },
    /// A body value with a NaN or infinite entry.
    #[error("body `{body}`: {what} has a non-finite entry")]
    NonFiniteBody {
        /// The body.
        body: String,
        /// Which of its values.
        what: &'static str,
    },
    /// A joint value with a NaN or infinite entry.
    #[error("joint `{joint}`: {what} has a non-finite entry")]
    NonFiniteJoint {
        /// The joint.
        joint: String,
        /// Which of its values.
        what: &'static str,
    },
    /// A joint offset longer than [`crate::MAX_LENGTH`].
    #[error("joint `{joint}`: {what} is {length:e} m long, beyond the bound of {max:e} m")]
    OffsetTooLong {
        /// The joint.
        joint: String,
        /// Which of its offsets.
        what: &'static str,
        /// Its length.
        length: f64,
        /// [`crate::MAX_LENGTH`].
        max: f64,
    },
    /// A joint names a body the model does not have.
    #[error("joint `{joint}`: no body called `{body}`")]
    UnknownBody {
        /// The joint.
        joint: String,
        /// The missing body.
        body: String,
    },
    /// A body is the child of two joints.
    #[error(
        "body `{body}` is the child of two joints, `{first}` and `{second}`: a tree has one parent per body"
    )]
    TwoParents {
        /// The body.
        body: String,
        /// The first joint.
        first: String,
        /// The second joint.
        second: String,
    },
    /// Every body has a parent joint, so the joints close a loop and there is no base.
    #[error(
        "no body is free of a parent joint (a cycle through `{body}`): the base must have none"
    )]
    NoRoot {
        /// A body on the loop.
        body: String,
    },
    /// Two bodies have no parent joint: the model is not connected.
    #[error(
        "bodies `{first}` and `{second}` both lack a parent joint: the model is not connected (one base only)"
    )]
    TwoRoots {
        /// The first parentless body (the base).
        first: String,
        /// The second.
        second: String,
    },
    /// Bodies that are not reachable from the base: their joints form a cycle.
    #[error("body `{body}` lies on a cycle of joints, not reachable from the base")]
    Cycle {
        /// A body on the cycle.
        body: String,
    },
    /// A centre-of-mass offset ([`crate::Model::with_mass_properties`]) longer than
    /// [`crate::MAX_LENGTH`].
    #[error(
        "body `{body}`: the centre-of-mass offset is {length:e} m long, beyond the bound of {max:e} m"
    )]
    ComOffsetTooLong {
        /// The body.
        body: String,
        /// Its length.
        length: f64,
        /// [`crate::MAX_LENGTH`].
        max: f64,
    },
    /// A joint coupling that cannot be made ([`crate::ModelBuilder::couple`]).
    #[error("coupling of joint `{follower}` to `{leader}`: {why}")]
    Coupling {
        /// The follower it names.
        follower: String,
        /// The leader it names.
        leader: String,
        /// Why it is refused.
        why: String,
    },
    /// [`crate::Model::with_mass_properties`] given another number of bodies than the model's.
    #[error("mass properties given for {got} bodies, the model has {expected}")]
    BodyCount {
        /// How many were given.
        got: usize,
        /// The model's bodies.
        expected: usize,
    },
}

impl ModelError {
    /// The body whose physical properties (mass, inertia, centre-of-mass offset, finiteness)
    /// are refused, for the errors that name one.
    pub fn body(&self) -> Option<&str> {
        match self {
            Self::NonPositiveMass { body, .. }
            | Self::MassTooLarge { body, .. }
            | Self::InertiaNotSymmetric { body, .. }
            | Self::InertiaNotPositiveDefinite { body }
            | Self::InertiaNotPhysical { body, .. }
            | Self::InertiaTooLarge { body, .. }
            | Self::NonFiniteBody { body, .. }
            | Self::ComOffsetTooLong { body, .. } => Some(body),
            _ => None,
        }
    }
}

/// Why an evaluation of the dynamics failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum DynamicsError {
    /// An input of the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    Length {
        /// Which input.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length the model needs.
        expected: usize,
    },
    /// An index past the inputs it selects from.
    #[error("{what} {index} is out of range (there are {count})")]
    OutOfRange {
        /// Which kind of input.
        what: &'static str,
        /// The index given.
        index: usize,
        /// How many there are.
        count: usize,
    },
    /// The dynamics could not be solved at this state: an articulated-body inertia (the
    /// default solver), the reaction system `S21 S11⁻¹ S12` of (2.95) (the reference solvers),
    /// a base inertia or the couplings' Gram matrix is singular.
    #[error(
        "the dynamics are singular at this state (an articulated-body inertia, the reaction \
         system of (2.95) or the couplings' Gram matrix cannot be inverted)"
    )]
    Singular,
    /// The state or an input holds NaN or ±∞.
    #[error("{what} has a non-finite entry")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A pose farther than [`POSE_TOLERANCE`](crate::POSE_TOLERANCE) from the unit set.
    #[error(
        "{what} is not a unit dual quaternion (deviation {deviation:e} from the unit set, \
         tolerance {tolerance:e})",
        tolerance = crate::POSE_TOLERANCE
    )]
    NotUnit {
        /// Which pose.
        what: &'static str,
        /// Its [`unit_deviation`](crate::unit_deviation) (NaN if non-finite).
        deviation: f64,
    },
}
