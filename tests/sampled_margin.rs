//! The sampled margin (`sampled = true` on an exponential barrier, `smm_control::barrier::Sampled`):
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
/// `wrist_margin`, the thesis's wrist barrier replaced by an exponential one of the same
/// `sampled` (the margin the issue tries, sin²Γ₅ ≥ sin²(0.1)). The minimum over control
/// instants of `h − h_min` of each exponential barrier, the run's outcome and its final hand
/// error.
fn run(rate: u32, sampled: bool, wrist_margin: bool) -> (Vec<(String, f64)>, String, f64) {
    let base = load_scenario(Path::new("scenarios/tracking_cbf.toml")).unwrap();
    let h_wrist = 0.1_f64.sin().powi(2);
    let wrist = format!(
        r#"{{ name = "wrist", function = "wrist", index = "wrist_2", condition = "exponential", h_min = {h_wrist}, lambda = 2.0, sampled = {sampled} }}"#
    );
    let (rate, log_rate, sampled) = (
        rate.to_string(),
        rate.min(100).to_string(),
        sampled.to_string(),
    );
    let mut overrides = vec![
        ("control.rate", rate.as_str()),
        ("log.rate", log_rate.as_str()),
        ("control.barrier.w_T.sampled", sampled.as_str()),
    ];
    if wrist_margin {
        overrides.push(("control.barrier.wrist", wrist.as_str()));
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
    assert!(dipped, "no rate dipped below the margin without `sampled`");
}
