//! The sampled margin (a barrier's `condition = { type = "sampled_exponential", … }`,
//! `smm_control::barrier::Sampled`):
//! on `tracking_cbf`-like runs at 100 Hz, 250 Hz and 1 kHz, h ≥ h_min at every control instant
//! for every barrier that uses it, and the tracking still completes; without it the
//! continuous condition, sampled, dips below its margin at some rate.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use smm::run::simulate;
use smm::scenario::{Override, Scenario, load_scenario};

/// Sets `key = value` on `s`.
fn with(s: &Scenario, overrides: &[(&str, &str)]) -> Scenario {
    let overrides: Vec<Override> = overrides
        .iter()
        .map(|(k, v)| Override::parse(&format!("{k}={v}")).unwrap())
        .collect();
    s.with_overrides(&overrides).unwrap()
}

/// `tracking_cbf` at `rate` Hz with w_T's exponential barrier `sampled` or not and, if
/// `wrist_margin`, the thesis's wrist barrier replaced by an exponential one, sampled alike
/// (the margin the issue tries, sin²Γ₅ ≥ sin²(0.1)). The minimum over control
/// instants of `h − h_min` of each exponential barrier, the run's outcome and its final hand
/// error.
fn run(rate: u32, sampled: bool, wrist_margin: bool) -> (Vec<(String, f64)>, String, f64) {
    let base = load_scenario(Path::new("scenarios/tracking_cbf.toml")).unwrap();
    let h_wrist = 0.1_f64.sin().powi(2);
    let condition = if sampled {
        "\"sampled_exponential\""
    } else {
        "\"exponential\""
    };
    // λ = 2 /s: k1 = 2λ, k0 = λ².
    let wrist = format!(
        r#"{{ name = "wrist", function = {{ type = "wrist", index = "wrist_2" }}, condition = {{ type = {condition}, h_min = {h_wrist}, k1 = 4.0, k0 = 4.0 }} }}"#
    );
    let (rate, log_rate) = (rate.to_string(), rate.min(100).to_string());
    let mut overrides = vec![
        ("control.rate", rate.as_str()),
        ("log.rate", log_rate.as_str()),
        (
            "control.tracker.allocation.barriers.w_T.condition.type",
            condition,
        ),
    ];
    if wrist_margin {
        overrides.push(("control.tracker.allocation.barriers.wrist", wrist.as_str()));
    }
    let s = with(&base, &overrides);
    let out = simulate(&s, &AtomicBool::new(false), &mut |_| Ok(()), &mut |_| {});
    assert!(
        out.error.is_none(),
        "{} Hz: {:?}",
        s.control.as_ref().unwrap().rate,
        out.error
    );
    let margins = [("wrist", h_wrist), ("w_T", 5e-3)];
    let min_h = out
        .summary
        .barrier_min
        .iter()
        .map(|(name, h)| {
            let exponential = name == "w_T" || wrist_margin;
            let h_min = margins.iter().find(|(n, _)| n == name && exponential);
            let h_min = h_min.map_or(f64::NAN, |m| m.1);
            (name.clone(), h - h_min)
        })
        .filter(|(_, e)| !e.is_nan())
        .collect();
    (
        min_h,
        out.summary.outcome.clone(),
        out.summary.position_error_final.unwrap_or(f64::NAN),
    )
}

#[test]
fn the_sampled_margin_holds_at_every_control_instant() {
    let mut dipped = false;
    for wrist_margin in [false, true] {
        for rate in [100, 250, 1000] {
            let (without, _, e_without) = run(rate, false, wrist_margin);
            let (with, outcome, e_with) = run(rate, true, wrist_margin);
            println!(
                "{rate} Hz{}: min h − h_min without {without:?} (final hand error {e_without:.2e} \
                 m), sampled {with:?} (final hand error {e_with:.2e} m)",
                if wrist_margin { ", wrist margin" } else { "" }
            );
            assert_eq!(outcome, "completed", "{rate} Hz");
            assert_eq!(with.len(), 1 + usize::from(wrist_margin), "{with:?}");
            for (name, e) in &with {
                assert!(*e >= 0.0, "{rate} Hz, {name}: min h − h_min = {e:e}");
            }
            dipped |= without.iter().any(|(_, e)| *e < 0.0);
        }
    }
    // The check can fail: the continuous condition, sampled, does dip somewhere.
    assert!(
        dipped,
        "no rate dipped below the margin without `sampled_exponential`"
    );
}

/// The margin on a plant that is not the controller's model: `tracking_cbf` with the wrist
/// margin, every body of the plant 10 % lighter in mass and 10 % heavier in inertia (the
/// controller keeps the nominal model), at 100 Hz where the step is coarsest. With
/// `model_error = 0.25` on both sampled barriers, h ≥ h_min at every control instant, and the
/// run still tracks; the minima without it are printed beside (this plant does not break the
/// plain row: 1.9e-6 above the wrist's margin either way).
#[test]
fn a_model_error_holds_the_margin_on_a_perturbed_plant() {
    let base = load_scenario(Path::new("scenarios/tracking_cbf.toml")).unwrap();
    let h_wrist = 0.1_f64.sin().powi(2);
    let minima = |model_error: f64| {
        let robust = if model_error > 0.0 {
            format!(", model_error = {model_error}")
        } else {
            String::new()
        };
        // λ = 2 /s: k1 = 2λ, k0 = λ².
        let wrist = format!(
            r#"{{ name = "wrist", function = {{ type = "wrist", index = "wrist_2" }}, condition = {{ type = "sampled_exponential", h_min = {h_wrist}, k1 = 4.0, k0 = 4.0{robust} }} }}"#
        );
        let mut overrides = vec![
            ("control.rate", "100".to_string()),
            ("log.rate", "100".to_string()),
            (
                "control.tracker.allocation.barriers.w_T.condition.type",
                "\"sampled_exponential\"".to_string(),
            ),
            ("control.tracker.allocation.barriers.wrist", wrist),
            (
                "plant.perturbation",
                r#"[{ body = "*", mass_scale = 0.9, inertia_scale = 1.1 }]"#.to_string(),
            ),
        ];
        if model_error > 0.0 {
            overrides.push((
                "control.tracker.allocation.barriers.w_T.condition.model_error",
                model_error.to_string(),
            ));
        }
        let pairs: Vec<(&str, &str)> = overrides.iter().map(|(k, v)| (*k, v.as_str())).collect();
        let s = with(&base, &pairs);
        let out = simulate(&s, &AtomicBool::new(false), &mut |_| Ok(()), &mut |_| {});
        assert!(out.error.is_none(), "{:?}", out.error);
        let margins = [("wrist", h_wrist), ("w_T", 5e-3)];
        let gaps: Vec<(String, f64)> = margins
            .iter()
            .map(|(name, h_min)| {
                let h = out.summary.barrier_min.iter().find(|(n, _)| n == name);
                (name.to_string(), h.unwrap().1 - h_min)
            })
            .collect();
        (gaps, out.summary.position_error_final.unwrap())
    };
    let (without, e_without) = minima(0.0);
    let (robust, e_robust) = minima(0.25);
    println!(
        "perturbed plant, 100 Hz: min h − h_min without model_error {without:?} (final error \
         {e_without:.2e} m), with 0.25 {robust:?} ({e_robust:.2e} m)"
    );
    for (name, gap) in &robust {
        assert!(*gap >= 0.0, "{name}: min h − h_min = {gap:e}");
    }
    assert!(e_robust < 0.05, "final hand error {e_robust} m");
    // The key reaches the rows: the robust run is another run. (That the row holds a plant
    // which the plain one does not is `Sampled`'s unit test, on a plant made to break it.)
    assert_ne!(robust, without);
}

/// `model_error` belongs to a sampled exponential barrier and is a fraction below 1.
#[test]
fn a_model_error_is_refused_where_it_does_not_apply() {
    let base = load_scenario(Path::new("scenarios/tracking_cbf.toml")).unwrap();
    let refused = |overrides: &[(&str, &str)]| {
        let overrides: Vec<Override> = overrides
            .iter()
            .map(|(k, v)| Override::parse(&format!("{k}={v}")).unwrap())
            .collect();
        base.with_overrides(&overrides).unwrap_err().to_string()
    };
    let model_error = "control.tracker.allocation.barriers.w_T.condition.model_error";
    let sampled = (
        "control.tracker.allocation.barriers.w_T.condition.type",
        "\"sampled_exponential\"",
    );
    for (overrides, says) in [
        // The exponential condition and the reciprocal one have no such key.
        (
            vec![(model_error, "0.1")],
            "`control.tracker.allocation.barriers[2].condition.model_error`: unknown field \
             `model_error`, expected one of `h_min`, `k1`, `k0`",
        ),
        (
            vec![(
                "control.tracker.allocation.barriers.elbow.condition.model_error",
                "0.1",
            )],
            "`control.tracker.allocation.barriers[0].condition.model_error`: unknown field \
             `model_error`, expected one of `alpha`, `b`, `gamma`",
        ),
        (
            vec![sampled, (model_error, "1.0")],
            "barrier `w_T`: model_error = 1: must be in [0, 1)",
        ),
    ] {
        let e = refused(&overrides);
        assert!(e.contains(says), "{e}");
    }
}
