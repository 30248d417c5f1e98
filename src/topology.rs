//! A model's topology as `smm check` prints it.

use smm_dynamics::Model;

/// Bodies, joints and their types, D, R, branches and the total mass of `model`.
pub fn describe(model: &Model) -> String {
    let mut out = format!(
        "{} bodies, {} joints, D = {} joint coordinates, R = {} constraint reactions, {} branches, total mass {:.6} kg\n",
        model.n_bodies(),
        model.n_joints(),
        model.dof(),
        model.n_reactions(),
        model.n_branches(),
        model.total_mass()
    );
    out.push_str("bodies:\n");
    for (i, body) in model.bodies().iter().enumerate() {
        out.push_str(&format!(
            "  {i:>3}  {:<24} {:>14.6} kg\n",
            body.name, body.mass
        ));
    }
    out.push_str("joints:\n");
    let bodies = model.bodies();
    for (j, joint) in model.joints().iter().enumerate() {
        out.push_str(&format!(
            "  {j:>3}  {:<24} {:<12} {} → {}  Γ[{}..{}]\n",
            joint.name,
            format!("{:?}", joint.kind),
            bodies[joint.parent].name,
            bodies[joint.child].name,
            joint.gamma_offset,
            joint.gamma_offset + joint.dof()
        ));
    }
    out
}
