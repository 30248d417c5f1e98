//! Chains of single-axis URDF joints through massless links that are one smm joint: three
//! revolute joints on the axes z, y, x of one frame (an S joint, angles ψ, θ, φ), three
//! prismatic joints on its x, y, z (U), a prismatic and a revolute joint on one axis (C). This
//! is how `smm export` writes S, C and U joints, and how URDFs often write ball joints; the
//! massless links in between have no frame of their own once merged.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use smm_dynamics::JointType;

use super::xml::{Joint, Kind, Robot};

/// A chain merged into one joint.
#[derive(Clone, Debug)]
pub(super) struct Chain {
    /// The URDF joints, from the first (whose name the merged joint takes).
    pub joints: Vec<usize>,
    /// The smm joint they are.
    pub kind: JointType,
    /// The merged joint frame in the first URDF joint's frame.
    pub frame: UnitQuaternion<f64>,
}

/// The unit axis of `joint` (the URDF default x without `<axis>`; `None` if zero).
pub(super) fn unit_axis(joint: &Joint) -> Option<Vector3<f64>> {
    match &joint.axis {
        None => Some(Vector3::x()),
        Some((a, _)) => (a.norm() >= 1e-9).then(|| a / a.norm()),
    }
}

/// The joint after `joint` in a chain: its child link is massless and has exactly one child
/// joint, a single-axis one at the link's origin.
fn next(robot: &Robot, joint: usize) -> Option<usize> {
    let child = &robot.joints[joint].child;
    let link = robot.links.iter().find(|l| &l.name == child)?;
    if link.inertial.as_ref().is_some_and(|i| i.mass != 0.0) {
        return None;
    }
    let mut children = robot
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| &j.parent == child);
    let (k, j) = children.next()?;
    let single = matches!(j.kind, Kind::Revolute | Kind::Continuous | Kind::Prismatic);
    let at_origin =
        j.origin.translation.vector.norm() <= 1e-12 && j.origin.rotation.angle() <= 1e-12;
    (children.next().is_none() && single && at_origin).then_some(k)
}

/// The rotation with columns `x`, `y`, `z`, if they are orthonormal and right-handed.
fn frame(x: Vector3<f64>, y: Vector3<f64>, z: Vector3<f64>) -> Option<UnitQuaternion<f64>> {
    let m = Matrix3::from_columns(&[x, y, z]);
    let orthonormal = (m.transpose() * m - Matrix3::identity()).abs().max() <= 1e-9;
    (orthonormal && m.determinant() > 0.0)
        .then(|| UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m)))
}

/// The chain that starts at `first`, if there is one.
pub(super) fn chain_at(robot: &Robot, first: usize) -> Option<Chain> {
    let revolute = |j: usize| matches!(robot.joints[j].kind, Kind::Revolute | Kind::Continuous);
    let prismatic = |j: usize| robot.joints[j].kind == Kind::Prismatic;
    let axis = |j: usize| unit_axis(&robot.joints[j]);
    if !(revolute(first) || prismatic(first)) {
        return None;
    }
    let second = next(robot, first)?;
    if let Some(third) = next(robot, second) {
        let (a1, a2, a3) = (axis(first)?, axis(second)?, axis(third)?);
        let joints = vec![first, second, third];
        if [first, second, third].into_iter().all(revolute)
            && let Some(f) = frame(a3, a2, a1)
        {
            return Some(Chain {
                joints,
                kind: JointType::Spherical,
                frame: f,
            });
        }
        if [first, second, third].into_iter().all(prismatic)
            && let Some(f) = frame(a1, a2, a3)
        {
            return Some(Chain {
                joints,
                kind: JointType::Cartesian,
                frame: f,
            });
        }
    }
    let (a1, a2) = (axis(first)?, axis(second)?);
    let mixed = (revolute(first) && prismatic(second)) || (prismatic(first) && revolute(second));
    (mixed && (a1 - a2).norm() <= 1e-9).then(|| Chain {
        joints: vec![first, second],
        kind: JointType::Cylindrical,
        frame: super::tree::axis_rotation(&a1),
    })
}
