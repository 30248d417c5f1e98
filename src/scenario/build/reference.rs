//! `[control.base_reference]`, `[control.end_effector_reference]`.

use super::*;
use smm_control::thesis;

pub(super) fn reference(
    r: &Option<Spanned<ReferenceToml>>,
    key: &str,
    frame: (usize, DualQuaternion),
    ctx: &Context<'_>,
) -> Result<ReferenceSpec> {
    let src = ctx.src;
    let Some(r) = r else {
        return Ok(ReferenceSpec::Hold);
    };
    let t = r.get_ref();
    let kind = *t.kind.get_ref();
    let position_keys = [("position", span(&t.position)), ("offset", span(&t.offset))];
    let attitude_keys = [
        ("attitude", span(&t.attitude)),
        ("rpy_deg", span(&t.rpy_deg)),
    ];
    let motion_keys = [("start", span(&t.start)), ("duration", span(&t.duration))];
    let center_key = [
        ("center", span(&t.center)),
        ("radius", span(&t.radius)),
        ("rate", span(&t.rate)),
        ("normal", span(&t.normal)),
    ];
    let pose = || -> Result<DualQuaternion> {
        let start = ctx.pose_at_start(frame);
        let position = match one_of(("position", &t.position), ("offset", &t.offset), src)? {
            Some((p, false)) => to_vector(vector3(p, "position", src)?),
            Some((o, true)) => {
                start.translation_reference() + to_vector(vector3(o, "offset", src)?)
            }
            None if kind == ReferenceKind::PointToPoint => {
                return Err(src.invalid_about(
                    &t.kind.span(),
                    key,
                    "a `point_to_point` move needs `position` (inertial) or `offset` (from the \
                     body's position at t = 0) [m]",
                ));
            }
            None => start.translation_reference(),
        };
        let q = attitude(&t.attitude, "attitude", &t.rpy_deg, "rpy_deg", src)?
            .unwrap_or_else(|| start.rotation());
        Ok(DualQuaternion::from_rotation_translation_reference(
            q, position,
        ))
    };
    match kind {
        ReferenceKind::Hold => {
            let choice = format!("`{key}` of type `hold` (the body's pose at t = 0)");
            refuse(&position_keys, &choice, src)?;
            refuse(&attitude_keys, &choice, src)?;
            refuse(&motion_keys, &choice, src)?;
            refuse(&center_key, &choice, src)?;
            Ok(ReferenceSpec::Hold)
        }
        ReferenceKind::Circle => {
            let choice = format!(
                "`{key}` of type `circle` (it takes `center`, `radius`, `rate`, `normal` and \
                 `attitude` or `rpy_deg`)"
            );
            refuse(&position_keys, &choice, src)?;
            refuse(&motion_keys, &choice, src)?;
            let center = t
                .center
                .as_ref()
                .map_or(Ok(thesis::CIRCLE_CENTER), |c| vector3(c, "center", src))?;
            let radius = t.radius.as_ref().map_or(Ok(thesis::CIRCLE_RADIUS), |r| {
                non_negative(r, "radius", src)
            })?;
            let rate = t
                .rate
                .as_ref()
                .map_or(Ok(thesis::CIRCLE_RATE), |w| finite(w, "rate", src))?;
            let plane = match &t.normal {
                None => Circle::thesis().plane(),
                Some(n) => Circle::plane_normal_to(to_vector(vector3(n, "normal", src)?))
                    .ok_or_else(|| src.invalid(&n.span(), "`normal` must be a non-zero vector"))?,
            };
            let attitude = attitude(&t.attitude, "attitude", &t.rpy_deg, "rpy_deg", src)?
                .unwrap_or_else(|| Circle::thesis().attitude());
            Ok(ReferenceSpec::Circle {
                center: to_vector(center),
                radius,
                rate,
                plane,
                attitude,
            })
        }
        ReferenceKind::Constant => {
            let choice = format!("`{key}` of type `constant`");
            refuse(&motion_keys, &choice, src)?;
            refuse(&center_key, &choice, src)?;
            Ok(ReferenceSpec::Constant { pose: pose()? })
        }
        ReferenceKind::PointToPoint => {
            refuse(
                &center_key,
                &format!("`{key}` of type `point_to_point`"),
                src,
            )?;
            let start = t
                .start
                .as_ref()
                .map_or(Ok(0.0), |s| non_negative(s, "start", src))?;
            let Some(duration) = &t.duration else {
                return Err(src.invalid_about(
                    &t.kind.span(),
                    key,
                    "a `point_to_point` move needs `duration` [s]",
                ));
            };
            let duration = positive(duration, "duration", src)?;
            Ok(ReferenceSpec::PointToPoint {
                pose: pose()?,
                start,
                duration,
            })
        }
    }
}
