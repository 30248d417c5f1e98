//! Every buffer one evaluation needs, allocated once per model (Pinocchio's `Data`).

use dq::DualQuaternion;
use nalgebra::{DVector, SMatrix, SVector};

use crate::Model;

/// A 6×6 block of (2.79) in "tilde" coordinates: a body's 6 vector components
/// `[r1, r2, r3, d1, d2, d3]` (the scalar rows 1 and 5 of every 8-vector here are zero, (2.56))
/// or a joint's reduced reaction, padded to 6.
pub(crate) type Matrix6 = SMatrix<f64, 6, 6>;
/// A body's tilde 6-vector, or a joint's padded reduced reaction.
pub(crate) type Vector6 = SVector<f64, 6>;

/// Scratch and results of the kinematics and dynamics of one model. Build it once with
/// [`Workspace::new`]; evaluations reuse it and never allocate.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// `q_{i/o_k}(Γ)`, each joint frame's pose in its parent body (2.40).
    pub(crate) pose_joint: Vec<DualQuaternion>,
    /// `q_{o_i/I}`, each body's pose (2.44).
    pub(crate) pose_body: Vec<DualQuaternion>,
    /// `q_{i/I}`, each joint frame's pose.
    pub(crate) pose_joint_frame: Vec<DualQuaternion>,
    /// `ω^i_{i/o_k}`, each joint's dual velocity (2.76).
    pub(crate) w_joint: Vec<DualQuaternion>,
    /// `q_{i/o_k}* ω^{o_k}_{o_k/I} q_{i/o_k}`: the parent's dual velocity in joint axes.
    pub(crate) w_parent: Vec<DualQuaternion>,
    /// `Γ̇` (2.58).
    pub(crate) gamma_dot: DVector<f64>,
    /// `𝒴̇`: each body's dual acceleration (2.95).
    pub(crate) y_dot: Vec<DualQuaternion>,
    /// `𝒯`: the reduced reaction wrenches (2.57), (2.95).
    pub(crate) reactions: DVector<f64>,
    /// `Γ̈`, from `𝒴̇` through (2.77) and (2.58).
    pub(crate) gamma_ddot: DVector<f64>,
    /// `ℬ₁` (2.85)–(2.86) per body (tilde), then the eliminated right-hand side.
    pub(crate) rhs_body: Vec<Vector6>,
    /// `ℬ₂` (2.87)–(2.88) per joint, padded to 6, then the eliminated right-hand side.
    pub(crate) rhs_joint: Vec<Vector6>,
    /// Per body: the diagonal block `H(M)` (tilde) less its eliminated children, then its
    /// inverse.
    pub(crate) d_body: Vec<Matrix6>,
    /// Per joint: the (padded) diagonal block after eliminating its child, then its inverse.
    pub(crate) d_joint: Vec<Matrix6>,
    /// Per body (but the base): `(𝒮₂₁)_child D_b⁻¹`, folding the body into its parent joint.
    pub(crate) g_body: Vec<Matrix6>,
    /// Per joint: `(𝒮₁₂)_parent D_j⁻¹`, folding the joint into its parent body.
    pub(crate) g_joint: Vec<Matrix6>,
    /// Per joint: `Ad(q_{i/o_k})` and `Ad(q_{i/o_k}*)` of its pose, in tilde coordinates.
    pub(crate) ad_joint: Vec<Matrix6>,
    pub(crate) ad_joint_conj: Vec<Matrix6>,
    /// Per joint: `(𝒮₁₂)` block on its parent body (the child's are the model's).
    pub(crate) s12_parent: Vec<Matrix6>,
    /// Per joint: `(𝒮₂₁)` block on its parent body.
    pub(crate) s21_parent: Vec<Matrix6>,
}

impl Workspace {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let (n, j) = (model.n_bodies(), model.n_joints());
        Self {
            pose_joint: vec![DualQuaternion::IDENTITY; j],
            pose_body: vec![DualQuaternion::IDENTITY; n],
            pose_joint_frame: vec![DualQuaternion::IDENTITY; j],
            w_joint: vec![DualQuaternion::ZERO; j],
            w_parent: vec![DualQuaternion::ZERO; j],
            gamma_dot: DVector::zeros(model.dof()),
            y_dot: vec![DualQuaternion::ZERO; n],
            reactions: DVector::zeros(model.n_reactions()),
            gamma_ddot: DVector::zeros(model.dof()),
            rhs_body: vec![Vector6::zeros(); n],
            rhs_joint: vec![Vector6::zeros(); j],
            d_body: vec![Matrix6::zeros(); n],
            d_joint: vec![Matrix6::zeros(); j],
            g_body: vec![Matrix6::zeros(); n],
            g_joint: vec![Matrix6::zeros(); j],
            ad_joint: vec![Matrix6::zeros(); j],
            ad_joint_conj: vec![Matrix6::zeros(); j],
            s12_parent: vec![Matrix6::zeros(); j],
            s21_parent: vec![Matrix6::zeros(); j],
        }
    }

    /// `q_{o_i/I}` from the last kinematics evaluation.
    pub fn body_pose(&self, i: usize) -> DualQuaternion {
        self.pose_body[i]
    }

    /// `q_{i/I}` of joint frame `j` from the last kinematics evaluation.
    pub fn joint_frame_pose(&self, j: usize) -> DualQuaternion {
        self.pose_joint_frame[j]
    }

    /// `q_{i/o_k}(Γ)` of joint `j` from the last kinematics evaluation.
    pub fn joint_pose(&self, j: usize) -> DualQuaternion {
        self.pose_joint[j]
    }

    /// `ω^i_{i/o_k}` of joint `j` (2.76) from the last velocity evaluation.
    pub fn joint_dual_velocity(&self, j: usize) -> DualQuaternion {
        self.w_joint[j]
    }

    /// `Γ̇` (2.58) from the last velocity evaluation.
    pub fn gamma_dot(&self) -> &DVector<f64> {
        &self.gamma_dot
    }

    /// `𝒴̇`: body `i`'s dual acceleration from the last dynamics evaluation.
    pub fn y_dot(&self, i: usize) -> DualQuaternion {
        self.y_dot[i]
    }

    /// `𝒯`: the reduced reaction wrenches from the last dynamics evaluation.
    pub fn reactions(&self) -> &DVector<f64> {
        &self.reactions
    }

    /// `Γ̈` from the last dynamics evaluation.
    pub fn gamma_ddot(&self) -> &DVector<f64> {
        &self.gamma_ddot
    }
}
