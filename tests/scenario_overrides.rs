//! Overrides by dotted keys (`Scenario::with_overrides`, `smm run --set`): every key of the
//! bundled scenarios is reachable (barriers and disturbances by name or index), an override
//! gives the scenario the file with that value written in it gives, and a bad key, type or
//! value is refused with the message the file gets (and the valid keys or items listed).

use std::path::Path;

use smm::scenario::{Override, Scenario, load_scenario, parse_scenario};
use toml::{Table, Value};

mod binary;

use binary::{smm, text};

/// What a scenario is, but where it came from: equal for two scenarios that run the same.
fn essence(s: &Scenario) -> String {
    format!(
        "{} | {} | {} | {:?} | {} | {:?} | {:?} | {:?} | {:?} | {:?}",
        s.name,
        s.description,
        s.model.source,
        s.initial,
        s.duration,
        s.integrator,
        s.control,
        s.disturbances,
        s.log,
        s.limits
    )
}

fn bundled(name: &str) -> Scenario {
    load_scenario(Path::new(&format!("scenarios/{name}.toml"))).unwrap()
}

/// `scenarios/NAME.toml` with `from` replaced by `to` (which must occur once), read from the
/// same folder.
fn edited(name: &str, from: &str, to: &str) -> Result<Scenario, String> {
    let text = std::fs::read_to_string(format!("scenarios/{name}.toml")).unwrap();
    assert_eq!(text.matches(from).count(), 1, "`{from}` in {name}");
    parse_scenario(
        &text.replace(from, to),
        "edited.toml",
        Path::new("scenarios"),
    )
    .map_err(|e| e.to_string())
}

/// Every leaf key of `table` under `prefix`, with its value, as overrides address it.
fn leaves(table: &Table, prefix: &str, out: &mut Vec<(String, Value)>) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            Value::Table(t) => leaves(t, &path, out),
            Value::Array(items) if !items.is_empty() && items.iter().all(Value::is_table) => {
                for (k, item) in items.iter().enumerate() {
                    let t = item.as_table().unwrap();
                    let id = match t.get("name").and_then(Value::as_str) {
                        Some(name) => name.to_owned(),
                        None => k.to_string(),
                    };
                    leaves(t, &format!("{path}.{id}"), out);
                }
            }
            _ => out.push((path, value.clone())),
        }
    }
}

/// Each key of each bundled scenario, set to its own value, leaves the scenario as it is; a
/// key that reached another place (another barrier, a new key) would change it or be refused.
#[test]
fn every_key_of_the_bundled_scenarios_is_reachable() {
    let mut count = 0;
    for entry in std::fs::read_dir("scenarios").unwrap() {
        let path = entry.unwrap().path();
        let scenario = load_scenario(&path).unwrap();
        let tree: Table = toml::from_str(&scenario.source).unwrap();
        let mut keys = Vec::new();
        leaves(&tree, "", &mut keys);
        for (key, value) in keys {
            let o = Override::new(key.clone(), value);
            let again = scenario
                .with_overrides(std::slice::from_ref(&o))
                .unwrap_or_else(|e| panic!("{}: {o}: {e}", path.display()));
            assert_eq!(
                essence(&again),
                essence(&scenario),
                "{}: {o}",
                path.display()
            );
            count += 1;
        }
    }
    assert!(count > 100, "{count} keys");
}

/// An override gives the scenario that the file with that value gives.
#[test]
fn an_override_is_the_file_with_that_value() {
    let cases: [(&str, &str, Value, &str, &str); 7] = [
        (
            "tracking_cbf",
            "control.rate",
            500.into(),
            "rate = 1000 ",
            "rate = 500 ",
        ),
        (
            "tracking_cbf",
            "duration",
            10.into(),
            "duration = 40.0",
            "duration = 10",
        ),
        (
            "tracking_cbf",
            "control.tracker.end_effector_gains.k",
            2.0.into(),
            "k = 3.0",
            "k = 2.0",
        ),
        (
            "tracking_cbf",
            "control.tracker.allocation.barriers.w_T.condition.h_min",
            1e-2.into(),
            "h_min = 5e-3",
            "h_min = 1e-2",
        ),
        (
            "tracking_cbf",
            "control.tracker.allocation.barriers.1.condition.alpha",
            100.0.into(),
            "alpha = 150.0",
            "alpha = 100.0",
        ),
        (
            "tracking_cbf",
            "control.end_effector_reference.center",
            Value::Array(vec![0.4.into(), 1.1.into(), 0.0.into()]),
            "center = [0.5, 1.0, -0.08]",
            "center = [0.4, 1.1, 0.0]",
        ),
        // A key the file does not have, in a table it does not have.
        (
            "tracking_cbf",
            "initial.gamma_dot",
            Value::Array(
                [0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0]
                    .map(Value::from)
                    .to_vec(),
            ),
            "[integrator]",
            "[initial]\ngamma_dot = [0, 0.1, 0, 0, 0, 0, 0]\n[integrator]",
        ),
    ];
    for (name, key, value, from, to) in cases {
        let o = Override::new(key, value);
        let overridden = bundled(name)
            .with_overrides(std::slice::from_ref(&o))
            .unwrap();
        let file = edited(name, from, to).unwrap();
        assert_eq!(essence(&overridden), essence(&file), "{o}");
        assert_ne!(essence(&overridden), essence(&bundled(name)), "{o}");
        // The overridden scenario's text reads back into the same scenario.
        let back = parse_scenario(overridden.to_toml(), "back", Path::new("scenarios")).unwrap();
        assert_eq!(essence(&back), essence(&overridden), "{o}");
        assert_eq!(overridden.origin, "scenarios/tracking_cbf.toml");
    }
    // In order: the last one wins.
    let s = bundled("tracking_cbf")
        .with_overrides(&[Override::new("duration", 3), Override::new("duration", 4)])
        .unwrap();
    assert_eq!(s.duration, 4.0);
}

/// The message after the `file:line:column: ` of a file's error.
fn unlocated(message: &str) -> &str {
    let mut rest = message;
    for _ in 0..3 {
        rest = rest.split_once(':').map_or(rest, |(_, r)| r);
    }
    rest.trim_start()
}

/// A value of the wrong type or out of range: the file's message, after the override's name.
#[test]
fn bad_values_get_the_message_of_the_file() {
    let cases: [(&str, Value, &str, &str); 5] = [
        ("control.rate", (-5).into(), "rate = 1000 ", "rate = -5 "),
        ("control.rate", true.into(), "rate = 1000 ", "rate = true "),
        (
            "control.tracker.allocation.barriers.wrist.condition.alpha",
            "x".into(),
            "alpha = 150.0",
            "alpha = \"x\"",
        ),
        (
            "control.tracker.allocation.method",
            "lu".into(),
            "method = \"qp\"",
            "method = \"lu\"",
        ),
        (
            "duration",
            2e12.into(),
            "duration = 40.0",
            "duration = 2000000000000.0",
        ),
    ];
    for (key, value, from, to) in cases {
        let o = Override::new(key, value);
        let e = bundled("tracking_cbf")
            .with_overrides(std::slice::from_ref(&o))
            .unwrap_err()
            .to_string();
        let file = edited("tracking_cbf", from, to).unwrap_err();
        let expected = format!(
            "scenarios/tracking_cbf.toml: override `{o}`: {}",
            unlocated(&file)
        );
        assert_eq!(e, expected, "{o}");
    }
    // A value the tracker refuses is reported at its table: the one override below it is
    // named; of two, neither is blamed, and the error stays located in the overridden text.
    let p_delta = Override::new("control.tracker.allocation.p_delta", -1.0);
    let reuse = Override::new("control.tracker.allocation.reuse_active_set", false);
    let one = bundled("tracking_cbf")
        .with_overrides(std::slice::from_ref(&p_delta))
        .unwrap_err()
        .to_string();
    assert!(
        one.starts_with(&format!(
            "scenarios/tracking_cbf.toml: override `{p_delta}`: `control.tracker`: p_delta"
        )),
        "{one}"
    );
    let two = bundled("tracking_cbf")
        .with_overrides(&[p_delta, reuse])
        .unwrap_err()
        .to_string();
    assert!(
        two.starts_with("scenarios/tracking_cbf.toml as overridden:") && two.contains("p_delta"),
        "{two}"
    );
}

/// An unknown key lists the valid ones; an unknown barrier lists the barriers; a key through a
/// number says so.
#[test]
fn bad_keys_are_refused_with_the_valid_ones() {
    let refusal = |key: &str| {
        bundled("tracking_cbf")
            .with_overrides(&[Override::new(key, 1.0)])
            .unwrap_err()
            .to_string()
    };
    let e = refusal("control.rat");
    assert!(
        e.contains("override `control.rat = 1.0`: [control]: unknown field `rat`, expected one of `rate`, `controller`"),
        "{e}"
    );
    let e = refusal("durration");
    assert!(
        e.contains("unknown field `durration`") && e.contains("`duration`"),
        "{e}"
    );
    let e = refusal("control.tracker.allocation.barriers.wirst.condition.alpha");
    assert!(
        e.contains("`control.tracker.allocation.barriers` has no item `wirst`")
            && e.contains("(`elbow`, `wrist`, `w_T`)")
            && e.contains("0 to 2"),
        "{e}"
    );
    let e = refusal("duration.s");
    assert!(e.contains("`duration` is a number, not a table"), "{e}");
}

/// `smm run --set`: the overrides change the run; a bad one exits 2 with its message.
#[test]
fn smm_run_takes_overrides() {
    let out = smm(&[
        "run",
        "scenarios/tracking_cbf.toml",
        "--quiet",
        "--set",
        "duration=0.05",
        "--set",
        "control.tracker.allocation.barriers.w_T.condition.h_min=1e-2",
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(stdout.contains("0.050 s"), "{stdout}");
    for (set, needle) in [
        (
            "control.rate=-5",
            "override `control.rate = -5`: `rate` must be positive",
        ),
        ("control.rate", "an override is `key=value`"),
        ("duration=1e400", "not a TOML value"),
    ] {
        let out = smm(&["run", "scenarios/tracking_cbf.toml", "--set", set]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(needle), "{stderr}");
    }
}
