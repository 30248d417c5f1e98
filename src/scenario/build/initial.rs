//! `[initial]`: the initial state (2.97) in SI units and radians.

use super::*;

pub(super) fn initial(
    t: Option<&InitialToml>,
    file: &ModelFile,
    src: Source<'_>,
) -> Result<Initial> {
    let empty = InitialToml::default();
    let t = t.unwrap_or(&empty);
    let model = &file.model;
    let d = model.dof();
    let gamma = match one_of(("gamma", &t.gamma), ("gamma_deg", &t.gamma_deg), src)? {
        Some((v, deg)) => coordinates(v, if deg { "gamma_deg" } else { "gamma" }, deg, model, src)?,
        None => file
            .reference_gamma
            .clone()
            .unwrap_or_else(|| DVector::zeros(d)),
    };
    let gamma_dot = match one_of(
        ("gamma_dot", &t.gamma_dot),
        ("gamma_dot_deg", &t.gamma_dot_deg),
        src,
    )? {
        Some((v, deg)) => coordinates(
            v,
            if deg { "gamma_dot_deg" } else { "gamma_dot" },
            deg,
            model,
            src,
        )?,
        None => DVector::zeros(d),
    };
    let (mut gamma, mut gamma_dot) = (gamma, gamma_dot);
    let given = [
        t.gamma.as_ref().or(t.gamma_deg.as_ref()),
        t.gamma_dot.as_ref().or(t.gamma_dot_deg.as_ref()),
    ];
    let (before, rates_before) = (gamma.clone(), gamma_dot.clone());
    model.apply_couplings(gamma.as_mut_slice(), gamma_dot.as_mut_slice());
    for (values, (set, was)) in given
        .iter()
        .zip([(&gamma, &before), (&gamma_dot, &rates_before)])
    {
        let Some(values) = values else { continue };
        let joints = model.joints();
        for c in model.couplings() {
            let f = joints[c.follower].gamma_offset;
            if (set[f] - was[f]).abs() > 1e-9 * set[f].abs().max(1.0) {
                return Err(src.invalid(
                    &values.span(),
                    format!(
                        "joint `{}` follows `{}` (Γ = {} Γ_leader + {}): its entry here (rad or m) is \
                         {}, the coupling makes it {}",
                        joints[c.follower].name,
                        joints[c.leader].name,
                        c.multiplier,
                        c.offset,
                        was[f],
                        set[f]
                    ),
                ));
            }
        }
    }
    let q = attitude(
        &t.base_attitude,
        "base_attitude",
        &t.base_rpy_deg,
        "base_rpy_deg",
        src,
    )?
    .unwrap_or(Quaternion::IDENTITY);
    let vec = |v: &Option<Spanned<Vector>>, key: &str| -> Result<Vector3<f64>> {
        v.as_ref().map_or(Ok(Vector3::zeros()), |v| {
            vector3(v, key, src).map(to_vector)
        })
    };
    let position = vec(&t.base_position, "base_position")?;
    let omega = vec(&t.base_omega, "base_omega")?;
    let velocity = vec(&t.base_velocity, "base_velocity")?;
    Ok(Initial {
        gamma,
        gamma_dot,
        base_pose: DualQuaternion::from_rotation_translation_reference(q, position),
        base_velocity: DualQuaternion::pure(omega, velocity),
    })
}
