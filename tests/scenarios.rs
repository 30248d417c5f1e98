//! Every bundled scenario runs (shortened to a few seconds) and its MCAP log, read back with the
//! Rust reader, holds what the run did: the channels and schemas the scenario implies, one
//! message per log instant, the scenario text, and values that obey the physics or the
//! controller's guarantees (energy constant in the free response, barriers positive in the CBF
//! runs, the maneuver's phase).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use smm::log::{LogContents, LogMeta, McapLog, read_log};
use smm::run::simulate;
use smm::scenario::{Controller, load_scenario};
use smm::summary::Summary;
use smm_control::settings::AllocationSettings;

/// Runs `scenarios/<name>.toml` for `seconds` with a log; returns the summary and what the log
/// holds.
fn run(name: &str, seconds: f64) -> (Summary, LogContents, smm::scenario::Scenario) {
    let path = PathBuf::from(format!("scenarios/{name}.toml"));
    let mut scenario = load_scenario(&path).unwrap();
    scenario.duration = seconds.min(scenario.duration);
    let dir = std::env::temp_dir().join(format!("smm-scenarios-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log_path = dir.join(format!("{name}.mcap"));
    let meta = LogMeta {
        scenario_name: &scenario.name,
        scenario_origin: &scenario.origin,
        scenario_text: &scenario.source,
        model: &scenario.model.model,
        visuals: &scenario.model.visuals,
        smm_version: env!("CARGO_PKG_VERSION"),
    };
    let mut log = McapLog::create(&log_path, &meta, &scenario.log.channels).unwrap();
    let out = simulate(
        &scenario,
        &AtomicBool::new(false),
        &mut |s| log.write(s).map_err(|e| e.to_string()),
        &mut |_| {},
    );
    assert!(out.error.is_none(), "{name}: {:?}", out.error);
    log.finish(&out.summary).unwrap();
    let contents = read_log(&log_path).unwrap();
    (out.summary, contents, scenario)
}

fn number(v: &serde_json::Value, field: &str) -> f64 {
    v[field]
        .as_f64()
        .unwrap_or_else(|| panic!("{field} in {v}"))
}

/// What every log holds: the scenario's text and name, one message per log instant on the
/// always-present channels, Foxglove's frame schema, the summary.
fn common_checks(name: &str, summary: &Summary, log: &LogContents, scenario_path: &Path) {
    let text = std::fs::read_to_string(scenario_path).unwrap();
    assert_eq!(log.metadata["scenario"]["text"], text, "{name}");
    assert_eq!(log.metadata["smm"]["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(
        log.summary.as_ref(),
        Some(summary),
        "{name}: the stored summary"
    );
    assert_eq!(summary.outcome, "completed", "{name}");
    let samples = log.topic("/joints").len();
    assert!(samples >= 2, "{name}");
    for topic in ["/energy", "/manipulability", "/tf"] {
        assert_eq!(log.topic(topic).len(), samples, "{name}: {topic}");
    }
    assert_eq!(
        log.channel("/tf").unwrap().schema_name,
        "foxglove.FrameTransforms"
    );
    let times: Vec<u64> = log.topic("/joints").iter().map(|(t, _)| *t).collect();
    assert!(
        times.windows(2).all(|w| w[0] < w[1]),
        "{name}: times increase"
    );
    assert_eq!(
        *times.last().unwrap(),
        (summary.simulated_time * 1e9).round() as u64
    );
    // The frames form the kinematic tree: every parent is `world` or another frame of the
    // message, and every chain of parents ends at `world`.
    let (_, tf) = &log.topic("/tf")[0];
    let parents: std::collections::BTreeMap<&str, &str> = tf["transforms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| {
            (
                x["child_frame_id"].as_str().unwrap(),
                x["parent_frame_id"].as_str().unwrap(),
            )
        })
        .collect();
    for mut frame in parents.keys().copied() {
        for _ in 0..=parents.len() {
            if frame == "world" {
                break;
            }
            frame = parents[frame];
        }
        assert_eq!(frame, "world", "{name}: a chain of parents ends at world");
    }
    assert_eq!(
        parents.values().filter(|p| **p == "world").count(),
        1,
        "{name}: only the base hangs from world"
    );
    // One scene, at t = 0: an entity per body, drawn in the body's frame (by its visuals, or its
    // equivalent-inertia box).
    let scene = log.topic("/scene");
    assert_eq!(scene.len(), 1, "{name}");
    assert_eq!(
        log.channel("/scene").unwrap().schema_name,
        "foxglove.SceneUpdate"
    );
    let entities = scene[0].1["entities"].as_array().unwrap();
    let model = &log_model_names(log);
    assert_eq!(entities.len(), model.len(), "{name}");
    for (e, body) in entities.iter().zip(model) {
        assert_eq!(e["id"], body.as_str());
        assert_eq!(e["frame_id"], body.as_str());
        assert!(parents.contains_key(body.as_str()));
        let drawn: usize = ["cubes", "cylinders", "spheres", "models"]
            .iter()
            .map(|k| e[k].as_array().unwrap().len())
            .sum();
        assert!(drawn >= 1, "{name}: {body} is drawn");
    }
}

/// The body names of the log's model, from the `/tracking`-independent `/scene` ids' frames:
/// the `/tf` bodies come first, as many as the scene's entities.
fn log_model_names(log: &LogContents) -> Vec<String> {
    let (_, scene) = &log.topic("/scene")[0];
    let n = scene["entities"].as_array().unwrap().len();
    let (_, tf) = &log.topic("/tf")[0];
    tf["transforms"].as_array().unwrap()[..n]
        .iter()
        .map(|x| x["child_frame_id"].as_str().unwrap().to_owned())
        .collect()
}

/// The inertial pose of `frame` in a `/tf` message: its transforms composed up to `world`.
fn inertial_pose(tf: &serde_json::Value, frame: &str) -> dq::DualQuaternion {
    let transforms = tf["transforms"].as_array().unwrap();
    let mut pose = dq::DualQuaternion::IDENTITY;
    let mut at = frame.to_owned();
    while at != "world" {
        let x = transforms
            .iter()
            .find(|x| x["child_frame_id"] == at.as_str())
            .unwrap();
        let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
        let (t, r) = (&x["translation"], &x["rotation"]);
        let q = dq::DualQuaternion::from_rotation_translation_reference(
            dq::Quaternion::new(f(r, "w"), f(r, "x"), f(r, "y"), f(r, "z")),
            nalgebra::Vector3::new(f(t, "x"), f(t, "y"), f(t, "z")),
        );
        pose = q * pose;
        at = x["parent_frame_id"].as_str().unwrap().to_owned();
    }
    pose
}

#[test]
fn free_responses_conserve_energy_in_the_log() {
    for name in ["free_response_1", "free_response_2"] {
        let (summary, log, s) = run(name, 2.0);
        common_checks(name, &summary, &log, Path::new(&s.origin));
        let energies: Vec<f64> = log
            .topic("/energy")
            .iter()
            .map(|(_, v)| number(v, "kinetic_energy"))
            .collect();
        let e0 = energies[0];
        let drift = energies
            .iter()
            .map(|e| (e - e0).abs() / e0)
            .fold(0.0, f64::max);
        println!("{name}: E0 {e0:.9} J, drift over the log {drift:.1e}, {summary:?}");
        assert!(drift < 1e-11, "{name}: {drift:e}");
        assert!(summary.energy_drift.unwrap() < 1e-11);
        assert!(log.topic("/tracking").is_empty() && log.topic("/qp").is_empty());
    }
}

#[test]
fn tracking_scenarios_log_their_errors_and_barriers() {
    for name in [
        "tracking_pinv",
        "tracking_sda",
        "tracking_cbf",
        "tracking_cbf_thesis",
        "disturbed_cbf",
        "disturbed_pinv",
    ] {
        let (summary, log, s) = run(name, 2.0);
        common_checks(name, &summary, &log, Path::new(&s.origin));
        let samples = log.topic("/joints").len();
        assert_eq!(log.topic("/tracking").len(), samples, "{name}");
        let qp = matches!(
            &s.control.as_ref().unwrap().controller,
            Controller::Tracking(t) if matches!(t.tracker.allocation, AllocationSettings::Qp(_))
        );
        if qp {
            assert_eq!(log.topic("/qp").len(), samples, "{name}");
            for (_, b) in log.topic("/barriers") {
                let h = b["h"].as_array().unwrap();
                assert!(h.iter().all(|h| h.as_f64().unwrap() > 0.0), "{name}: {b}");
            }
            let min: Vec<_> = summary.barrier_min.iter().map(|(n, h)| (n, *h)).collect();
            println!(
                "{name}: min h {min:?}, final error {:?}",
                summary.position_error_final
            );
            assert!(summary.barrier_min.iter().all(|(_, h)| *h > 0.0));
        } else {
            assert!(log.topic("/qp").is_empty() && log.topic("/barriers").is_empty());
        }
        // The log's last position error is the summary's final one.
        let (_, last) = log.topic("/tracking").last().unwrap();
        assert_eq!(
            Some(number(last, "position_error_1")),
            summary.position_error_final,
            "{name}"
        );
    }
}

#[test]
fn relocation_logs_its_phase() {
    let (summary, log, s) = run("relocate_and_track_cbf", 2.0);
    common_checks(
        "relocate_and_track_cbf",
        &summary,
        &log,
        Path::new(&s.origin),
    );
    let phases: Vec<&str> = log
        .topic("/phase")
        .iter()
        .map(|(_, v)| v["phase"].as_str().unwrap())
        .collect();
    assert_eq!(phases.len(), log.topic("/joints").len());
    assert!(phases.iter().all(|p| *p == "Relocating"), "{phases:?}");
    // The cart moves along the rail while the arm holds.
    let rail = |i: usize| log.topic("/joints")[i].1["gamma"][0].as_f64().unwrap();
    let last = log.topic("/joints").len() - 1;
    println!("rail from {} to {} m in 2 s", rail(0), rail(last));
    assert!(rail(last) > rail(0) + 0.05);
}

#[test]
fn two_arm_spacecraft_tracks_two_hands() {
    let (summary, log, s) = run("two_arm_tracking", 2.0);
    common_checks("two_arm_tracking", &summary, &log, Path::new(&s.origin));
    let (_, first) = &log.topic("/tracking")[0];
    let names = (
        first["body_0"].as_str().unwrap(),
        first["body_1"].as_str().unwrap(),
    );
    println!("tracked {names:?}; {summary:?}");
    assert_ne!(names.0, names.1);
    let model = &s.model.model;
    for n in [names.0, names.1] {
        assert!(model.body_index(n).is_some(), "{n}");
    }
}

#[test]
fn a_urdf_panda_on_a_bus_moves_its_hand_with_the_qp() {
    let (summary, log, s) = run("panda_bus_tracking", 8.0);
    common_checks("panda_bus_tracking", &summary, &log, Path::new(&s.origin));
    println!("{summary:?}");
    assert_eq!(summary.outcome, "completed");
    // The QP tracks the 11 cm move to within 0.1 mm, and every barrier stays positive.
    assert!(summary.position_error_max.unwrap() < 1e-4);
    assert!(summary.position_error_final.unwrap() < 1e-5);
    assert_eq!(summary.barrier_min.len(), 3);
    assert!(summary.barrier_min.iter().all(|(_, h)| *h > 0.0));
    // The hand did move: its last logged position is the offset away from its first.
    let frames = log.topic("/tf");
    let hand = |i: usize| -> Vec<f64> {
        let r = inertial_pose(&frames[i].1, "panda_link7").translation_reference();
        vec![r.x, r.y, r.z]
    };
    let (first, last) = (hand(0), hand(frames.len() - 1));
    let moved: Vec<f64> = last.iter().zip(&first).map(|(a, b)| a - b).collect();
    println!("hand moved {moved:?}");
    for (m, want) in moved.iter().zip([0.1, 0.0, -0.05]) {
        assert!((m - want).abs() < 1e-4, "{moved:?}");
    }
}
