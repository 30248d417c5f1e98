//! A configuration function `h(Γ)` (4.34) of a `[[control.barrier]]` or a `[[monitor]]`:
//! `function` and the keys it takes (`index`, `min`, `max`, `bodies`).

use super::*;

/// The keys of a table that name a configuration function.
pub(super) struct FunctionKeys<'a> {
    pub function: &'a Spanned<FunctionKind>,
    pub index: &'a Option<Spanned<IndexOrName>>,
    pub min: &'a Option<Spanned<f64>>,
    pub max: &'a Option<Spanned<f64>>,
    pub bodies: &'a Option<Spanned<Vec<Spanned<String>>>>,
}

/// The function `t` names; `what` names its table in the messages (``barrier `w_T` ``);
/// `tracked` are the tracker's two bodies, the default `bodies` of `task_manipulability`.
pub(super) fn configuration_function(
    t: &FunctionKeys<'_>,
    what: &str,
    tracked: Option<(usize, usize)>,
    ctx: &Context<'_>,
) -> Result<FunctionSettings> {
    let src = ctx.src;
    let kind = *t.function.get_ref();
    let index = || -> Result<usize> {
        let Some(index) = &t.index else {
            return Err(src.invalid(
                &t.function.span(),
                format!(
                    "{what}: this function needs `index`, a coordinate of Γ (from 0) or \
                     the name of a one-coordinate joint"
                ),
            ));
        };
        let d = ctx.model.dof();
        match index.get_ref() {
            IndexOrName::Index(k) => usize::try_from(*k).ok().filter(|&k| k < d).ok_or_else(|| {
                src.invalid(
                    &index.span(),
                    format!("{what}: `index` {k} is not a coordinate (0 to {})", d - 1),
                )
            }),
            IndexOrName::Name(joint) => {
                let j = ctx.joint(joint, &index.span(), "index")?;
                let joint = &ctx.model.joints()[j];
                if joint.dof() != 1 {
                    return Err(src.invalid(
                        &index.span(),
                        format!(
                            "{what}: joint `{}` has {} coordinates; give the coordinate's \
                             index in Γ instead",
                            joint.name,
                            joint.dof()
                        ),
                    ));
                }
                Ok(joint.gamma_offset)
            }
        }
    };
    Ok(match kind {
        FunctionKind::TaskManipulability => {
            refuse(
                &[
                    ("index", span(t.index)),
                    ("min", span(t.min)),
                    ("max", span(t.max)),
                ],
                &format!("{what}: function `task_manipulability` (it takes `bodies`)"),
                src,
            )?;
            let bodies = match &t.bodies {
                None => match tracked {
                    Some((base, end_effector)) => vec![base, end_effector],
                    None => {
                        return Err(src.invalid(
                            &t.function.span(),
                            format!(
                                "{what}: function `task_manipulability` needs `bodies` when no \
                                 tracker gives the two tracked bodies"
                            ),
                        ));
                    }
                },
                Some(list) => {
                    if list.get_ref().is_empty() {
                        return Err(src.invalid(
                            &list.span(),
                            format!("{what}: `bodies` must name at least one body"),
                        ));
                    }
                    list.get_ref()
                        .iter()
                        .map(|n| ctx.body(n, "bodies"))
                        .collect::<Result<Vec<_>>>()?
                }
            };
            FunctionSettings::TaskManipulability { bodies }
        }
        FunctionKind::Limits => {
            refuse(
                &[("bodies", span(t.bodies))],
                &format!(
                    "{what}: function `limits` (it takes `index`, and `min`, `max` \
                     unless the model gives them)"
                ),
                src,
            )?;
            let index = index()?;
            // Absent, a bound is the model's own (a URDF's `<limit lower upper>`).
            let (joint, limits) = ctx.coordinate_limits(index);
            let bound = |v: &Option<Spanned<f64>>, key: &str, model: Option<f64>| -> Result<f64> {
                match (v, model) {
                    (Some(v), _) => finite(v, key, src),
                    (None, Some(x)) => Ok(x),
                    (None, None) => Err(src.invalid(
                        &t.function.span(),
                        format!(
                            "{what}: function `limits` needs `{key}` [rad or m]: the \
                             model gives no {} limit for joint `{}` (coordinate {index})",
                            if key == "min" { "lower" } else { "upper" },
                            joint.name
                        ),
                    )),
                }
            };
            let min = bound(t.min, "min", limits.and_then(|l| l.lower))?;
            let max = bound(t.max, "max", limits.and_then(|l| l.upper))?;
            if min >= max {
                let at = span(t.max)
                    .or_else(|| span(t.min))
                    .unwrap_or_else(|| t.function.span());
                return Err(src.invalid(
                    &at,
                    format!("{what}: `max` ({max}) must exceed `min` ({min})"),
                ));
            }
            FunctionSettings::Limits { index, min, max }
        }
        FunctionKind::Elbow
        | FunctionKind::ThesisWrist
        | FunctionKind::Wrist
        | FunctionKind::SingularDistance => {
            refuse(
                &[
                    ("bodies", span(t.bodies)),
                    ("min", span(t.min)),
                    ("max", span(t.max)),
                ],
                &format!("{what}: a joint function (it takes `index`)"),
                src,
            )?;
            let index = index()?;
            match kind {
                FunctionKind::Elbow => FunctionSettings::Elbow { index },
                FunctionKind::ThesisWrist => FunctionSettings::ThesisWrist { index },
                FunctionKind::SingularDistance => FunctionSettings::SingularDistance { index },
                _ => FunctionSettings::Wrist { index },
            }
        }
    })
}
