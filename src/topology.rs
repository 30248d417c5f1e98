//! A model's topology as `smm check` prints it.

use smm_dynamics::{JointType, Model};

use crate::text::{count, rounded};

/// Bodies, joints and their types, D, R, branches and the total mass of `model`, masses to 4
/// significant digits.
pub fn describe(model: &Model) -> String {
    let mut out = format!(
        "{}, {}, {}; D = {}, R = {}; total mass {} kg\n",
        count(model.n_bodies(), "body", "bodies"),
        count(model.n_joints(), "joint", "joints"),
        count(model.n_branches(), "branch", "branches"),
        count(model.dof(), "joint coordinate", "joint coordinates"),
        count(
            model.n_reactions(),
            "constraint reaction",
            "constraint reactions"
        ),
        rounded(model.total_mass())
    );
    out.push_str("bodies:\n");
    for (i, body) in model.bodies().iter().enumerate() {
        out.push_str(&format!(
            "  {i:>3}  {:<24} {:>9} kg\n",
            body.name,
            rounded(body.mass)
        ));
    }
    out.push_str("joints:\n");
    let bodies = model.bodies();
    for (j, joint) in model.joints().iter().enumerate() {
        let first = joint.gamma_offset;
        let last = first + joint.dof() - 1;
        let coordinates = if first == last {
            format!("Γ[{first}]")
        } else {
            format!("Γ[{first}–{last}]")
        };
        out.push_str(&format!(
            "  {j:>3}  {:<24} {:<15} {} → {}  {coordinates}\n",
            joint.name,
            format!("{} ({})", type_name(joint.kind), joint.kind.letter()),
            bodies[joint.parent].name,
            bodies[joint.child].name,
        ));
    }
    out
}

/// The joint type's name (its letter is that of Table 2.6).
fn type_name(kind: JointType) -> &'static str {
    match kind {
        JointType::Revolute => "revolute",
        JointType::Prismatic => "prismatic",
        JointType::Spherical => "spherical",
        JointType::Cylindrical => "cylindrical",
        JointType::Cartesian => "Cartesian",
    }
}
