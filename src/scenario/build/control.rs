//! `[control]`: the controller, its settings tables (`smm_control::settings` with names,
//! read by `crate::named_settings`), and its references. Each controller is built once here
//! on the controller's model, so that what it refuses is reported at its table.

use super::*;
use crate::named_settings::{self, SettingsError, Step};
use smm_control::maneuver::{ManeuverSettings, RelocateAndTrack};
use smm_control::{ControlError, JointStabilizer, PoseTracker};

/// `[control]`: the rate, and the controller `controller` names from its own tables (those of
/// another controller refused), names resolved against the controller's model file `own` (its
/// frames, limits and efforts) and built once on it.
pub(super) fn control(
    c: &Spanned<ControlToml>,
    ctx: &Context<'_>,
    own: &ModelFile,
) -> Result<Control> {
    let src = ctx.src;
    let t = c.get_ref();
    let rate = opt_positive(&t.rate, "rate", DEFAULT_CONTROL_RATE, src)?;
    // The tables and keys of `[control]` that belong to one controller or another.
    let keys = [
        ("tracker", span(&t.tracker)),
        ("stabilizer", span(&t.stabilizer)),
        ("maneuver", span(&t.maneuver)),
        ("center", span(&t.center)),
        ("base_reference", span(&t.base_reference)),
        ("end_effector_reference", span(&t.end_effector_reference)),
    ];
    let (takes, choice): (&[&str], _) = match t.controller.get_ref() {
        ControllerKind::Tracking => (
            &["tracker", "base_reference", "end_effector_reference"],
            "controller `tracking` (it takes `[control.tracker]` and the references)",
        ),
        ControllerKind::JointStabilization => (
            &["stabilizer"],
            "controller `joint_stabilization` (it takes `[control.stabilizer]`)",
        ),
        ControllerKind::RelocateAndTrack => (
            &["tracker", "maneuver", "center"],
            "controller `relocate_and_track` (it takes `[control.tracker]`, `[control.maneuver]` \
             and `center`; it holds Γ(0) while relocating, and its references are (5.13)'s and \
             the thesis's circle at `center`)",
        ),
    };
    let others: Vec<_> = keys
        .into_iter()
        .filter(|(k, _)| !takes.contains(k))
        .collect();
    refuse(&others, choice, src)?;
    let controller = match t.controller.get_ref() {
        ControllerKind::Tracking => {
            let tracker = tracker(t, ctx, rate, own)?;
            let base = (tracker.base, DualQuaternion::IDENTITY);
            let end_effector = (tracker.end_effector, tracker.end_effector_offset);
            Controller::Tracking(Tracking {
                base_reference: reference(&t.base_reference, "base_reference", base, ctx)?,
                end_effector_reference: reference(
                    &t.end_effector_reference,
                    "end_effector_reference",
                    end_effector,
                    ctx,
                )?,
                tracker,
            })
        }
        ControllerKind::JointStabilization => {
            let settings = read(&t.stabilizer, "stabilizer", ctx, |v| {
                named_settings::stabilizer_settings(own, v, ctx.initial.gamma.as_slice())
            })?;
            JointStabilizer::from_settings(&own.model, &settings).map_err(|e| {
                let at = span(&t.stabilizer).unwrap_or_else(|| c.span());
                src.invalid_about(&at, "control.stabilizer", e)
            })?;
            Controller::JointStabilization(settings)
        }
        ControllerKind::RelocateAndTrack => relocate_and_track(c, ctx, rate, own)?,
    };
    Ok(Control {
        rate,
        controller,
        model: None,
    })
}

/// `[control.<key>]` read by `settings` (an empty table if the file has none); an error is
/// located at the key it is about.
fn read<T>(
    table: &Option<Spanned<toml::Table>>,
    key: &str,
    ctx: &Context<'_>,
    settings: impl FnOnce(serde_json::Value) -> core::result::Result<T, SettingsError>,
) -> Result<T> {
    let value = match table {
        Some(t) => serde_json::to_value(t.get_ref()),
        None => serde_json::to_value(toml::Table::new()),
    }
    .map_err(|e| ctx.src.invalid(&span(table).unwrap_or(0..0), e.to_string()))?;
    settings(value).map_err(|e| {
        let path = [
            vec![Step::Key("control".into()), Step::Key(key.into())],
            e.path,
        ]
        .concat();
        ctx.src.invalid_at(&path, e.message)
    })
}

/// `[control.tracker]`, built once on the controller's model.
fn tracker(
    t: &ControlToml,
    ctx: &Context<'_>,
    rate: f64,
    own: &ModelFile,
) -> Result<TrackerSettings> {
    if t.tracker.is_none() {
        return Err(ctx.src.invalid(
            &t.controller.span(),
            "this controller needs `[control.tracker]`: the tracked bodies (the thesis: base = \
             \"cart\", end_effector = \"wrist_3\") and the `allocation`",
        ));
    }
    let settings = read(&t.tracker, "tracker", ctx, |v| {
        named_settings::tracker_settings(own, v, Some(1.0 / rate))
    })?;
    PoseTracker::from_settings(&own.model, &settings).map_err(|e| match e {
        // A barrier's refusal is located at its item (a repeated name at the later one).
        ControlError::BarrierSettings { index, message } => ctx.src.invalid_at(
            &[
                Step::Key("control".into()),
                Step::Key("tracker".into()),
                Step::Key("allocation".into()),
                Step::Key("barriers".into()),
                Step::Index(index),
            ],
            message,
        ),
        e => {
            let at = span(&t.tracker).unwrap_or_else(|| t.controller.span());
            ctx.src.invalid_about(&at, "control.tracker", e)
        }
    })?;
    Ok(settings)
}

/// `relocate_and_track`: `center`, `[control.tracker]` for the tracking phase and
/// `[control.maneuver]` (Table 5.17's where absent).
fn relocate_and_track(
    c: &Spanned<ControlToml>,
    ctx: &Context<'_>,
    rate: f64,
    own: &ModelFile,
) -> Result<Controller> {
    let src = ctx.src;
    let t = c.get_ref();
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
    let tracker = tracker(t, ctx, rate, own)?;
    let settings: ManeuverSettings =
        read(&t.maneuver, "maneuver", ctx, named_settings::deserialize)?;
    let hold = ctx.initial.gamma.clone();
    RelocateAndTrack::from_settings(
        &own.model,
        &ctx.initial_state(),
        &tracker,
        hold.as_slice(),
        center,
        settings.clone(),
    )
    // What the maneuver refuses may be about its own settings or about the tracker's (the
    // rail, the actuators): located at the controller.
    .map_err(|e| {
        src.invalid_about(
            &t.controller.span(),
            "control",
            format!("the relocate-and-track maneuver: {e}"),
        )
    })?;
    let circle = Circle::thesis();
    Ok(Controller::RelocateAndTrack {
        tracking: Tracking {
            tracker,
            base_reference: ReferenceSpec::Hold,
            end_effector_reference: ReferenceSpec::Circle {
                center,
                radius: circle.radius(),
                rate: circle.rate(),
                plane: circle.plane(),
                attitude: circle.attitude(),
            },
        },
        hold,
        center,
        settings,
    })
}
