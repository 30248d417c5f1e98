//! The controllers' settings as data (`smm_control::settings`): every bundled scenario's
//! controller is built from its settings alone, after a round trip through TOML and JSON, and
//! the thesis's configuration written out in `scenarios/tracking_cbf_thesis.toml` is the
//! settings' `Default`.

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;
use smm::run::initial_state;
use smm::scenario::{Controller, Scenario, load_scenario, parse_scenario};
use smm_control::maneuver::RelocateAndTrack;
use smm_control::settings::{
    AllocationSettings, BarrierSettings, ConditionSettings, FunctionSettings, TrackerSettings,
};
use smm_control::{ControlError, JointStabilizer, PoseTracker};

/// Every scenario under `scenarios/`.
fn bundled() -> Vec<Scenario> {
    let mut paths: Vec<_> = std::fs::read_dir("scenarios")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert_eq!(paths.len(), 12, "the twelve bundled scenarios");
    paths.iter().map(|p| load_scenario(p).unwrap()).collect()
}

/// `value` through TOML (text → value → the same text) and JSON; returns what JSON gave back.
fn round_trip<T: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(value: &T) -> T {
    let text = toml::to_string(value).unwrap();
    let from_toml: T = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(&from_toml, value, "TOML round trip of\n{text}");
    assert_eq!(toml::to_string(&from_toml).unwrap(), text);
    let json = serde_json::to_string(value).unwrap();
    let from_json: T = serde_json::from_str(&json).unwrap();
    assert_eq!(&from_json, value, "JSON round trip of {json}");
    from_json
}

/// The tracker of `settings`, and the number of QP rows its settings ask for.
fn tracker(scenario: &Scenario, settings: &TrackerSettings) -> PoseTracker {
    let tracker = PoseTracker::from_settings(&scenario.model.model, settings)
        .unwrap_or_else(|e| panic!("{}: {e}", scenario.name));
    let barriers = match &settings.allocation {
        AllocationSettings::Qp(qp) => Some(qp.barriers.len()),
        AllocationSettings::Pseudoinverse | AllocationSettings::Sda { .. } => None,
    };
    assert_eq!(
        tracker.qp().map(|qp| qp.barriers().len()),
        barriers,
        "{}: the QP and its barriers come from the settings",
        scenario.name
    );
    tracker
}

#[test]
fn every_bundled_controller_builds_from_its_settings_after_a_round_trip() {
    let mut built = 0;
    for scenario in bundled() {
        let Some(control) = &scenario.control else {
            continue;
        };
        let model = &scenario.model.model;
        match &control.controller {
            Controller::Tracking(t) => {
                tracker(&scenario, &round_trip(&t.tracker));
            }
            Controller::RelocateAndTrack {
                tracking,
                hold,
                center,
                settings,
            } => {
                let tracker_settings = round_trip(&tracking.tracker);
                let rows = tracker(&scenario, &tracker_settings)
                    .qp()
                    .map(|qp| qp.barriers().len());
                let maneuver = RelocateAndTrack::from_settings(
                    model,
                    &initial_state(&scenario),
                    &tracker_settings,
                    hold.as_slice(),
                    *center,
                    round_trip(settings),
                )
                .unwrap();
                assert_eq!(maneuver.tracker().qp().map(|qp| qp.barriers().len()), rows);
            }
            Controller::JointStabilization(settings) => {
                JointStabilizer::from_settings(model, &round_trip(settings)).unwrap();
            }
        }
        built += 1;
    }
    assert_eq!(
        built, 10,
        "ten of the twelve bundled scenarios have a controller"
    );
}

#[test]
fn the_thesis_scenario_spells_out_the_default_settings() {
    let scenario = load_scenario(Path::new("scenarios/tracking_cbf_thesis.toml")).unwrap();
    let Some(Controller::Tracking(t)) = scenario.control.map(|c| c.controller) else {
        panic!("not tracking");
    };
    // Table 5.13's gains, Table 5.15's p_δ, elbow and wrist barriers, on the cart and the hand.
    assert_eq!(t.tracker, TrackerSettings::default());
}

#[test]
fn settings_are_checked_when_the_tracker_is_built() {
    let scenario = load_scenario(Path::new("scenarios/tracking_cbf.toml")).unwrap();
    let model = &scenario.model.model;
    let refused = |settings: &TrackerSettings| match PoseTracker::from_settings(model, settings) {
        Err(ControlError::Settings(message)) => message,
        other => panic!("accepted: {other:?}"),
    };
    // A barrier's refusal carries its position in the list.
    let refused_barrier =
        |settings: &TrackerSettings| match PoseTracker::from_settings(model, settings) {
            Err(ControlError::BarrierSettings { index, message }) => (index, message),
            other => panic!("not a barrier's refusal: {other:?}"),
        };
    let mut same_body = TrackerSettings::default();
    same_body.end_effector = same_body.base;
    assert!(refused(&same_body).contains("must be different bodies"));

    let mut bad_barrier = TrackerSettings::default();
    let AllocationSettings::Qp(qp) = &mut bad_barrier.allocation else {
        unreachable!()
    };
    qp.barriers.push(BarrierSettings {
        name: "reach".into(),
        function: FunctionSettings::Limits {
            index: 3,
            min: 1.0,
            max: 0.0,
        },
        condition: ConditionSettings::Exponential {
            h_min: 0.0,
            k1: 2.0,
            k0: 1.0,
        },
    });
    let (index, message) = refused_barrier(&bad_barrier);
    assert_eq!(index, 2, "{message}");
    assert!(message.starts_with("barrier `reach`: "), "{message}");

    let mut bad_bounds = TrackerSettings::default();
    let AllocationSettings::Qp(qp) = &mut bad_bounds.allocation else {
        unreachable!()
    };
    qp.torque_bounds = Some(vec![1.0; 3]);
    assert!(refused(&bad_bounds).contains("3 torque bounds for 7 inputs"));

    let mut twice = TrackerSettings::default();
    let AllocationSettings::Qp(qp) = &mut twice.allocation else {
        unreachable!()
    };
    qp.barriers[1].name = qp.barriers[0].name.clone();
    assert_eq!(
        refused_barrier(&twice),
        (1, "barrier `elbow`: the name is used twice".to_string())
    );

    let mut beyond = TrackerSettings::default();
    let AllocationSettings::Qp(qp) = &mut beyond.allocation else {
        unreachable!()
    };
    qp.barriers[0].function = FunctionSettings::Elbow { index: 7 };
    let (index, message) = refused_barrier(&beyond);
    assert_eq!(index, 0, "{message}");
    assert!(
        message.contains("reads Γ[7] but Γ has 7 coordinates"),
        "{message}"
    );

    // E (3.104) is 12 × m: the pseudoinverse needs m ≤ 12.
    let mut wide = TrackerSettings {
        allocation: AllocationSettings::Pseudoinverse,
        ..TrackerSettings::default()
    };
    wide.actuators
        .extend((0..6).map(smm_control::Actuator::Base));
    assert!(refused(&wide).contains("13 actuated inputs"));
}

/// A scenario's `[control.tracker]` is `TrackerSettings` in its own serde form, names allowed
/// for indices: each bundled tracker's settings, written back in place of its table (indices
/// for names, every default spelled out), read to the same settings.
#[test]
fn a_scenario_s_tracker_table_is_the_settings_serde_form() {
    let mut compared = 0;
    for scenario in bundled() {
        let Some(tracking) = scenario
            .control
            .as_ref()
            .and_then(|c| c.controller.tracking())
        else {
            continue;
        };
        let mut file: toml::Table = toml::from_str(&scenario.source).unwrap();
        let toml::Value::Table(control) = &mut file["control"] else {
            panic!("{}: no [control] table", scenario.name);
        };
        control.insert(
            "tracker".into(),
            toml::Value::try_from(&tracking.tracker).unwrap(),
        );
        let text = toml::to_string(&file).unwrap();
        let again = parse_scenario(&text, &scenario.origin, &scenario.dir)
            .unwrap_or_else(|e| panic!("{e}\n{text}"));
        let again = again.control.unwrap();
        assert_eq!(
            again.controller.tracking().unwrap().tracker,
            tracking.tracker,
            "{}",
            scenario.name
        );
        compared += 1;
    }
    assert_eq!(
        compared, 10,
        "ten bundled scenarios run a tracker (relocate_and_track in its last phase)"
    );
}

#[test]
fn unknown_keys_are_refused() {
    let text = toml::to_string(&TrackerSettings::default()).unwrap();
    let typo = text.replacen("p_delta", "p_dleta", 1);
    assert!(toml::from_str::<TrackerSettings>(&typo).is_err());
}
