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
    // A coupled joint's entries follow its leader's; a file that gives others is refused.
    let (given_gamma, given_rates) = (gamma.clone(), gamma_dot.clone());
    let (mut gamma, mut gamma_dot) = (gamma, gamma_dot);
    model.apply_couplings(gamma.as_mut_slice(), gamma_dot.as_mut_slice());
    let gamma_key = t.gamma.as_ref().or(t.gamma_deg.as_ref());
    let rates_key = t.gamma_dot.as_ref().or(t.gamma_dot_deg.as_ref());
    followers_as_given(model, gamma_key, &given_gamma, &gamma, src)?;
    followers_as_given(model, rates_key, &given_rates, &gamma_dot, src)?;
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

/// Refuses, at `key`, a file value `given` whose follower entries differ from `coupled`, the
/// same values with the couplings applied ([`Model::apply_couplings`]); nothing to check where
/// the file gives no such key.
fn followers_as_given(
    model: &Model,
    key: Option<&Spanned<Vec<f64>>>,
    given: &DVector<f64>,
    coupled: &DVector<f64>,
    src: Source<'_>,
) -> Result<()> {
    let Some(key) = key else { return Ok(()) };
    let joints = model.joints();
    for c in model.couplings() {
        let f = joints[c.follower].gamma_offset;
        if (coupled[f] - given[f]).abs() > 1e-9 * coupled[f].abs().max(1.0) {
            return Err(src.invalid(
                &key.span(),
                format!(
                    "joint `{}` follows `{}` (Γ = {} Γ_leader + {}): its entry here (rad or m) \
                     is {}, the coupling makes it {}",
                    joints[c.follower].name,
                    joints[c.leader].name,
                    c.multiplier,
                    c.offset,
                    given[f],
                    coupled[f]
                ),
            ));
        }
    }
    Ok(())
}
