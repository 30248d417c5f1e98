//! `[control]`'s allocator and `[[control.barrier]]`: the `AllocationSettings`.

use super::*;
use smm_control::thesis;

pub(super) fn allocation(
    t: &ControlToml,
    ctx: &Context<'_>,
    tracked: (usize, usize),
    actuators: &[Actuator],
) -> Result<AllocationSettings> {
    let n_actuators = actuators.len();
    let src = ctx.src;
    let kind = t
        .allocator
        .as_ref()
        .map_or(AllocatorKind::Pinv, |a| *a.get_ref());
    let sda_keys = [("alpha0", span(&t.alpha0)), ("k_sigma", span(&t.k_sigma))];
    let qp_keys = [
        ("p_delta", span(&t.p_delta)),
        ("reuse_active_set", span(&t.reuse_active_set)),
        ("torque_bounds", span(&t.torque_bounds)),
        ("barrier", t.barrier.first().map(Spanned::span)),
    ];
    match kind {
        AllocatorKind::Pinv => {
            refuse(
                &sda_keys,
                "allocator `pinv` (`alpha0`, `k_sigma` are SDA's)",
                src,
            )?;
            refuse(
                &qp_keys,
                "allocator `pinv` (`p_delta`, `reuse_active_set`, `torque_bounds`, barriers are the QP's)",
                src,
            )?;
            Ok(AllocationSettings::Pseudoinverse)
        }
        AllocatorKind::Sda => {
            refuse(
                &qp_keys,
                "allocator `sda` (`p_delta`, `reuse_active_set`, `torque_bounds`, barriers are the QP's)",
                src,
            )?;
            // Table 5.14.
            let alpha0 = opt_positive(&t.alpha0, "alpha0", thesis::SDA_ALPHA0, src)?;
            let k_sigma = t
                .k_sigma
                .as_ref()
                .map_or(Ok(thesis::SDA_K_SIGMA), |k| non_negative(k, "k_sigma", src))?;
            Ok(AllocationSettings::Sda { alpha0, k_sigma })
        }
        AllocatorKind::Qp => {
            refuse(
                &sda_keys,
                "allocator `qp` (`alpha0`, `k_sigma` are SDA's)",
                src,
            )?;
            // Table 5.15's H_δ.
            let p_delta = opt_positive(&t.p_delta, "p_delta", thesis::P_DELTA, src)?;
            let reuse_active_set = t.reuse_active_set.as_ref().is_none_or(|r| *r.get_ref());
            let mut barriers: Vec<BarrierSettings> = Vec::with_capacity(t.barrier.len());
            for b in &t.barrier {
                let period = 1.0 / opt_positive(&t.rate, "rate", DEFAULT_CONTROL_RATE, src)?;
                let spec = barrier(b, ctx, tracked, period)?;
                if barriers.iter().any(|other| other.name == spec.name) {
                    return Err(src.invalid(
                        &b.get_ref().name.span(),
                        format!("barrier name `{}` is used twice", spec.name),
                    ));
                }
                barriers.push(spec);
            }
            let torque_bounds = t
                .torque_bounds
                .as_ref()
                .map(|b| torque_bounds(b, ctx, actuators))
                .transpose()?;
            // The QP (4.53) has the CLF row, one row per barrier and 2m torque-bound rows.
            let rows = 1 + barriers.len() + torque_bounds.as_ref().map_or(0, |b| 2 * b.len());
            if rows > smm_control::qp::MAX_ROWS {
                let at = span(&t.torque_bounds)
                    .or_else(|| span(&t.allocator))
                    .unwrap_or_else(|| t.controller.span());
                return Err(src.invalid(
                    &at,
                    format!(
                        "the QP would have {rows} rows (the CLF, {} barrier(s){}), more than the \
                         {} its exact fallback handles",
                        barriers.len(),
                        if torque_bounds.is_some() {
                            format!(", {} torque bounds", 2 * n_actuators)
                        } else {
                            String::new()
                        },
                        smm_control::qp::MAX_ROWS
                    ),
                ));
            }
            Ok(AllocationSettings::Qp(QpSettings {
                p_delta,
                barriers,
                torque_bounds,
                reuse_active_set,
            }))
        }
    }
}

/// `torque_bounds`: the values given, one per actuated input, or with `"effort"` each
/// actuated joint coordinate's effort limit from the model file (a URDF's `<limit effort>`).
fn torque_bounds(
    bounds: &Spanned<TorqueBounds>,
    ctx: &Context<'_>,
    actuators: &[Actuator],
) -> Result<Vec<f64>> {
    let src = ctx.src;
    let n = actuators.len();
    let values = match bounds.get_ref() {
        KeywordOr::List(v) => {
            if v.len() != n {
                return Err(src.invalid(
                    &bounds.span(),
                    format!(
                        "`torque_bounds` has {} value(s), but the tracker has {n} actuated inputs",
                        v.len()
                    ),
                ));
            }
            v.clone()
        }
        KeywordOr::Keyword(_) => actuators
            .iter()
            .map(|a| match *a {
                Actuator::Joint(k) => {
                    let (joint, limits) = ctx.coordinate_limits(k);
                    limits.and_then(|l| l.effort).ok_or_else(|| {
                        src.invalid(
                            &bounds.span(),
                            format!(
                                "`torque_bounds = \"effort\"`: the model gives no effort limit \
                                 for joint `{}` (coordinate {k}); give `torque_bounds` as one \
                                 value per actuated input [N m or N]",
                                joint.name
                            ),
                        )
                    })
                }
                Actuator::Base(k) => Err(src.invalid(
                    &bounds.span(),
                    format!(
                        "`torque_bounds = \"effort\"`: the base wrench component `{}` has no \
                         effort limit in the model; give `torque_bounds` as one value per \
                         actuated input [N m or N]",
                        BASE_COMPONENTS[k]
                    ),
                )),
            })
            .collect::<Result<Vec<_>>>()?,
    };
    if !values.iter().all(|&x| x.is_finite() && x > 0.0) {
        return Err(src.invalid(
            &bounds.span(),
            "`torque_bounds` must hold positive finite numbers [N m or N]",
        ));
    }
    Ok(values)
}

pub(super) fn barrier(
    b: &Spanned<BarrierToml>,
    ctx: &Context<'_>,
    tracked: (usize, usize),
    period: f64,
) -> Result<BarrierSettings> {
    let src = ctx.src;
    let t = b.get_ref();
    let name = t.name.get_ref().trim().to_owned();
    if name.is_empty() {
        return Err(src.invalid(&t.name.span(), "a barrier's `name` must not be empty"));
    }
    let kind = *t.function.get_ref();
    let function = configuration_function(
        &FunctionKeys {
            function: &t.function,
            index: &t.index,
            min: &t.min,
            max: &t.max,
            bodies: &t.bodies,
        },
        &format!("barrier `{name}`"),
        Some(tracked),
        ctx,
    )?;
    let condition = match t.condition.get_ref() {
        ConditionKind::Reciprocal => {
            refuse(
                &[
                    ("h_min", span(&t.h_min)),
                    ("lambda", span(&t.lambda)),
                    ("k1", span(&t.k1)),
                    ("k0", span(&t.k0)),
                    ("sampled", span(&t.sampled)),
                    ("model_error", span(&t.model_error)),
                ],
                &format!("barrier `{name}`: condition `reciprocal` (it takes `a`, `b`, `c`)"),
                src,
            )?;
            // Table 5.15's elbow and wrist values.
            let defaults = match kind {
                FunctionKind::Elbow => Some(thesis::ELBOW_GAINS),
                FunctionKind::ThesisWrist | FunctionKind::Wrist => Some(thesis::WRIST_GAINS),
                FunctionKind::SingularDistance
                | FunctionKind::Limits
                | FunctionKind::TaskManipulability => None,
            }
            .map(|g| (g.alpha, g.b, g.gamma));
            let value =
                |v: &Option<Spanned<f64>>, key: &str, default: Option<f64>| match (v, default) {
                    (Some(v), _) => positive(v, key, src),
                    (None, Some(d)) => Ok(d),
                    (None, None) => Err(src.invalid(
                        &t.condition.span(),
                        format!(
                            "barrier `{name}`: the reciprocal condition on this function needs \
                             `{key}` (Table 5.15 gives values for the elbow and wrist only)"
                        ),
                    )),
                };
            ConditionSettings::Reciprocal {
                alpha: value(&t.a, "a", defaults.map(|d| d.0))?,
                b: value(&t.b, "b", defaults.map(|d| d.1))?,
                gamma: value(&t.c, "c", defaults.map(|d| d.2))?,
            }
        }
        ConditionKind::Exponential => {
            refuse(
                &[("a", span(&t.a)), ("b", span(&t.b)), ("c", span(&t.c))],
                &format!(
                    "barrier `{name}`: condition `exponential` (it takes `h_min` and `lambda`, or \
                     `k1` and `k0`)"
                ),
                src,
            )?;
            let Some(h_min) = &t.h_min else {
                return Err(src.invalid(
                    &t.condition.span(),
                    format!("barrier `{name}`: the exponential condition needs `h_min`"),
                ));
            };
            let h_min = finite(h_min, "h_min", src)?;
            let (k1, k0) = match (&t.lambda, &t.k1, &t.k0) {
                (Some(l), None, None) => {
                    let l = positive(l, "lambda", src)?;
                    (2.0 * l, l * l)
                }
                (None, Some(k1), Some(k0)) => (positive(k1, "k1", src)?, positive(k0, "k0", src)?),
                (Some(_), Some(k), _) | (Some(_), None, Some(k)) => {
                    return Err(src.invalid(
                        &k.span(),
                        format!(
                            "barrier `{name}`: give `lambda` (k1 = 2λ, k0 = λ²) or `k1` and `k0`, \
                             not both"
                        ),
                    ));
                }
                _ => {
                    return Err(src.invalid(
                        &t.condition.span(),
                        format!(
                            "barrier `{name}`: the exponential condition needs `lambda` \
                             (critically damped: k1 = 2λ, k0 = λ²) or both `k1` and `k0`"
                        ),
                    ));
                }
            };
            match &t.sampled {
                Some(sampled) if *sampled.get_ref() => {
                    if k1 * k1 < 4.0 * k0 {
                        return Err(src.invalid(
                            &sampled.span(),
                            format!(
                                "barrier `{name}`: `sampled` needs real roots, k1² ≥ 4 k0 (got \
                                 k1 = {k1}, k0 = {k0}); `lambda` gives k1² = 4 k0"
                            ),
                        ));
                    }
                    let model_error = match &t.model_error {
                        None => 0.0,
                        Some(e) if (0.0..1.0).contains(e.get_ref()) => *e.get_ref(),
                        Some(e) => {
                            return Err(src.invalid(
                                &e.span(),
                                format!(
                                    "barrier `{name}`: `model_error` must be in [0, 1) (a \
                                     relative error of the model's accelerations), got {}",
                                    e.get_ref()
                                ),
                            ));
                        }
                    };
                    ConditionSettings::SampledExponential {
                        h_min,
                        k1,
                        k0,
                        period,
                        model_error,
                    }
                }
                _ => {
                    if let Some(e) = &t.model_error {
                        return Err(src.invalid(
                            &e.span(),
                            format!(
                                "barrier `{name}`: `model_error` belongs to the discrete-time \
                                 condition: it needs `sampled = true`"
                            ),
                        ));
                    }
                    ConditionSettings::Exponential { h_min, k1, k0 }
                }
            }
        }
    };
    Ok(BarrierSettings {
        name,
        function,
        condition,
    })
}
