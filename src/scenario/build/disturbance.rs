//! `[[disturbance]]`: the exogenous wrenches (5.14).

use super::*;

pub(super) fn disturbance(d: &Spanned<DisturbanceToml>, ctx: &Context<'_>) -> Result<Disturbance> {
    let src = ctx.src;
    let t = d.get_ref();
    let body = ctx.body(&t.body, "body")?;
    let vec = |v: &Option<Spanned<Vector>>, key: &str| -> Result<Option<Vector3<f64>>> {
        v.as_ref()
            .map(|v| vector3(v, key, src).map(to_vector))
            .transpose()
    };
    let required = |v: &Option<Spanned<f64>>, key: &str| -> Result<f64> {
        match v {
            Some(v) => finite(v, key, src),
            None => Err(src.invalid(
                &t.kind.span(),
                format!("a `sinusoid` disturbance needs `{key}`"),
            )),
        }
    };
    let built = match t.kind.get_ref() {
        DisturbanceKind::Sinusoid => {
            refuse(
                &[("force", span(&t.force)), ("torque", span(&t.torque))],
                "a `sinusoid` disturbance (A sin(ω t + φ) along `axis`)",
                src,
            )?;
            let Some(axis) = vec(&t.axis, "axis")? else {
                return Err(src.invalid(
                    &t.kind.span(),
                    "a `sinusoid` disturbance needs `axis`, its direction in inertial axes",
                ));
            };
            let amplitude = required(&t.amplitude, "amplitude")?;
            let omega = required(&t.omega, "omega")?;
            let phase = t
                .phase
                .as_ref()
                .map_or(Ok(0.0), |p| finite(p, "phase", src))?;
            Disturbance::sinusoid(&ctx.file.model, body, axis, amplitude, omega, phase)
        }
        DisturbanceKind::Constant => {
            refuse(
                &[
                    ("axis", span(&t.axis)),
                    ("amplitude", span(&t.amplitude)),
                    ("omega", span(&t.omega)),
                    ("phase", span(&t.phase)),
                ],
                "a `constant` disturbance (`force` and `torque`)",
                src,
            )?;
            let force = vec(&t.force, "force")?.unwrap_or_else(Vector3::zeros);
            let torque = vec(&t.torque, "torque")?.unwrap_or_else(Vector3::zeros);
            Disturbance::constant(&ctx.file.model, body, force, torque)
        }
    };
    let at = span(&t.axis).unwrap_or_else(|| d.span());
    built.map_err(|e| src.invalid(&at, format!("disturbance: {e}")))
}
