//! The immutable, validated multibody model: bodies, joints and the tree topology
//! (Secs. 2.3.2–2.3.3).

use dq::{DualQuaternion, Quaternion};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::coupling::{Coupling, CouplingSpec};
use crate::dynamics::JointConstants;
use crate::error::ModelError;
use crate::joint::JointType;
use crate::tree::h_block;
use crate::workspace::Matrix6;

mod mass_properties;

pub use mass_properties::MassProperties;

/// Tolerance on `|q| − 1` for the joint orientations a model is given.
pub const UNIT_TOLERANCE: f64 = 1e-9;

/// The largest body mass a model accepts \[kg\]: a thousand times the thesis's guide of
/// 1.02e12 kg (Table 5.1), far below where sums and products of masses overflow, so that the
/// totals of any model are finite.
pub const MAX_MASS: f64 = 1e15;

/// The longest joint offset a model accepts \[m\]: a thousand kilometres.
pub const MAX_LENGTH: f64 = 1e6;

/// The largest inertia entry a model accepts [kg m²]: a body of [`MAX_MASS`] spread over
/// [`MAX_LENGTH`], `MAX_MASS · MAX_LENGTH²`.
pub const MAX_INERTIA: f64 = MAX_MASS * MAX_LENGTH * MAX_LENGTH;

/// Relative tolerance of the triangle inequality on the principal moments: `I_3 − (I_1 + I_2)
/// ≤ TRIANGLE_TOLERANCE · I_3`. A flat plate sits at equality, and its inertia turned from CAD
/// axes carries rounding errors of order 1e-16.
pub const TRIANGLE_TOLERANCE: f64 = 1e-9;

/// A rigid body, its frame `o_i` at its center of mass (Sec. 2.3.3).
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name, unique in the model.
    pub name: String,
    /// Mass `m_{o_i}` \[kg\].
    pub mass: f64,
    /// Inertia `Ī_{o_i}` about the center of mass, in body axes [kg m²].
    pub inertia: Matrix3<f64>,
}

/// A joint as the user describes it (Sec. 2.3.3), before validation.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Name, unique in the model.
    pub name: String,
    /// Type (Table 2.6).
    pub kind: JointType,
    /// Name of the proximal body `o_k`.
    pub parent: String,
    /// Name of the distal body `o_{i+1}`.
    pub child: String,
    /// `q_{i/o_k}` at zero coordinates: the joint frame's attitude in the parent body frame.
    pub q_joint_parent: Quaternion,
    /// `r^{o_k}_{i/o_k}` at zero coordinates: the joint origin from the parent's CoM, in parent
    /// axes \[m\].
    pub r_joint_parent: Vector3<f64>,
    /// `q_{o_{i+1}/i}`: the child body frame's attitude in the joint frame (the thesis uses 1).
    pub q_child_joint: Quaternion,
    /// `r^{o_{i+1}}_{o_{i+1}/i}`: the child's CoM from the joint origin, in child axes \[m\].
    pub r_child_joint: Vector3<f64>,
}

/// A validated joint, placed in the model's depth-first order.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name, unique in the model.
    pub name: String,
    /// Type (Table 2.6).
    pub kind: JointType,
    /// Index of the proximal body `k = N[C(i, :)]`.
    pub parent: usize,
    /// Index of the distal body `P[C(i, :)]`.
    pub child: usize,
    /// Offset of this joint's coordinates in `Γ` (2.36).
    pub gamma_offset: usize,
    /// Offset of this joint's reduced reaction in `𝒯` (2.57).
    pub reaction_offset: usize,
    /// `q_{i/o_k}(0)`, the pose (2.42) of the joint frame in the parent at zero coordinates.
    pub pose_joint_parent: DualQuaternion,
    /// `q_{o_{i+1}/i}`, the constant pose (2.40) of the child body in the joint frame.
    pub pose_child_joint: DualQuaternion,
}

impl Joint {
    /// Degrees of freedom `d_i`.
    pub fn dof(&self) -> usize {
        self.kind.dof()
    }

    /// The pose `q_{i/o_k}(Γ) = q_{i/o_k}(0) · motion(Γ_{J_i})`: the coordinates move the joint
    /// frame in its own axes after the fixed part (Tables 2.6, 5.2–5.3).
    pub fn pose(&self, gamma_joint: &[f64]) -> DualQuaternion {
        let p = self.pose_joint_parent;
        match self.kind {
            JointType::Revolute => self.turned(half_turn(gamma_joint[0])),
            // p (1 + ε ½ z k): the dual part gains p_r (½ z k).
            JointType::Prismatic => {
                let h = 0.5 * gamma_joint[0];
                let r = p.r;
                let shift = Quaternion::new(-r.z * h, r.y * h, -r.x * h, r.w * h);
                DualQuaternion::new(r, p.d + shift)
            }
            _ => p * self.kind.motion(gamma_joint),
        }
    }

    /// A revolute joint's pose from `(sin, cos)` of half its angle ([`half_turn`]):
    /// `p (c + s k)`, each part of `p` a product with the z rotation.
    pub(crate) fn turned(&self, (s, c): (f64, f64)) -> DualQuaternion {
        let p = self.pose_joint_parent;
        let turn = |q: Quaternion| {
            Quaternion::new(
                q.w * c - q.z * s,
                q.x * c + q.y * s,
                q.y * c - q.x * s,
                q.z * c + q.w * s,
            )
        };
        DualQuaternion::new(turn(p.r), turn(p.d))
    }
}

/// `(sin, cos)` of `θ/2`: the rotation quaternion `c + s k` of a revolute joint at angle `θ`.
pub(crate) fn half_turn(theta: f64) -> (f64, f64) {
    (0.5 * theta).sin_cos()
}

/// An immutable, validated multibody tree rooted at the free-floating base (body 0).
///
/// Bodies and joints are stored in depth-first order from the root, children in the order
/// their joints were declared; joint `j` has child body `j + 1`. `Γ` (2.36) and `𝒯` (2.57)
/// follow the joint order.
///
/// A base with one link on a revolute joint:
///
/// ```
/// use dq::Quaternion;
/// use nalgebra::{Matrix3, Vector3};
/// use smm_dynamics::{Body, JointSpec, JointType, ModelBuilder, ModelError};
///
/// let body = |name: &str, mass: f64| Body {
///     name: name.into(),
///     mass,
///     inertia: Matrix3::identity() * mass * 0.1,
/// };
/// let hinge = JointSpec {
///     name: "hinge".into(),
///     kind: JointType::Revolute,
///     parent: "base".into(),
///     child: "link".into(),
///     q_joint_parent: Quaternion::IDENTITY,
///     r_joint_parent: Vector3::new(0.5, 0.0, 0.0),
///     q_child_joint: Quaternion::IDENTITY,
///     r_child_joint: Vector3::new(0.5, 0.0, 0.0),
/// };
/// // Declared child first: the model still orders the bodies from the root.
/// let model = ModelBuilder::new()
///     .body(body("link", 1.0))
///     .body(body("base", 10.0))
///     .joint(hinge.clone())
///     .build()?;
/// assert_eq!(model.body_index("base"), Some(0));
/// assert_eq!((model.n_bodies(), model.dof(), model.total_mass()), (2, 1, 11.0));
/// // The state (2.97): base pose (8), Γ (1), one dual velocity per body (8 each).
/// assert_eq!(model.state_len(), 8 + 1 + 2 * 8);
/// // A revolute joint reacts with 5 of its 6 wrench components.
/// assert_eq!(model.n_reactions(), 5);
///
/// // Invalid input is refused, naming what is wrong.
/// let refused = ModelBuilder::new()
///     .body(body("base", 10.0))
///     .body(body("link", -1.0))
///     .joint(hinge)
///     .build();
/// assert!(matches!(refused, Err(ModelError::NonPositiveMass { .. })));
/// # Ok::<(), ModelError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    dof: usize,
    reactions: usize,
    /// The base's `H(M)` (2.80) in tilde coordinates; per joint, the constants of the
    /// articulated-body recursion.
    base_inertia: Matrix6,
    constants: Vec<JointConstants>,
    /// The joints whose parent is body `b`: `child_joints[child_start[b]..child_start[b + 1]]`.
    child_start: Vec<usize>,
    child_joints: Vec<usize>,
    /// The joint couplings `Γ_f = m Γ_l + o` the dynamics enforce ([`crate::coupling`]).
    couplings: Vec<Coupling>,
}

impl Model {
    /// The joint couplings `Γ_f = m Γ_l + o` that [`crate::forward_dynamics`] enforces (empty
    /// for a tree of independent joints).
    pub fn couplings(&self) -> &[Coupling] {
        &self.couplings
    }

    /// `H(M)` (2.80) of the base in tilde coordinates.
    pub(crate) fn base_inertia(&self) -> &Matrix6 {
        &self.base_inertia
    }

    /// The constants of joint `j` for the articulated-body recursion.
    pub(crate) fn joint_constants(&self, j: usize) -> &JointConstants {
        &self.constants[j]
    }

    /// The constants of every joint, joint order ([`Self::joint_constants`]).
    pub(crate) fn all_joint_constants(&self) -> &[JointConstants] {
        &self.constants
    }

    /// The joints whose parent is `body`, in increasing order.
    pub fn child_joints(&self, body: usize) -> &[usize] {
        &self.child_joints[self.child_start[body]..self.child_start[body + 1]]
    }

    /// The bodies, base first, in depth-first order.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The joints; joint `j` has child body `j + 1`.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Number of bodies `N`.
    pub fn n_bodies(&self) -> usize {
        self.bodies.len()
    }

    /// Number of joints `J = N − 1`.
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    /// Joint degrees of freedom `D = Σ d_i`.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Reaction components `R = Σ (6 − d_i)`.
    pub fn n_reactions(&self) -> usize {
        self.reactions
    }

    /// Length of the state (2.97), `8 + D + 8N`.
    pub fn state_len(&self) -> usize {
        8 + self.dof + 8 * self.n_bodies()
    }

    /// Total mass \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The joint whose child is `body` (`None` for the base).
    pub fn parent_joint(&self, body: usize) -> Option<usize> {
        body.checked_sub(1)
    }

    /// Incidence matrix `C ∈ ℝ^{J×N}` (2.33): `+1` where body j is the distal body of joint i,
    /// `−1` where it is the proximal one.
    pub fn incidence(&self) -> DMatrix<f64> {
        let mut c = DMatrix::zeros(self.n_joints(), self.n_bodies());
        for (i, joint) in self.joints.iter().enumerate() {
            c[(i, joint.child)] = 1.0;
            c[(i, joint.parent)] = -1.0;
        }
        c
    }

    /// Branch termination vector `T ∈ ℝ^N` (2.34): 1 for bodies that end a branch.
    pub fn branch_termination(&self) -> DVector<f64> {
        let mut t = DVector::from_element(self.n_bodies(), 1.0);
        for joint in &self.joints {
            t[joint.parent] = 0.0;
        }
        if self.n_bodies() > 1 {
            t[0] = 0.0;
        }
        t
    }

    /// Number of branches `B`: the bodies that end one.
    pub fn n_branches(&self) -> usize {
        self.branch_termination()
            .iter()
            .filter(|&&t| t == 1.0)
            .count()
    }

    /// Whether `ancestor` lies on the path from the base to `body` (a body is its own ancestor).
    pub fn is_ancestor(&self, ancestor: usize, body: usize) -> bool {
        let mut b = body;
        loop {
            if b == ancestor {
                return true;
            }
            match self.parent_joint(b) {
                Some(j) => b = self.joints[j].parent,
                None => return false,
            }
        }
    }
}

/// Collects bodies and joints, then validates them into a [`Model`].
#[derive(Clone, Debug, Default)]
pub struct ModelBuilder {
    bodies: Vec<Body>,
    joints: Vec<JointSpec>,
    couplings: Vec<CouplingSpec>,
}

impl ModelBuilder {
    /// An empty model.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a body.
    pub fn body(&mut self, body: Body) -> &mut Self {
        self.bodies.push(body);
        self
    }

    /// Adds a joint.
    pub fn joint(&mut self, joint: JointSpec) -> &mut Self {
        self.joints.push(joint);
        self
    }

    /// Couples two 1-DOF joints, `Γ_follower = multiplier Γ_leader + offset`.
    pub fn couple(&mut self, coupling: CouplingSpec) -> &mut Self {
        self.couplings.push(coupling);
        self
    }

    /// Validates the bodies and joints and orders them depth-first from the root.
    ///
    /// Refuses, naming the body or joint: no bodies; repeated names; a non-positive or
    /// non-finite mass, or one above [`MAX_MASS`]; an inertia with an entry above
    /// [`MAX_INERTIA`], not symmetric, not positive definite, or whose principal moments break
    /// the triangle inequality (to [`TRIANGLE_TOLERANCE`]); a joint orientation that is not a
    /// unit quaternion; non-finite offsets or ones longer than [`MAX_LENGTH`]; a joint naming an unknown
    /// body; a body with two parent joints; no root (every body has a parent: a cycle), two
    /// roots (a disconnected body), and bodies on a cycle; a coupling refused by
    /// [`Coupling`]'s rules (an unknown or multi-DOF joint, a joint following itself or two
    /// leaders, a chain, a non-finite multiplier or offset).
    pub fn build(&self) -> Result<Model, ModelError> {
        if self.bodies.is_empty() {
            return Err(ModelError::NoBodies);
        }
        for (k, body) in self.bodies.iter().enumerate() {
            if self.bodies[..k].iter().any(|b| b.name == body.name) {
                return Err(ModelError::DuplicateBody(body.name.clone()));
            }
            check_body(body)?;
        }
        let index_of = |joint: &str, body: &str| {
            self.bodies
                .iter()
                .position(|b| b.name == body)
                .ok_or_else(|| ModelError::UnknownBody {
                    joint: joint.to_owned(),
                    body: body.to_owned(),
                })
        };
        let mut parent_joint: Vec<Option<usize>> = vec![None; self.bodies.len()];
        let mut ends = Vec::with_capacity(self.joints.len());
        for (k, joint) in self.joints.iter().enumerate() {
            if self.joints[..k].iter().any(|j| j.name == joint.name) {
                return Err(ModelError::DuplicateJoint(joint.name.clone()));
            }
            check_joint(joint)?;
            let (p, c) = (
                index_of(&joint.name, &joint.parent)?,
                index_of(&joint.name, &joint.child)?,
            );
            if let Some(first) = parent_joint[c] {
                return Err(ModelError::TwoParents {
                    body: joint.child.clone(),
                    first: self.joints[first].name.clone(),
                    second: joint.name.clone(),
                });
            }
            parent_joint[c] = Some(k);
            ends.push((p, c));
        }
        let mut roots = (0..self.bodies.len()).filter(|&b| parent_joint[b].is_none());
        let root = roots.next().ok_or_else(|| ModelError::NoRoot {
            body: self.bodies[0].name.clone(),
        })?;
        if let Some(second) = roots.next() {
            return Err(ModelError::TwoRoots {
                first: self.bodies[root].name.clone(),
                second: self.bodies[second].name.clone(),
            });
        }
        // Depth-first preorder from the root, children in declaration order.
        let mut order = Vec::with_capacity(self.bodies.len());
        let mut stack = vec![root];
        while let Some(b) = stack.pop() {
            order.push(b);
            let children = ends.iter().filter(|&&(p, _)| p == b).map(|&(_, c)| c);
            let first_len = stack.len();
            stack.extend(children);
            stack[first_len..].reverse();
        }
        if order.len() < self.bodies.len() {
            let body = (0..self.bodies.len())
                .find(|b| !order.contains(b))
                .unwrap_or(0);
            return Err(ModelError::Cycle {
                body: self.bodies[body].name.clone(),
            });
        }
        let mut new_index = vec![0; self.bodies.len()];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }
        let bodies: Vec<Body> = order.iter().map(|&b| self.bodies[b].clone()).collect();
        let (mut gamma_offset, mut reaction_offset) = (0, 0);
        let mut joints = Vec::with_capacity(self.joints.len());
        for &b in &order[1..] {
            let k = parent_joint[b].unwrap_or_default();
            let spec = &self.joints[k];
            joints.push(Joint {
                name: spec.name.clone(),
                kind: spec.kind,
                parent: new_index[ends[k].0],
                child: new_index[b],
                gamma_offset,
                reaction_offset,
                pose_joint_parent: DualQuaternion::from_rotation_translation_reference(
                    spec.q_joint_parent,
                    spec.r_joint_parent,
                ),
                pose_child_joint: DualQuaternion::from_rotation_translation_local(
                    spec.q_child_joint,
                    spec.r_child_joint,
                ),
            });
            gamma_offset += spec.kind.dof();
            reaction_offset += spec.kind.reactions();
        }
        let mut child_start = vec![0; bodies.len() + 1];
        for joint in &joints {
            child_start[joint.parent + 1] += 1;
        }
        for b in 0..bodies.len() {
            child_start[b + 1] += child_start[b];
        }
        let mut couplings: Vec<Coupling> = Vec::with_capacity(self.couplings.len());
        for spec in &self.couplings {
            let c = Coupling::resolve(spec, &joints, &couplings)?;
            couplings.push(c);
        }
        let mut child_joints = vec![0; joints.len()];
        let mut next = child_start.clone();
        for (j, joint) in joints.iter().enumerate() {
            child_joints[next[joint.parent]] = j;
            next[joint.parent] += 1;
        }
        Ok(Model {
            base_inertia: h_block(bodies[0].mass, &bodies[0].inertia),
            constants: (0..joints.len())
                .map(|j| JointConstants::of(&joints, &bodies, j))
                .collect(),
            child_start,
            child_joints,
            bodies,
            joints,
            dof: gamma_offset,
            reactions: reaction_offset,
            couplings,
        })
    }
}

/// Checks one body's mass and inertia (see [`ModelBuilder::build`]).
fn check_body(body: &Body) -> Result<(), ModelError> {
    let name = || body.name.clone();
    if !(body.mass.is_finite() && body.mass > 0.0) {
        return Err(ModelError::NonPositiveMass {
            body: name(),
            mass: body.mass,
        });
    }
    if body.mass > MAX_MASS {
        return Err(ModelError::MassTooLarge {
            body: name(),
            mass: body.mass,
            max: MAX_MASS,
        });
    }
    let i = &body.inertia;
    if !i.iter().all(|x| x.is_finite()) {
        return Err(ModelError::NonFiniteBody {
            body: name(),
            what: "inertia",
        });
    }
    if i.abs().max() > MAX_INERTIA {
        return Err(ModelError::InertiaTooLarge {
            body: name(),
            entry: i.abs().max(),
            max: MAX_INERTIA,
        });
    }
    let asymmetry = (i - i.transpose()).abs().max();
    if asymmetry > 1e-12 * i.abs().max() {
        return Err(ModelError::InertiaNotSymmetric {
            body: name(),
            asymmetry,
        });
    }
    if i.cholesky().is_none() {
        return Err(ModelError::InertiaNotPositiveDefinite { body: name() });
    }
    let mut moments = [0.0; 3];
    moments.copy_from_slice(i.symmetric_eigenvalues().as_slice());
    moments.sort_by(f64::total_cmp);
    let [i1, i2, i3] = moments;
    if i3 - (i1 + i2) > TRIANGLE_TOLERANCE * i3 {
        return Err(ModelError::InertiaNotPhysical {
            body: name(),
            moments,
        });
    }
    Ok(())
}

/// Checks one joint's orientations and offsets (see [`ModelBuilder::build`]).
fn check_joint(joint: &JointSpec) -> Result<(), ModelError> {
    for (what, q) in [
        ("q_joint_parent", joint.q_joint_parent),
        ("q_child_joint", joint.q_child_joint),
    ] {
        let norm = q.norm();
        if !(norm - 1.0).abs().le(&UNIT_TOLERANCE) {
            return Err(ModelError::NonUnitQuaternion {
                joint: joint.name.clone(),
                what,
                norm,
            });
        }
    }
    for (what, r) in [
        ("r_joint_parent", joint.r_joint_parent),
        ("r_child_joint", joint.r_child_joint),
    ] {
        if !r.iter().all(|x| x.is_finite()) {
            return Err(ModelError::NonFiniteJoint {
                joint: joint.name.clone(),
                what,
            });
        }
        if r.norm() > MAX_LENGTH {
            return Err(ModelError::OffsetTooLong {
                joint: joint.name.clone(),
                what,
                length: r.norm(),
                max: MAX_LENGTH,
            });
        }
    }
    if joint.parent == joint.child {
        return Err(ModelError::Cycle {
            body: joint.child.clone(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_specialized_poses_are_the_fixed_pose_times_the_motion() {
        let kinds = [
            JointType::Revolute,
            JointType::Prismatic,
            JointType::Spherical,
            JointType::Cylindrical,
            JointType::Cartesian,
        ];
        let fixed = DualQuaternion::from_rotation_translation_reference(
            Quaternion::from_axis_angle(Vector3::new(0.6, -0.0, 0.8), 0.9),
            Vector3::new(0.3, -1.1, 0.4),
        );
        for kind in kinds {
            let joint = Joint {
                name: "j".into(),
                kind,
                parent: 0,
                child: 1,
                gamma_offset: 0,
                reaction_offset: 0,
                pose_joint_parent: fixed,
                pose_child_joint: DualQuaternion::IDENTITY,
            };
            let gamma = [0.7, -1.3, 0.4];
            let expected = fixed * kind.motion(&gamma[..kind.dof()]);
            let got = joint.pose(&gamma[..kind.dof()]);
            assert!((got - expected).norm() < 1e-15, "{kind}");
        }
    }
}
