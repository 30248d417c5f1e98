//! Locked joints: a URDF joint held at one coordinate becomes a fixed joint at that pose, so
//! the robot loses that degree of freedom (a braked joint, a closed gripper), as Pinocchio's
//! `buildReducedModel` does with its list of joints to lock.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion};

use super::chains::unit_axis;
use super::xml::{Kind, Robot};

/// Locks the joint `name` of `robot` at `value` \[rad or m\]: its origin becomes
/// `origin · motion(axis, value)` (a rotation about the axis for revolute and continuous
/// joints, a translation along it for prismatic ones) and its kind `fixed`, its `<mimic>`
/// dropped. Refused, with the reason: no such joint, a joint that is not revolute, continuous
/// or prismatic, a value that is not finite or outside the joint's `<limit>`, a zero axis.
pub(crate) fn lock(robot: &mut Robot, name: &str, value: f64) -> Result<(), String> {
    let Some(joint) = robot.joints.iter_mut().find(|j| j.name == name) else {
        let movable: Vec<&str> = robot
            .joints
            .iter()
            .filter(|j| matches!(j.kind, Kind::Revolute | Kind::Continuous | Kind::Prismatic))
            .map(|j| j.name.as_str())
            .collect();
        return Err(format!(
            "no joint `{name}` to lock (its movable joints: {})",
            movable.join(", ")
        ));
    };
    if !value.is_finite() {
        return Err(format!(
            "joint `{name}`: the locked value {value} is not finite"
        ));
    }
    let axis = unit_axis(joint).ok_or_else(|| format!("joint `{name}`: the axis is zero"))?;
    let motion = match joint.kind {
        Kind::Revolute | Kind::Continuous => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Unit::new_unchecked(axis), value),
        ),
        Kind::Prismatic => {
            Isometry3::from_parts(Translation3::from(axis * value), UnitQuaternion::identity())
        }
        other => {
            return Err(format!(
                "joint `{name}` is {}: only revolute, continuous and prismatic joints can be \
                 locked",
                other.name()
            ));
        }
    };
    if joint.kind != Kind::Continuous
        && let Some(limit) = &joint.limit
    {
        let (lower, upper) = (
            limit.lower.unwrap_or(f64::NEG_INFINITY),
            limit.upper.unwrap_or(f64::INFINITY),
        );
        if !(lower..=upper).contains(&value) {
            return Err(format!(
                "joint `{name}`: the locked value {value} is outside its limits [{lower}, {upper}]"
            ));
        }
    }
    joint.origin *= motion;
    joint.kind = Kind::Fixed;
    joint.mimic = None;
    Ok(())
}
