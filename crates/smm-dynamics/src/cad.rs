//! Model data as the thesis measures it (Sec. 5.2): inertias in CAD axes turned into body axes
//! by (5.2)–(5.3), and CAD distances taken in the inertial frame at a reference configuration
//! turned into body-frame offsets by (5.5).

use dq::{DualQuaternion, Quaternion, skew};
use nalgebra::{Matrix3, Vector3};

use crate::{Model, State, Workspace, forward_kinematics};

/// (5.2): `A = I₃ − 2 q0 [q̄]× + 2 [q̄]× [q̄]×` for `q = q_{o/CAD}`. It equals `R(q)ᵀ`, the
/// transpose of the matrix of `v ↦ q v q*`.
pub fn cad_rotation(q_o_cad: &Quaternion) -> Matrix3<f64> {
    let s = skew(&q_o_cad.vector());
    Matrix3::identity() - s * (2.0 * q_o_cad.w) + s * s * 2.0
}

/// (5.3) as printed: `Ī_o = Aᵀ Ī_CAD A` with `A` of (5.2). Since `A = R(q)ᵀ` this is
/// `R Ī_CAD Rᵀ`; `docs/models.md` discusses what that implies for Table 5.4.
pub fn inertia_from_cad(inertia_cad: &Matrix3<f64>, q_o_cad: &Quaternion) -> Matrix3<f64> {
    let a = cad_rotation(q_o_cad);
    a.transpose() * inertia_cad * a
}

/// Vectors measured in the inertial frame at a reference configuration, for one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InertialOffsets {
    /// `r^I_{i/o_k}`: from the parent body's CoM to the joint origin \[m\].
    pub joint_from_parent: Vector3<f64>,
    /// `r^I_{o_{i+1}/i}`: from the joint origin to the child body's CoM \[m\].
    pub child_from_joint: Vector3<f64>,
}

/// (5.5): body-frame offsets `(r^{o_k}_{i/o_k}(0), r^{o_{i+1}}_{o_{i+1}/i})` per joint, from
/// vectors measured in the inertial frame with the joints at `gamma0` and the base attitude
/// `q_base`: each vector is rotated into its body's axes at that configuration,
/// `r^o = q*_{o/I} r^I q_{o/I}`. Only the orientations of `model` are used (its offsets may be
/// zero). The joint's own translation at `gamma0` (P, C, U) is removed from the first vector,
/// so the result is the offset at zero coordinates.
pub fn body_frame_offsets(
    model: &Model,
    gamma0: &[f64],
    q_base: &Quaternion,
    measured: &[InertialOffsets],
) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let mut ws = Workspace::new(model);
    let mut state = State::new(model);
    state.set_q_base(&DualQuaternion::new(*q_base, Quaternion::ZERO));
    state.gamma_mut().copy_from_slice(gamma0);
    forward_kinematics(model, &mut ws, &state);
    model
        .joints()
        .iter()
        .zip(measured)
        .map(|(joint, m)| {
            let q_parent = ws.body_pose(joint.parent).r;
            let q_child = ws.body_pose(joint.child).r;
            let to_body =
                |q: &Quaternion, r: &Vector3<f64>| q.to_local(Quaternion::pure(*r)).vector();
            let g = &gamma0[joint.gamma_offset..joint.gamma_offset + joint.dof()];
            let fixed = DualQuaternion::new(joint.pose_joint_parent.r, Quaternion::ZERO);
            let travel = (fixed * joint.kind.motion(g)).translation_reference();
            (
                to_body(&q_parent, &m.joint_from_parent) - travel,
                to_body(&q_child, &m.child_from_joint),
            )
        })
        .collect()
}
