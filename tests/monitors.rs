//! `[[monitor]]`: configuration functions watched at the log instants whatever the controller
//! (the pseudoinverse has no barrier of its own), their smallest values in the summary
//! (`monitor_min`). Checked against the functions written out here from the logged Γ, and
//! against the QP's own barrier on the same function; and the file's mistakes refused where
//! they are.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use smm::run::simulate;
use smm::sample::Sample;
use smm::scenario::{Scenario, ScenarioError, load_scenario, parse_scenario};
use smm::summary::Summary;

const MONITORS: &str = r#"
[[monitor]]
name = "elbow"
function = { type = "elbow", index = "elbow" }

[[monitor]]
name = "wrist"
function = { type = "wrist", index = 5 }

[[monitor]]
name = "w_T"
function = { type = "task_manipulability", bodies = ["cart", "wrist_3"] }
"#;

/// `scenarios/<name>` for `duration` s with `extra` appended to its text.
fn scenario(name: &str, duration: f64, extra: &str) -> Result<Scenario, ScenarioError> {
    let path = format!("scenarios/{name}");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replacen("duration = 40.0", &format!("duration = {duration}"), 1);
    parse_scenario(
        &format!("{text}\n{extra}"),
        "test.toml",
        Path::new("scenarios"),
    )
}

fn run(s: &Scenario) -> (Summary, Vec<Sample>) {
    let mut samples = Vec::new();
    let out = simulate(
        s,
        &AtomicBool::new(false),
        &mut |sample| {
            samples.push(sample.clone());
            Ok(())
        },
        &mut |_| {},
    );
    assert_eq!(out.summary.outcome, "completed");
    (out.summary, samples)
}

fn monitor(summary: &Summary, name: &str) -> f64 {
    summary
        .monitor_min
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no monitor {name} in {:?}", summary.monitor_min))
        .1
}

#[test]
fn the_pseudoinverse_s_run_reports_its_joint_functions() {
    let s = scenario("tracking_pinv.toml", 5.0, MONITORS).unwrap();
    let (summary, samples) = run(&s);
    assert_eq!(samples.len(), 501);
    let min_over = |f: &dyn Fn(&[f64]) -> f64| {
        samples
            .iter()
            .map(|x| f(&x.gamma))
            .fold(f64::INFINITY, f64::min)
    };
    // Γ = [rail, shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2, wrist_3].
    let elbow = min_over(&|g| g[3].sin().powi(2));
    let wrist = min_over(&|g| g[5].sin().powi(2));
    assert!((monitor(&summary, "elbow") - elbow).abs() <= 1e-15);
    assert!((monitor(&summary, "wrist") - wrist).abs() <= 1e-15);
    // Not a constant: the wrist comes near its singularity on this circle.
    assert!(wrist < 0.5 * samples[0].gamma[5].sin().powi(2));
    assert!(
        summary.barrier_min.is_empty(),
        "the pseudoinverse has no barrier"
    );
}

#[test]
fn a_monitor_equals_the_qp_s_barrier_on_the_same_function() {
    // tracking_cbf's w_T barrier is on the cart and the hand, the tracked bodies: the
    // monitor's bodies.
    let s = scenario("tracking_cbf.toml", 5.0, MONITORS).unwrap();
    let (summary, samples) = run(&s);
    let logged = samples
        .iter()
        .map(|x| x.barriers.iter().find(|b| b.name == "w_T").unwrap().h)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(monitor(&summary, "w_T"), logged);
    // The barrier's own minimum, over every control instant, is at most the log instants'.
    let barrier = summary
        .barrier_min
        .iter()
        .find(|(n, _)| n == "w_T")
        .unwrap()
        .1;
    assert!(barrier <= logged);
}

#[test]
fn a_free_response_has_monitors_too() {
    let text = r#"
[[monitor]]
name = "wrist"
function = { type = "wrist", index = "wrist_2" }

[[monitor]]
name = "hand"
function = { type = "task_manipulability", bodies = ["wrist_3"] }
"#;
    let mut s = load_scenario(Path::new("scenarios/free_response_1.toml")).unwrap();
    s = s
        .with_overrides(&[smm::scenario::Override::new("duration", 0.5)])
        .unwrap();
    let s = parse_scenario(
        &format!("{}\n{text}", s.to_toml()),
        "test.toml",
        Path::new("scenarios"),
    )
    .unwrap();
    let (summary, samples) = run(&s);
    let wrist = samples
        .iter()
        .map(|x| x.gamma[5].sin().powi(2))
        .fold(f64::INFINITY, f64::min);
    assert!((monitor(&summary, "wrist") - wrist).abs() <= 1e-15);
    assert!(monitor(&summary, "hand") > 0.0);
    assert_eq!(summary.task_sigma_min, None, "no tracker");
}

/// The error of `extra` on tracking_pinv, which must point at the line holding `needle`.
fn refused(extra: &str, needle: &str) -> String {
    let message = scenario("tracking_pinv.toml", 1.0, extra)
        .unwrap_err()
        .to_string();
    let path = "scenarios/tracking_pinv.toml";
    let base = std::fs::read_to_string(path).unwrap();
    let text = format!("{base}\n{extra}");
    let line = 1 + text[..text.find(needle).unwrap()].matches('\n').count();
    assert!(
        message.starts_with(&format!("test.toml:{line}:")),
        "{message} (expected line {line})"
    );
    message
}

#[test]
fn mistakes_are_refused_where_they_are() {
    let m = refused(
        "[[monitor]]\nname = \"\"\nfunction = { type = \"elbow\", index = 3 }\n",
        "name = \"\"",
    );
    assert!(m.contains("must not be empty"), "{m}");
    let m = refused(
        "[[monitor]]\nname = \"a\"\nfunction = { type = \"elbow\", index = 3 }\n\n[[monitor]]\n\
         name = \"a\" # twice\nfunction = { type = \"wrist\", index = 5 }\n",
        "name = \"a\" # twice",
    );
    assert!(m.contains("named twice"), "{m}");
    let m = refused(
        "[[monitor]]\nname = \"e\"\nfunction = { type = \"elbow\" }\n",
        "function = { type = \"elbow\" }\n",
    );
    assert!(m.contains("monitor `e`: missing field `index`"), "{m}");
    let m = refused(
        "[[monitor]]\nname = \"e\"\nfunction = { type = \"elbow\", index = 3 }\n\
         condition = { type = \"exponential\", h_min = 0.1, k1 = 4.0, k0 = 4.0 }\n",
        "condition",
    );
    assert!(m.contains("condition"), "{m}");
    let m = refused(
        "[[monitor]]\nname = \"w\"\nfunction = { type = \"task_manipulability\", bodies = [\"nose\"] }\n",
        "bodies",
    );
    assert!(m.contains("nose"), "{m}");
    let m = refused(
        "[[monitor]]\nname = \"e\"\nfunction = { type = \"elbow\", index = 9 }\n",
        "function = { type = \"elbow\", index = 9 }",
    );
    assert!(
        m.contains("monitor `e`") && m.contains("reads Γ[9] but Γ has 7 coordinates"),
        "{m}"
    );
}

#[test]
fn task_manipulability_needs_bodies_without_a_tracker() {
    let s = load_scenario(Path::new("scenarios/free_response_1.toml")).unwrap();
    let text = format!(
        "{}\n[[monitor]]\nname = \"w\"\nfunction = {{ type = \"task_manipulability\" }}\n",
        s.to_toml()
    );
    let m = parse_scenario(&text, "test.toml", Path::new("scenarios"))
        .unwrap_err()
        .to_string();
    assert!(m.contains("monitor `w`: missing field `bodies`"), "{m}");
}
