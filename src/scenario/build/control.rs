//! `[control]`: the controller and its settings (`smm_control::settings`), names resolved
//! against the model.

use super::*;
use smm_control::thesis;

pub(super) fn control(c: &Spanned<ControlToml>, ctx: &Context<'_>) -> Result<Control> {
    let src = ctx.src;
    let t = c.get_ref();
    let rate = opt_positive(&t.rate, "rate", DEFAULT_CONTROL_RATE, src)?;
    let tracking_keys = [
        ("base", span(&t.base)),
        ("end_effector", span(&t.end_effector)),
        ("actuated_base", span(&t.actuated_base)),
        ("base_gains", span(&t.base_gains)),
        ("end_effector_gains", span(&t.end_effector_gains)),
        ("allocator", span(&t.allocator)),
        ("alpha0", span(&t.alpha0)),
        ("k_sigma", span(&t.k_sigma)),
        ("p_delta", span(&t.p_delta)),
        ("reuse_active_set", span(&t.reuse_active_set)),
        ("torque_bounds", span(&t.torque_bounds)),
        ("barrier", t.barrier.first().map(Spanned::span)),
    ];
    let references = [
        ("base_reference", span(&t.base_reference)),
        ("end_effector_reference", span(&t.end_effector_reference)),
    ];
    let stabilization_keys = [
        ("target", span(&t.target)),
        ("target_deg", span(&t.target_deg)),
    ];
    let holding_gains = [
        ("kp", span(&t.kp)),
        ("kv", span(&t.kv)),
        ("ks", span(&t.ks)),
    ];
    let relocation_keys = [
        ("center", span(&t.center)),
        ("delta", span(&t.delta)),
        ("margin", span(&t.margin)),
        ("rest", span(&t.rest)),
        ("relocation_gains", span(&t.relocation_gains)),
    ];
    let controller = match t.controller.get_ref() {
        ControllerKind::Tracking => {
            let choice = "controller `tracking`";
            refuse(&stabilization_keys, choice, src)?;
            refuse(&holding_gains, choice, src)?;
            refuse(&relocation_keys, choice, src)?;
            Controller::Tracking(tracking(t, ctx, None)?)
        }
        ControllerKind::JointStabilization => {
            let choice = "controller `joint_stabilization` (it takes `actuated`, `target` or \
                          `target_deg`, `kp`, `kv`, `ks`)";
            refuse(&tracking_keys, choice, src)?;
            refuse(&references, choice, src)?;
            refuse(&relocation_keys, choice, src)?;
            joint_stabilization(t, ctx)?
        }
        ControllerKind::RelocateAndTrack => {
            refuse(
                &stabilization_keys,
                "controller `relocate_and_track` (it holds the initial Γ while relocating)",
                src,
            )?;
            refuse(
                &references,
                "controller `relocate_and_track` (the base reference is (5.13)'s, the end \
                 effector's the thesis's circle at `center`)",
                src,
            )?;
            relocate_and_track(t, ctx)?
        }
    };
    Ok(Control {
        rate,
        controller,
        model: None,
    })
}

/// The joint coordinates named by `actuated`, in the order the names are listed; by default
/// (or `"all"`) every coordinate but the followers of couplings (`smm_dynamics::coupling`),
/// which their leaders drive. Refuses a follower named with its leader.
pub(super) fn actuated_coordinates(t: &ControlToml, ctx: &Context<'_>) -> Result<Vec<usize>> {
    let model = ctx.model;
    let all = || {
        let free = (0..model.n_joints()).filter(|&j| model.coupling_of(j).is_none());
        let joints = model.joints();
        free.flat_map(|j| joints[j].gamma_offset..joints[j].gamma_offset + joints[j].dof())
            .collect()
    };
    let Some(names) = &t.actuated else {
        return Ok(all());
    };
    let list = match names.get_ref() {
        KeywordOr::Keyword(_) => return Ok(all()),
        KeywordOr::List(list) => list,
    };
    let named = |j: usize| list.iter().any(|n| *n.get_ref() == model.joints()[j].name);
    for name in list {
        let Some(c) = model
            .joint_index(name.get_ref())
            .and_then(|j| model.coupling_of(j))
        else {
            continue;
        };
        if named(c.leader) {
            return Err(ctx.src.invalid(
                &name.span(),
                format!(
                    "`actuated`: joints `{}` and `{}` are both actuated, but the first follows \
                     the second (a coupling): one input moves both, so actuate one of them",
                    name.get_ref(),
                    model.joints()[c.leader].name
                ),
            ));
        }
    }
    let mut coordinates = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    for name in list {
        let j = ctx.joint(name.get_ref(), &name.span(), "actuated")?;
        if seen.contains(&name.get_ref().as_str()) {
            return Err(ctx.src.invalid(
                &name.span(),
                format!("`actuated`: joint `{}` is named twice", name.get_ref()),
            ));
        }
        seen.push(name.get_ref());
        let joint = &ctx.model.joints()[j];
        coordinates.extend(joint.gamma_offset..joint.gamma_offset + joint.dof());
    }
    Ok(coordinates)
}

/// The base wrench components of `actuated_base` (default none).
pub(super) fn base_actuators(t: &ControlToml, ctx: &Context<'_>) -> Result<Vec<Actuator>> {
    let Some(names) = &t.actuated_base else {
        return Ok(Vec::new());
    };
    let list = match names.get_ref() {
        KeywordOr::Keyword(_) => return Ok((0..6).map(Actuator::Base).collect()),
        KeywordOr::List(list) => list,
    };
    let mut actuators = Vec::new();
    for name in list {
        let Some(k) = BASE_COMPONENTS.iter().position(|c| c == name.get_ref()) else {
            return Err(ctx.src.invalid(
                &name.span(),
                format!(
                    "`actuated_base`: unknown component `{}`, expected one of {} (force and \
                     torque on the base, body axes) or \"all\"",
                    name.get_ref(),
                    quoted(&BASE_COMPONENTS)
                ),
            ));
        };
        if actuators.contains(&Actuator::Base(k)) {
            return Err(ctx.src.invalid(
                &name.span(),
                format!("`actuated_base`: `{}` is named twice", name.get_ref()),
            ));
        }
        actuators.push(Actuator::Base(k));
    }
    Ok(actuators)
}

pub(super) fn gains(
    g: &Option<Spanned<GainsToml>>,
    key: &str,
    default: (f64, f64),
    src: Source<'_>,
) -> Result<TrackingGains> {
    let Some(g) = g else {
        return Ok(TrackingGains::new(default.0, default.1));
    };
    let t = g.get_ref();
    let k = opt_positive(&t.k, &format!("{key}.k"), default.0, src)?;
    let p = opt_positive(&t.p, &format!("{key}.p"), default.1, src)?;
    let mut gains = TrackingGains::new(k, p);
    if let Some(kt) = &t.k_tilde {
        let v = vector3(kt, &format!("{key}.k_tilde"), src)?;
        if !v.iter().all(|&x| x > 0.0) {
            return Err(src.invalid(
                &kt.span(),
                format!("`{key}.k_tilde` must hold six positive numbers"),
            ));
        }
        gains.k_tilde = dq::Vector6::from_row_slice(&v);
    }
    gains.weight = opt_positive(&t.weight, &format!("{key}.weight"), 1.0, src)?;
    Ok(gains)
}

/// The tracker's configuration; `circle_center` is `Some` for the tracking phase of
/// relocate-and-track, whose references are fixed.
pub(super) fn tracking(
    t: &ControlToml,
    ctx: &Context<'_>,
    circle_center: Option<Vector3<f64>>,
) -> Result<Tracking> {
    let src = ctx.src;
    let body = |v: &Option<Spanned<String>>, key: &str| -> Result<usize> {
        match v {
            Some(name) => ctx.body(name, key),
            None => Err(src.invalid(
                &t.controller.span(),
                format!(
                    "this controller needs `{key}`, the name of the tracked body (the thesis: \
                     base = \"cart\", end_effector = \"wrist_3\")"
                ),
            )),
        }
    };
    let base = body(&t.base, "base")?;
    let (end_effector, end_effector_offset) = match &t.end_effector {
        Some(name) => ctx.body_or_frame(name, "end_effector")?,
        None => (body(&None, "end_effector")?, DualQuaternion::IDENTITY),
    };
    if base == end_effector
        && let Some(e) = &t.end_effector
    {
        return Err(src.invalid(
            &e.span(),
            "`end_effector` must be another body than `base`, or a frame on another body",
        ));
    }
    let mut actuators: Vec<Actuator> = actuated_coordinates(t, ctx)?
        .into_iter()
        .map(Actuator::Joint)
        .collect();
    actuators.extend(base_actuators(t, ctx)?);
    if actuators.is_empty() {
        let at = span(&t.actuated).unwrap_or_else(|| t.controller.span());
        return Err(src.invalid(&at, "the tracker needs at least one actuated input"));
    }
    // Table 5.13.
    let base_gains = gains(&t.base_gains, "base_gains", thesis::BASE_GAINS, src)?;
    let end_effector_gains = gains(
        &t.end_effector_gains,
        "end_effector_gains",
        thesis::END_EFFECTOR_GAINS,
        src,
    )?;
    let allocation = allocation(t, ctx, (base, end_effector), &actuators)?;
    // E of (3.104) is 12 × m: with more inputs than rows EᵀE is singular, which the
    // pseudoinverse refuses and SDA's single regularized direction does not repair.
    if actuators.len() > 12 && !matches!(allocation, AllocationSettings::Qp(_)) {
        let at = span(&t.actuated_base)
            .or_else(|| span(&t.actuated))
            .unwrap_or_else(|| t.controller.span());
        return Err(src.invalid(
            &at,
            format!(
                "{} actuated inputs, but the pseudoinverse and SDA need at most 12 (two tracked \
                 poses): E of (3.104) is 12 × m and must keep full column rank",
                actuators.len()
            ),
        ));
    }
    let (base_reference, end_effector_reference) = match circle_center {
        Some(center) => (
            ReferenceSpec::Hold,
            ReferenceSpec::Circle {
                center,
                radius: Circle::thesis().radius(),
                rate: Circle::thesis().rate(),
                plane: Circle::thesis().plane(),
                attitude: Circle::thesis().attitude(),
            },
        ),
        None => (
            reference(
                &t.base_reference,
                "base_reference",
                (base, DualQuaternion::IDENTITY),
                ctx,
            )?,
            reference(
                &t.end_effector_reference,
                "end_effector_reference",
                (end_effector, end_effector_offset),
                ctx,
            )?,
        ),
    };
    Ok(Tracking {
        tracker: TrackerSettings {
            base,
            end_effector,
            end_effector_offset,
            actuators,
            base_gains,
            end_effector_gains,
            allocation,
        },
        base_reference,
        end_effector_reference,
    })
}

pub(super) fn joint_stabilization(t: &ControlToml, ctx: &Context<'_>) -> Result<Controller> {
    let src = ctx.src;
    let actuated = actuated_coordinates(t, ctx)?;
    if actuated.is_empty() {
        let at = span(&t.actuated).unwrap_or_else(|| t.controller.span());
        return Err(src.invalid(&at, "`actuated` must name at least one joint"));
    }
    let target = match one_of(("target", &t.target), ("target_deg", &t.target_deg), src)? {
        None => DVector::from_iterator(
            actuated.len(),
            actuated.iter().map(|&k| ctx.initial.gamma[k]),
        ),
        Some((v, deg)) => {
            let key = if deg { "target_deg" } else { "target" };
            let d = ctx.model.dof();
            let n = v.get_ref().len();
            if n == d {
                let full = coordinates(v, key, deg, ctx.model, src)?;
                DVector::from_iterator(actuated.len(), actuated.iter().map(|&k| full[k]))
            } else if n == actuated.len() {
                let flags = angular(ctx.model);
                let values = v.get_ref();
                if !values.iter().all(|x| x.is_finite()) {
                    return Err(src.invalid(&v.span(), format!("`{key}` must hold finite numbers")));
                }
                DVector::from_iterator(
                    n,
                    actuated
                        .iter()
                        .zip(values)
                        .map(|(&k, &x)| if deg && flags[k] { x.to_radians() } else { x }),
                )
            } else {
                return Err(src.invalid(
                    &v.span(),
                    format!(
                        "`{key}` has {n} value(s): give all D = {d} coordinates, or one per \
                         actuated coordinate ({})",
                        actuated.len()
                    ),
                ));
            }
        }
    };
    // Table 5.17's K_p = K_v = K_s = 5.
    Ok(Controller::JointStabilization(StabilizerSettings {
        actuated,
        target: target.as_slice().to_vec(),
        // Table 5.17's K_p = K_v = K_s.
        kp: opt_positive(&t.kp, "kp", ManeuverSettings::thesis().arm_kp, src)?,
        kv: opt_positive(&t.kv, "kv", ManeuverSettings::thesis().arm_kv, src)?,
        ks: opt_positive(&t.ks, "ks", ManeuverSettings::thesis().arm_ks, src)?,
    }))
}

pub(super) fn relocate_and_track(t: &ControlToml, ctx: &Context<'_>) -> Result<Controller> {
    let src = ctx.src;
    let thesis = ManeuverSettings::thesis();
    let center = match &t.center {
        Some(c) => to_vector(vector3(c, "center", src)?),
        None => {
            return Err(src.invalid(
                &t.controller.span(),
                "controller `relocate_and_track` needs `center`, the centre of the circle to \
                 track [m] (Table 5.16: [2, 1, -0.08])",
            ));
        }
    };
    if let Some(at) = span(&t.actuated_base) {
        return Err(src.invalid(
            &at,
            "controller `relocate_and_track` takes joint actuators only: its relocation phase \
             is the joint-space stabilization (3.82), which has no base inputs",
        ));
    }
    let tracking = tracking(t, ctx, Some(center))?;
    let rest = opt_positive(&t.rest, "rest", thesis.rest, src)?;
    let nonneg = |v: &Option<Spanned<f64>>, key: &str, default: f64| {
        v.as_ref()
            .map_or(Ok(default), |v| non_negative(v, key, src))
    };
    let settings = ManeuverSettings {
        delta: nonneg(&t.delta, "delta", thesis.delta)?,
        margin: nonneg(&t.margin, "margin", thesis.margin)?,
        rest,
        arm_kp: opt_positive(&t.kp, "kp", thesis.arm_kp, src)?,
        arm_kv: opt_positive(&t.kv, "kv", thesis.arm_kv, src)?,
        arm_ks: opt_positive(&t.ks, "ks", thesis.arm_ks, src)?,
        base: gains(
            &t.relocation_gains,
            "relocation_gains",
            (thesis.base.k, thesis.base.p),
            src,
        )?,
    };
    if let Some(w) = t
        .relocation_gains
        .as_ref()
        .and_then(|g| g.get_ref().weight.as_ref())
    {
        return Err(src.invalid(
            &w.span(),
            "`relocation_gains.weight`: a weight belongs to the tracked bodies' gains \
             (`base_gains`, `end_effector_gains`); the relocation tracks the base alone",
        ));
    }
    Ok(Controller::RelocateAndTrack {
        tracking,
        hold: ctx.initial.gamma.clone(),
        center,
        settings,
    })
}
