//! Every buffer one evaluation needs, allocated once per model (Pinocchio's `Data`).

use dq::DualQuaternion;
use nalgebra::{Cholesky, Const, DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};

use crate::Model;
use crate::frame::FrameChange;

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
    /// `(sin, cos)` of half a revolute joint's angle, as its pose was made (others: unused).
    pub(crate) half_turn: Vec<(f64, f64)>,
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
    /// `Γ̈`, from `𝒴̇` through (2.77) and (2.58).
    pub(crate) gamma_ddot: DVector<f64>,
    /// Per joint: `Ad` of the pose of its frame `F_b` in its parent's `F_p`, which carries a
    /// wrench from `F_b` to `F_p` (and its inverse a dual velocity from `F_p` to `F_b`).
    pub(crate) x: Vec<FrameChange>,
    /// Per body: its dual velocity in its frame `F_b` (the base's own).
    pub(crate) v_frame: Vec<Vector6>,
    /// Per body: the articulated inertia `I^A` in its frame, then (but the base) its
    /// projection `I^a = I^A − U D⁻¹ Uᵀ`.
    pub(crate) ia: Vec<Matrix6>,
    /// The Cholesky factor of the base's `P I^A_0` (`P` the swap of the halves of a wrench,
    /// which makes it symmetric positive definite).
    pub(crate) ia0: Cholesky<f64, Const<6>>,
    /// Per joint: `U = I^A S` (its first `d_i` columns) and `D⁻¹ = (Sᵀ U)⁻¹`.
    pub(crate) u_mat: Vec<SMatrix<f64, 6, 3>>,
    pub(crate) d_inv: Vec<Matrix3<f64>>,
    /// Per joint: the velocity-product acceleration `ω^i_{o_k} × ω^i_{i/o_k}` of (2.77).
    pub(crate) c_acc: Vec<Vector6>,
    /// Per body: its own bias wrench `ω × (M ⋆ ω^S) − W` in its frame, from the last solve.
    pub(crate) bias: Vec<Vector6>,
    /// Per body: the articulated bias wrench `p^A`.
    pub(crate) pa: Vec<Vector6>,
    /// Per joint: `u = Q − Sᵀ p^A`, `Q` its actuation paired with its motion components.
    pub(crate) u_force: Vec<Vector3<f64>>,
    /// Per body: its dual acceleration in its frame.
    pub(crate) acc: Vec<Vector6>,
    /// The joint actuation of the last solve.
    pub(crate) actuation: DVector<f64>,
    /// Per body: its composite inertia (its own and its descendants'), in its frame.
    pub(crate) ic: Vec<Matrix6>,
    /// Per joint: its screw matrix `ζ_i` (Table 2.8) in tilde coordinates.
    pub(crate) screw: Vec<SMatrix<f64, 6, 3>>,
    /// The momentum matrix (6 × (6 + D)) and a body Jacobian (8 × D), for the generalized
    /// Jacobian.
    pub(crate) momentum: DMatrix<f64>,
    pub(crate) jacobian: DMatrix<f64>,
    /// Per coupling `k` ([`crate::coupling`]), the response to its unit force `J_cᵀ e_k`: each
    /// body's dual acceleration in its frame (`coupling_acc[k N + b]`) and `Γ̈`
    /// (`coupling_gamma_ddot[k D ..]`); the Cholesky factor of `G = J_c M⁻¹ J_cᵀ` (column-major);
    /// `λ` of the last solve.
    pub(crate) coupling_acc: Vec<Vector6>,
    pub(crate) coupling_gamma_ddot: Vec<f64>,
    pub(crate) coupling_gram: Vec<f64>,
    pub(crate) coupling_force: Vec<f64>,
}

impl Workspace {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let (n, j, k) = (model.n_bodies(), model.n_joints(), model.couplings().len());
        Self {
            pose_joint: vec![DualQuaternion::IDENTITY; j],
            half_turn: vec![(0.0, 1.0); j],
            pose_body: vec![DualQuaternion::IDENTITY; n],
            pose_joint_frame: vec![DualQuaternion::IDENTITY; j],
            w_joint: vec![DualQuaternion::ZERO; j],
            w_parent: vec![DualQuaternion::ZERO; j],
            gamma_dot: DVector::zeros(model.dof()),
            y_dot: vec![DualQuaternion::ZERO; n],
            gamma_ddot: DVector::zeros(model.dof()),
            x: vec![FrameChange::default(); j],
            v_frame: vec![Vector6::zeros(); n],
            ia: vec![Matrix6::zeros(); n],
            ia0: Matrix6::identity()
                .cholesky()
                .expect("the identity is positive definite"),
            u_mat: vec![SMatrix::zeros(); j],
            d_inv: vec![Matrix3::zeros(); j],
            c_acc: vec![Vector6::zeros(); j],
            bias: vec![Vector6::zeros(); n],
            pa: vec![Vector6::zeros(); n],
            u_force: vec![Vector3::zeros(); j],
            acc: vec![Vector6::zeros(); n],
            actuation: DVector::zeros(model.dof()),
            ic: vec![Matrix6::zeros(); n],
            screw: vec![SMatrix::zeros(); j],
            momentum: DMatrix::zeros(6, 6 + model.dof()),
            jacobian: DMatrix::zeros(8, model.dof()),
            coupling_acc: vec![Vector6::zeros(); k * n],
            coupling_gamma_ddot: vec![0.0; k * model.dof()],
            coupling_gram: vec![0.0; k * k],
            coupling_force: vec![0.0; k],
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

    /// `Γ̈` from the last dynamics evaluation.
    pub fn gamma_ddot(&self) -> &DVector<f64> {
        &self.gamma_ddot
    }

    /// `λ` of the last dynamics evaluation, per coupling ([`Model::couplings`]): the generalized
    /// force the coupling puts on its follower (and `−m λ` on its leader) \[N m or N\].
    pub fn coupling_forces(&self) -> &[f64] {
        &self.coupling_force
    }
}
