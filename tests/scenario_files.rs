//! The scenario format (`docs/scenarios.md`): every bundled scenario parses and validates
//! against its model, the defaults are the thesis's tables, and every bad input is refused with
//! a message that starts with the `file:line:column` of the offending value (computed here from
//! the test's own text) and says what was expected.

use std::path::{Path, PathBuf};

use smm::scenario::{
    Controller, Integrator, ReferenceSpec, Scenario, load_scenario, parse_scenario,
};
use smm_control::Actuator;
use smm_control::settings::{
    AllocationSettings, ConditionSettings, FunctionSettings, QpSettings, StabilizerSettings,
};

/// A valid tracking scenario on the thesis model, the base of the bad-input cases.
const GOOD: &str = r#"name = "test"
model = "../models/ur10e_rail.toml"
duration = 2.0

[initial]
gamma_dot_deg = [0, 10, 0, 0, 0, 0, 0]

[integrator]
method = "rk4"
step = 1e-3

[control]
rate = 1000
controller = "tracking"

[control.end_effector_reference]
type = "circle"
center = [0.5, 1.0, -0.08]

[control.tracker]
base = "cart"
end_effector = "wrist_3"
actuators = [{ joint = "rail" }, { joint = "shoulder_pan" }, { joint = "shoulder_lift" }, { joint = "elbow" }, { joint = "wrist_1" }, { joint = "wrist_2" }, { joint = "wrist_3" }]
base_gains = { k = 1.0, p = 1.0, k_tilde = [1, 1, 1, 1, 1, 1] }

[control.tracker.allocation]
method = "qp"
p_delta = 1e-5

[[control.tracker.allocation.barriers]]
name = "elbow"
function = { type = "elbow", index = "elbow" }
condition = { type = "reciprocal", alpha = 1.0, b = 1.0, gamma = 1.0 }

[[control.tracker.allocation.barriers]]
name = "w_T"
function = { type = "task_manipulability", bodies = ["cart", "wrist_3"] }
condition = { type = "exponential", h_min = 5e-3, k1 = 4.0, k0 = 4.0 }

[[disturbance]]
type = "sinusoid"
body = "cart"
axis = [1, 0, 0]
amplitude = 0.25
omega = 10.0

[log]
rate = 100
channels = ["joints", "tracking"]
"#;

fn parse(text: &str) -> Result<Scenario, smm::scenario::ScenarioError> {
    parse_scenario(text, "test.toml", Path::new("scenarios"))
}

/// `text` with the first `from` replaced by `to` (which must occur).
fn with(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the test text has no `{from}`");
    text.replacen(from, to, 1)
}

/// `origin:line:column` of the first `needle` in `text` (1-based, columns in characters).
fn position(origin: &str, text: &str, needle: &str) -> String {
    let offset = text
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` is not in the text"));
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before[before.rfind('\n').map_or(0, |i| i + 1)..]
        .chars()
        .count()
        + 1;
    format!("{origin}:{line}:{column}")
}

/// Parses `text`, expects an error at the first `at` (the value or key it points to) whose
/// message contains each of `says`.
fn refused(text: &str, at: &str, says: &[&str]) -> String {
    let message = match parse(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    };
    let expected = format!("{}: ", position("test.toml", text, at));
    assert!(
        message.starts_with(&expected),
        "`{message}` does not start with `{expected}`"
    );
    for s in says {
        assert!(message.contains(s), "`{message}` does not say `{s}`");
    }
    message
}

#[test]
fn good_text_parses() {
    let s = parse(GOOD).unwrap();
    assert_eq!(s.name, "test");
    assert_eq!(s.source, GOOD);
    assert_eq!(s.origin, "test.toml");
    assert_eq!(s.model.name, "ur10e_rail");
    assert_eq!(s.duration, 2.0);
    // Γ(0) defaults to the model's reference configuration (Table 5.5).
    assert_eq!(Some(&s.initial.gamma), s.model.reference_gamma.as_ref());
    assert!((s.initial.gamma_dot[1] - 10f64.to_radians()).abs() < 1e-15);
    assert_eq!(s.initial.base_pose, dq::DualQuaternion::IDENTITY);
    assert_eq!(s.integrator, Integrator::Rk4 { step: 1e-3 });
    assert_eq!(s.disturbances.len(), 1);
    assert_eq!(s.disturbances[0].body(), 1);
    assert_eq!(s.log.channels, ["joints", "tracking"]);
    let control = s.control.unwrap();
    assert_eq!(control.rate, 1000.0);
    let Controller::Tracking(t) = control.controller else {
        panic!("not tracking");
    };
    let tracker = &t.tracker;
    assert_eq!((tracker.base, tracker.end_effector), (1, 7));
    assert_eq!(
        tracker.actuators,
        (0..7).map(Actuator::Joint).collect::<Vec<_>>()
    );
    // Table 5.13.
    let (base_gains, end_effector_gains) = (&tracker.base_gains, &tracker.end_effector_gains);
    assert_eq!((base_gains.k, base_gains.p), (1.0, 1.0));
    assert_eq!((end_effector_gains.k, end_effector_gains.p), (3.0, 3.0));
    assert_eq!(t.base_reference, ReferenceSpec::Hold);
    let AllocationSettings::Qp(QpSettings {
        p_delta,
        reuse_active_set,
        barriers,
        ..
    }) = &tracker.allocation
    else {
        panic!("not the QP");
    };
    assert_eq!(*p_delta, 1e-5);
    assert!(
        *reuse_active_set,
        "the reuse of the QP's active set is on by default"
    );
    // Joints by name.
    assert_eq!(barriers[0].function, FunctionSettings::Elbow { index: 3 });
    assert_eq!(
        barriers[0].condition,
        ConditionSettings::Reciprocal {
            alpha: 1.0,
            b: 1.0,
            gamma: 1.0
        }
    );
    assert_eq!(
        barriers[1].function,
        FunctionSettings::TaskManipulability { bodies: vec![1, 7] }
    );
    assert_eq!(
        barriers[1].condition,
        ConditionSettings::Exponential {
            h_min: 5e-3,
            k1: 4.0,
            k0: 4.0
        }
    );
}

#[test]
fn defaults_are_the_thesis_tables() {
    let text = r#"name = "minimal"
model = "../models/ur10e_rail.toml"
duration = 1.0

[control]
controller = "tracking"

[control.tracker]
base = "cart"
end_effector = "wrist_3"
allocation = { method = "sda", alpha0 = 1e-3, k_sigma = 10.0 }

[control.end_effector_reference]
type = "circle"
"#;
    let s = parse(text).unwrap();
    assert_eq!(s.integrator, Integrator::Rk4 { step: 1e-3 });
    assert_eq!(s.log.rate, 100.0);
    assert_eq!(s.log.channels, smm::scenario::CHANNELS);
    assert!(s.initial.gamma_dot.iter().all(|&x| x == 0.0));
    assert!(s.disturbances.is_empty());
    let control = s.control.unwrap();
    assert_eq!(control.rate, 1000.0);
    let Controller::Tracking(t) = control.controller else {
        panic!("not tracking");
    };
    // Every joint, Table 5.13's gains.
    assert_eq!(
        t.tracker.actuators,
        (0..7).map(Actuator::Joint).collect::<Vec<_>>()
    );
    let thesis = smm_control::settings::TrackerSettings::default();
    assert_eq!(t.tracker.base_gains, thesis.base_gains);
    assert_eq!(t.tracker.end_effector_gains, thesis.end_effector_gains);
    // Table 5.12: centre, radius 0.2 m, rate 0.2 rad/s, the inertial XY plane.
    assert_eq!(
        t.end_effector_reference,
        ReferenceSpec::Circle {
            center: nalgebra::Vector3::new(0.5, 1.0, -0.08),
            radius: 0.2,
            rate: 0.2,
            plane: dq::Quaternion::IDENTITY,
            attitude: dq::Quaternion::IDENTITY,
        }
    );
}

#[test]
fn a_circle_takes_its_radius_rate_and_plane() {
    let text = with(
        GOOD,
        "center = [0.5, 1.0, -0.08]",
        "center = [0.5, 1.0, -0.08]\nradius = 0.1\nrate = -0.5\nnormal = [0, 0, -3]",
    );
    let Some(Controller::Tracking(t)) = parse(&text).unwrap().control.map(|c| c.controller) else {
        panic!("not tracking");
    };
    let ReferenceSpec::Circle {
        radius,
        rate,
        plane,
        ..
    } = t.end_effector_reference
    else {
        panic!("not a circle");
    };
    assert_eq!((radius, rate), (0.1, -0.5));
    // The plane's Z axis is the normal, whatever its length.
    let z = plane.to_reference(dq::Quaternion::pure(nalgebra::Vector3::z()));
    assert!((z.vector() - nalgebra::Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
    refused(
        &with(&text, "normal = [0, 0, -3]", "normal = [0, 0, 0]"),
        "[0, 0, 0]",
        &["`normal` must be a non-zero vector"],
    );
    refused(
        &with(&text, "radius = 0.1", "radius = -0.1"),
        "-0.1",
        &["`radius`"],
    );
    // Its constant attitude (5.8), by quaternion or roll-pitch-yaw; no position.
    let turned = with(&text, "radius = 0.1", "radius = 0.1\nrpy_deg = [0, 0, 90]");
    let Some(Controller::Tracking(t)) = parse(&turned).unwrap().control.map(|c| c.controller)
    else {
        panic!("not tracking");
    };
    let ReferenceSpec::Circle { attitude, .. } = t.end_effector_reference else {
        panic!("not a circle");
    };
    let x = attitude.to_reference(dq::Quaternion::pure(nalgebra::Vector3::x()));
    assert!(
        (x.vector() - nalgebra::Vector3::y()).norm() < 1e-15,
        "{x:?}"
    );
    refused(
        &with(
            &text,
            "radius = 0.1",
            "radius = 0.1\nattitude = [2, 0, 0, 0]",
        ),
        "[2, 0, 0, 0]",
        &["attitude"],
    );
    refused(
        &with(&text, "radius = 0.1", "radius = 0.1\noffset = [0, 0, 0.1]"),
        "[0, 0, 0.1]",
        &["`offset`", "circle"],
    );
}

#[test]
fn degrees_apply_to_angles_only() {
    let text = with(
        GOOD,
        "[initial]\n",
        "[initial]\ngamma_deg = [0.25, 90, 0, 0, 0, 0, 0]\n",
    );
    let s = parse(&text).unwrap();
    assert_eq!(s.initial.gamma[0], 0.25); // the rail, metres
    assert!((s.initial.gamma[1] - core::f64::consts::FRAC_PI_2).abs() < 1e-15);
}

#[test]
fn reference_poses_default_to_the_body_at_t0() {
    let text = with(
        GOOD,
        "type = \"circle\"\ncenter = [0.5, 1.0, -0.08]",
        "type = \"point_to_point\"\noffset = [0.1, 0, 0]\nstart = 1.0\nduration = 3.0",
    );
    let s = parse(&text).unwrap();
    let Some(Controller::Tracking(t)) = s.control.map(|c| c.controller) else {
        panic!("not tracking");
    };
    let ReferenceSpec::PointToPoint {
        pose,
        start,
        duration,
    } = t.end_effector_reference
    else {
        panic!("not point to point");
    };
    assert_eq!((start, duration), (1.0, 3.0));
    // The hand's pose at Γ(0), moved 0.1 m along X, attitude kept.
    let model = &s.model.model;
    let mut state = smm_dynamics::State::new(model);
    state
        .gamma_mut()
        .copy_from_slice(s.initial.gamma.as_slice());
    let mut ws = smm_dynamics::Workspace::new(model);
    smm_dynamics::forward_kinematics(model, &mut ws, &state);
    let hand = ws.body_pose(7);
    let moved = pose.translation_reference() - hand.translation_reference();
    assert!((moved - nalgebra::Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-12);
    assert!((pose.rotation().dot(&hand.rotation()).abs() - 1.0).abs() < 1e-12);
}

/// Which model and controller each bundled scenario names.
fn expected(file: &str) -> (&'static str, &'static str) {
    match file {
        "free_response_1.toml" | "free_response_2.toml" => ("ur10e_rail", "none"),
        "tracking_pinv.toml"
        | "tracking_sda.toml"
        | "tracking_cbf.toml"
        | "tracking_cbf_thesis.toml"
        | "disturbed_cbf.toml"
        | "disturbed_pinv.toml" => ("ur10e_rail", "tracking"),
        "relocate_and_track_cbf.toml" => ("ur10e_rail", "relocate_and_track"),
        "two_arm_tracking.toml" => ("two_arm_spacecraft", "tracking"),
        "panda_bus_tracking.toml" => ("panda_on_bus", "tracking"),
        "panda_braked_bus_tracking.toml" => ("panda_braked_on_bus", "tracking"),
        other => panic!("scenarios/{other} is not listed in this test"),
    }
}

#[test]
fn every_bundled_scenario_validates() {
    let mut files: Vec<PathBuf> = std::fs::read_dir("scenarios")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 12, "{files:?}");
    for path in &files {
        let s = load_scenario(path).unwrap_or_else(|e| panic!("{e}"));
        let file = path.file_name().unwrap().to_str().unwrap();
        let (model, controller) = expected(file);
        assert_eq!(s.model.name, model, "{file}");
        assert_eq!(s.name, file.trim_end_matches(".toml"), "{file}");
        assert!(!s.description.is_empty(), "{file}");
        let kind = match &s.control {
            None => "none",
            Some(c) => match c.controller {
                Controller::Tracking(_) => "tracking",
                Controller::JointStabilization { .. } => "joint_stabilization",
                Controller::RelocateAndTrack { .. } => "relocate_and_track",
            },
        };
        assert_eq!(kind, controller, "{file}");
    }
}

#[test]
fn bundled_scenarios_are_the_thesis_experiments() {
    let load = |f: &str| load_scenario(&Path::new("scenarios").join(f)).unwrap();
    for (file, rates) in [
        ("free_response_1.toml", smm::free_response::TABLE_5_10),
        ("free_response_2.toml", smm::free_response::TABLE_5_11),
    ] {
        let s = load(file);
        assert_eq!(s.initial.gamma_dot.as_slice(), rates, "{file}");
        assert_eq!(
            s.integrator,
            Integrator::DormandPrince {
                rtol: 1e-12,
                atol: 1e-20
            }
        );
        assert_eq!((s.duration, s.log.rate), (20.0, 100.0));
    }
    let tracking = |file: &str| match load(file).control.map(|c| c.controller) {
        Some(Controller::Tracking(t)) => t,
        _ => panic!("{file} is not tracking"),
    };
    let barriers = |t: &smm::scenario::Tracking| match &t.tracker.allocation {
        AllocationSettings::Qp(qp) => qp.barriers.iter().map(|b| b.name.clone()).collect(),
        _ => Vec::new(),
    };
    assert_eq!(
        barriers(&tracking("tracking_cbf.toml")),
        ["elbow", "wrist", "w_T"]
    );
    assert_eq!(
        barriers(&tracking("tracking_cbf_thesis.toml")),
        ["elbow", "wrist"]
    );
    assert_eq!(
        barriers(&tracking("disturbed_cbf.toml")),
        ["elbow", "wrist", "w_T"]
    );
    assert!(
        load("tracking_cbf_thesis.toml")
            .description
            .contains("4.9 s")
    );
    let disturbed = load("disturbed_pinv.toml");
    let thesis = smm_control::Disturbance::thesis(&disturbed.model.model).unwrap();
    assert_eq!(disturbed.disturbances, [thesis]);
    let Some(Controller::RelocateAndTrack {
        center,
        settings,
        hold,
        ..
    }) = load("relocate_and_track_cbf.toml")
        .control
        .map(|c| c.controller)
    else {
        panic!("not relocate and track");
    };
    assert_eq!(center, nalgebra::Vector3::new(2.0, 1.0, -0.08));
    assert_eq!(settings, smm_control::ManeuverSettings::thesis());
    assert_eq!(hold.len(), 7);
}

// ---------------------------------------------------------------------------------------------
// Bad input.

#[test]
fn unknown_keys_are_refused() {
    refused(
        &with(GOOD, "duration = 2.0", "duration = 2.0\ndurration = 3.0"),
        "durration",
        &["unknown field `durration`", "expected one of"],
    );
    refused(
        &with(GOOD, "rate = 1000", "rate = 1000\ngain = 3"),
        "gain = 3",
        &["[control]", "unknown field `gain`"],
    );
    refused(
        &with(
            GOOD,
            "end_effector = \"wrist_3\"",
            "end_effector = \"wrist_3\"\ngain = 3",
        ),
        "gain = 3",
        &["`control.tracker.gain`", "unknown field `gain`"],
    );
    refused(
        &with(GOOD, "p_delta = 1e-5", "p_delta = 1e-5\ngain = 3"),
        "gain = 3",
        &["`control.tracker.allocation.gain`", "unknown field `gain`"],
    );
    refused(
        &with(GOOD, "k0 = 4.0 }", "k0 = 4.0, lamda = 2.0 }"),
        "lamda",
        &[
            "`control.tracker.allocation.barriers[1].condition.lamda`",
            "unknown field `lamda`",
        ],
    );
}

#[test]
fn wrong_types_are_refused() {
    refused(
        &with(GOOD, "duration = 2.0", "duration = \"long\""),
        "\"long\"",
        &["invalid type: string \"long\"", "expected a number"],
    );
    refused(
        &with(GOOD, "center = [0.5, 1.0, -0.08]", "center = [0.5, 1.0]"),
        "[0.5, 1.0]",
        &["invalid length 2", "expected an array of length 3"],
    );
    refused(
        &with(GOOD, "actuators = [", "actuators = 7 #"),
        "actuators = 7",
        &[
            "`control.tracker.actuators`",
            "expected an array of actuators",
        ],
    );
    // An actuator is a table of one key, its value a name, "all" or an index in range.
    refused(
        &with(
            GOOD,
            "{ joint = \"rail\" }",
            "{ joint = \"rail\", base = \"fx\" }",
        ),
        "{ joint = \"rail\", base",
        &["`control.tracker.actuators[0]`", "expected `{ joint = name"],
    );
    refused(
        &with(GOOD, "{ joint = \"rail\" }", "{ joint = -1 }"),
        "joint = -1",
        &[
            "`control.tracker.actuators[0].joint`",
            "(0 ≤ k < 7), got -1",
        ],
    );
    refused(
        &with(GOOD, "{ joint = \"rail\" }", "{ base = 6 }"),
        "base = 6",
        &["`control.tracker.actuators[0].base`", "(0 ≤ k < 6), got 6"],
    );
    refused(
        &with(GOOD, "alpha = 1.0", "alpha = \"one\""),
        "condition = { type = \"reciprocal\", alpha = \"one\"",
        &[
            "`control.tracker.allocation.barriers[0].condition`",
            "invalid type: string \"one\", expected f64",
        ],
    );
}

/// A date-time, an inline table or a number that overflows where a number is expected: the
/// message says what the file has (the TOML reader hands a date-time over as a table).
#[test]
fn unreadable_numbers_say_what_they_are() {
    for (value, says) in [
        (
            "1979-05-27T07:32:00Z",
            "invalid type: a date-time `1979-05-27T07:32:00Z`",
        ),
        ("{ seconds = 2 }", "invalid type: a table"),
        ("1e400", "overflows a 64-bit float"),
        ("12345678901234567890123", "beyond the 64-bit range"),
    ] {
        refused(
            &with(GOOD, "duration = 2.0", &format!("duration = {value}")),
            value,
            &[says],
        );
    }
}

/// serde reads a struct from an array of its fields: `[[control]]` used to give `invalid type:
/// map, expected f64` and `log = [100]` was read as `rate = 100`. A table written as an array
/// is refused where the array starts.
#[test]
fn tables_written_as_arrays_are_refused() {
    refused(
        &with(GOOD, "[control]\n", "[[control]]\n"),
        "[[control]]",
        &["invalid type: an array, expected a table"],
    );
    let log = "[log]\nrate = 100\nchannels = [\"joints\", \"tracking\"]\n";
    let log_array = with(GOOD, log, "");
    refused(
        &with(
            &log_array,
            "duration = 2.0\n",
            "duration = 2.0\nlog = [100.0]\n",
        ),
        "[100.0]",
        &["invalid type: an array, expected a table"],
    );
    refused(
        &with(GOOD, "[integrator]\n", "[[integrator]]\n"),
        "[[integrator]]",
        &["invalid type: an array, expected a table"],
    );
    refused(
        &with(
            GOOD,
            "[control.end_effector_reference]",
            "[[control.end_effector_reference]]",
        ),
        "[[control.end_effector_reference]]",
        &["invalid type: an array, expected a table"],
    );
}

#[test]
fn unknown_enum_values_are_refused() {
    refused(
        &with(GOOD, "method = \"qp\"", "method = \"lsq\""),
        "method = \"lsq\"",
        &["unknown variant `lsq`", "`pseudoinverse`, `sda`, `qp`"],
    );
    refused(
        &with(GOOD, "method = \"rk4\"", "method = \"euler\""),
        "\"euler\"",
        &["unknown variant `euler`", "expected `rk4` or `dopri`"],
    );
    refused(
        &with(GOOD, "controller = \"tracking\"", "controller = \"pid\""),
        "\"pid\"",
        &["unknown variant `pid`", "`relocate_and_track`"],
    );
    refused(
        &with(GOOD, "type = \"elbow\"", "type = \"shoulder\""),
        "type = \"shoulder\"",
        &["unknown variant `shoulder`", "`task_manipulability`"],
    );
    refused(
        &with(GOOD, "type = \"circle\"", "type = \"spiral\""),
        "\"spiral\"",
        &["unknown variant `spiral`", "`point_to_point`"],
    );
    refused(
        &with(GOOD, "type = \"sinusoid\"", "type = \"impulse\""),
        "\"impulse\"",
        &["unknown variant `impulse`", "`constant`"],
    );
}

#[test]
fn unknown_channel_groups_are_refused() {
    refused(
        &with(GOOD, "\"joints\", \"tracking\"", "\"joints\", \"torques\""),
        "\"torques\"",
        &["unknown channel group `torques`", "`frames`"],
    );
}

/// docs/mcap.md: an empty `channels` selection logs every channel group, as no `channels` does.
#[test]
fn an_empty_channel_list_logs_them_all() {
    let s = parse(&with(
        GOOD,
        "channels = [\"joints\", \"tracking\"]",
        "channels = []",
    ))
    .unwrap();
    assert_eq!(s.log.channels, smm::scenario::CHANNELS);
}

#[test]
fn unknown_bodies_and_joints_are_refused() {
    refused(
        &with(
            GOOD,
            "end_effector = \"wrist_3\"",
            "end_effector = \"hand\"",
        ),
        "end_effector = \"hand\"",
        &[
            "`control.tracker.end_effector`",
            "no body `hand`",
            "`wrist_3`",
        ],
    );
    refused(
        &with(GOOD, "{ joint = \"elbow\" }", "{ joint = \"elbw\" }"),
        "joint = \"elbw\"",
        &[
            "`control.tracker.actuators[3].joint`",
            "no joint `elbw`",
            "`elbow`",
        ],
    );
    refused(
        &with(GOOD, "index = \"elbow\"", "index = \"knee\""),
        "index = \"knee\"",
        &["no joint `knee`"],
    );
    refused(
        &with(
            GOOD,
            "bodies = [\"cart\", \"wrist_3\"]",
            "bodies = [\"cart\", \"hand\"]",
        ),
        "\"hand\"",
        &["no body `hand`"],
    );
    refused(
        &with(GOOD, "body = \"cart\"", "body = \"rail\""),
        "\"rail\"\naxis",
        &["no body `rail`", "`cart`"],
    );
    refused(
        &with(GOOD, "index = \"elbow\"", "index = 7"),
        "[[control.tracker.allocation.barriers]]",
        &[
            "`control.tracker.allocation.barriers[0]`",
            "barrier `elbow`",
            "reads Γ[7] but Γ has 7 coordinates",
        ],
    );
}

#[test]
fn lengths_must_match_the_model() {
    refused(
        &with(GOOD, "[0, 10, 0, 0, 0, 0, 0]", "[0, 10, 0]"),
        "[0, 10, 0]",
        &["`gamma_dot_deg` has 3 value(s)", "D = 7"],
    );
    refused(
        &with(
            GOOD,
            "p_delta = 1e-5",
            "p_delta = 1e-5\ntorque_bounds = [100, 100]",
        ),
        "[control.tracker]",
        &["`control.tracker`", "2 torque bounds for 7 inputs"],
    );
}

#[test]
fn non_positive_durations_steps_and_rates_are_refused() {
    refused(
        &with(GOOD, "duration = 2.0", "duration = -2.0"),
        "-2.0",
        &["`duration` must be positive"],
    );
    refused(
        &with(GOOD, "duration = 2.0", "duration = 0"),
        "0\n",
        &["`duration` must be positive"],
    );
    refused(
        &with(GOOD, "step = 1e-3", "step = 0.0"),
        "0.0",
        &["`step` must be positive"],
    );
    refused(
        &with(GOOD, "rate = 1000", "rate = -1000"),
        "-1000",
        &["`rate` must be positive"],
    );
    refused(
        &with(GOOD, "rate = 100\n", "rate = 0\n"),
        "0\nchannels",
        &["`rate` must be positive"],
    );
}

#[test]
fn non_finite_numbers_are_refused_anywhere() {
    refused(
        &with(GOOD, "[0.5, 1.0, -0.08]", "[0.5, nan, -0.08]"),
        "nan",
        &["control.end_effector_reference.center[1]", "finite"],
    );
    refused(
        &with(GOOD, "duration = 2.0", "duration = inf"),
        "inf",
        &["`duration` = inf", "finite"],
    );
    refused(
        &with(GOOD, "omega = 10.0", "omega = -inf"),
        "-inf",
        &["disturbance[0].omega", "finite"],
    );
}

#[test]
fn the_control_period_must_be_a_multiple_of_the_step() {
    refused(
        &with(GOOD, "step = 1e-3", "step = 3e-4"),
        "1000",
        &["control period", "not a multiple of the RK4 step"],
    );
    // Dormand–Prince has no step to divide.
    let text = with(
        GOOD,
        "method = \"rk4\"\nstep = 1e-3",
        "method = \"dopri\"\nrtol = 1e-10\natol = 1e-14",
    );
    let s = parse(&text.replace("rate = 1000", "rate = 333")).unwrap();
    assert_eq!(
        s.integrator,
        Integrator::DormandPrince {
            rtol: 1e-10,
            atol: 1e-14
        }
    );
    refused(
        &with(&text, "rtol = 1e-10", "rtol = 1e-10\nstep = 1e-3"),
        "1e-3",
        &["`step` does not apply to method `dopri`"],
    );
}

#[test]
fn barrier_names_must_be_unique() {
    // The second barrier is renamed "elbow": the error points at that barrier.
    refused(
        &with(GOOD, "name = \"w_T\"", "name = \"elbow\""),
        "[[control.tracker.allocation.barriers]]\nname = \"elbow\"\nfunction = { type = \"task",
        &[
            "`control.tracker.allocation.barriers[1]`",
            "barrier `elbow`: the name is used twice",
        ],
    );
}

#[test]
fn allocator_parameters_of_another_allocator_are_refused() {
    refused(
        &with(GOOD, "p_delta = 1e-5", "p_delta = 1e-5\nalpha0 = 1e-3"),
        "alpha0",
        &[
            "`control.tracker.allocation.alpha0`",
            "unknown field `alpha0`",
        ],
    );
    let pinv = with(GOOD, "method = \"qp\"", "method = \"pseudoinverse\"");
    refused(
        &pinv,
        "[[control.tracker.allocation.barriers]]",
        &[
            "`control.tracker.allocation.barriers`",
            "the pseudoinverse takes no settings",
        ],
    );
    refused(
        &with(
            GOOD,
            "p_delta = 1e-5",
            "p_delta = 1e-5\nreuse_active_set = 1",
        ),
        "reuse_active_set",
        &[
            "`control.tracker.allocation.reuse_active_set`",
            "invalid type: integer `1`, expected a boolean",
        ],
    );
    let sda = with(
        &GOOD.replace("p_delta = 1e-5", "alpha0 = 1e-3\nk_sigma = 10"),
        "method = \"qp\"",
        "method = \"sda\"",
    );
    refused(
        &sda,
        "[[control.tracker.allocation.barriers]]",
        &[
            "`control.tracker.allocation.barriers`",
            "unknown field `barriers`",
        ],
    );
}

#[test]
fn keys_of_another_choice_are_refused() {
    refused(
        &with(
            GOOD,
            "[control.end_effector_reference]",
            "[control.maneuver]\ndelta = 1.0\n\n[control.end_effector_reference]",
        ),
        "[control.maneuver]",
        &["`maneuver` does not apply to controller `tracking`"],
    );
    refused(
        &with(GOOD, "gamma = 1.0 }", "gamma = 1.0, h_min = 0.1 }"),
        "h_min",
        &["unknown field `h_min`", "`alpha`, `b`, `gamma`"],
    );
    refused(
        &with(
            GOOD,
            "[initial]\n",
            "[initial]\ngamma = [0, 0, 0, 0, 0, 0, 0]\ngamma_deg = [0, 0, 0, 0, 0, 0, 0]\n",
        ),
        "[0, 0, 0, 0, 0, 0, 0]\ngamma_dot",
        &["give `gamma` or `gamma_deg`, not both"],
    );
}

#[test]
fn a_missing_model_says_which_path_was_tried() {
    let message = refused(
        &with(GOOD, "../models/ur10e_rail.toml", "../models/nope.toml"),
        "\"../models/nope.toml\"",
        &["model `../models/nope.toml`", "cannot read"],
    );
    let tried = Path::new("scenarios").join("../models/nope.toml");
    assert!(message.contains(&tried.display().to_string()), "{message}");
}

/// A fresh directory under the system's temporary directory.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smm_scenario_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn load_scenario_names_the_missing_file() {
    let path = temp_dir("missing").join("no_such_scenario.toml");
    let message = load_scenario(&path).unwrap_err().to_string();
    assert!(
        message.starts_with(&format!("{}: ", path.display())),
        "{message}"
    );
    assert!(
        message.contains("cannot read the scenario file"),
        "{message}"
    );
}

#[test]
fn load_scenario_names_the_missing_model() {
    let dir = temp_dir("no_model");
    let path = dir.join("s.toml");
    let text = "name = \"s\"\nmodel = \"models/absent.toml\"\nduration = 1.0\n";
    std::fs::write(&path, text).unwrap();
    let message = load_scenario(&path).unwrap_err().to_string();
    let origin = path.display().to_string();
    assert!(
        message.starts_with(&format!(
            "{}: ",
            position(&origin, text, "\"models/absent.toml\"")
        )),
        "{message}"
    );
    let tried = dir.join("models/absent.toml");
    assert!(message.contains(&tried.display().to_string()), "{message}");
}

#[test]
fn model_errors_pass_through_with_their_own_location() {
    let dir = temp_dir("bad_model");
    let model = "name = \"m\"\n\n[[body]]\nname = \"b\"\nmass = -1.0\ninertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n";
    std::fs::write(dir.join("m.toml"), model).unwrap();
    let path = dir.join("s.toml");
    let text = "name = \"s\"\nmodel = \"m.toml\"\nduration = 1.0\n";
    std::fs::write(&path, text).unwrap();
    let message = load_scenario(&path).unwrap_err().to_string();
    let model_origin = dir.join("m.toml").display().to_string();
    assert!(
        message.starts_with(&format!("{}: ", position(&model_origin, model, "-1.0"))),
        "{message}"
    );
    assert!(message.contains("mass"), "{message}");
    let scenario_at = position(&path.display().to_string(), text, "\"m.toml\"");
    assert!(message.contains(&scenario_at), "{message}");
}

#[test]
fn syntax_errors_are_located() {
    refused(
        &with(GOOD, "duration = 2.0", "duration = = 2.0"),
        "= 2.0",
        &[],
    );
}

#[test]
fn joint_stabilization_and_its_keys() {
    let text = r#"name = "hold"
model = "../models/ur10e_rail.toml"
duration = 1.0

[control]
controller = "joint_stabilization"

[control.stabilizer]
actuated = ["elbow", 5]
target = [1.5707963267948966, 0.7853981633974483]
kp = 2.0
"#;
    let s = parse(text).unwrap();
    let Some(Controller::JointStabilization(StabilizerSettings {
        actuated,
        target,
        kp,
        kv,
        ks,
    })) = s.control.map(|c| c.controller)
    else {
        panic!("not joint stabilization");
    };
    // Joints by name or coordinate; Table 5.17's gains where none is given.
    assert_eq!(actuated, [3, 5]);
    assert_eq!(target[0], core::f64::consts::FRAC_PI_2);
    assert_eq!((kp, kv, ks), (2.0, 5.0, 5.0));
    // No target: Γ(0) held at the controlled coordinates.
    let held = parse(&with(
        text,
        "target = [1.5707963267948966, 0.7853981633974483]\n",
        "",
    ))
    .unwrap();
    let Some(Controller::JointStabilization(settings)) = held.control.map(|c| c.controller) else {
        panic!("not joint stabilization");
    };
    assert_eq!(
        settings.target,
        [held.initial.gamma[3], held.initial.gamma[5]]
    );
    refused(
        &with(
            text,
            "kp = 2.0",
            "kp = 2.0\n\n[control.tracker]\nbase = \"cart\"",
        ),
        "[control.tracker]",
        &["`tracker` does not apply to controller `joint_stabilization`"],
    );
    refused(
        &with(text, "0.7853981633974483]", "0.7853981633974483, 0]"),
        "[control.stabilizer]",
        &["`control.stabilizer`", "got 2 and 3"],
    );
    refused(
        &with(text, "[\"elbow\", 5]", "[\"elbow\", 9]"),
        "9]",
        &[
            "`control.stabilizer.actuated[1]`",
            "coordinate of Γ (0 ≤ k < 7), got 9",
        ],
    );
    refused(
        &with(text, "kp = 2.0", "kp = -2.0"),
        "[control.stabilizer]",
        &["`control.stabilizer`", "positive"],
    );
}

#[test]
fn the_documented_example_parses() {
    let doc = std::fs::read_to_string("docs/scenarios.md").unwrap();
    let example = doc
        .find("\n## Example")
        .expect("docs/scenarios.md has an example");
    let start = example
        + doc[example..]
            .find("```toml\n")
            .expect("docs/scenarios.md has a TOML example")
        + 8;
    let end = start + doc[start..].find("```").unwrap();
    let s = parse_scenario(
        &doc[start..end],
        "docs/scenarios.md",
        Path::new("scenarios"),
    )
    .unwrap();
    let Some(Controller::Tracking(t)) = s.control.map(|c| c.controller) else {
        panic!("not tracking");
    };
    assert!(matches!(&t.tracker.allocation, AllocationSettings::Qp(qp) if qp.barriers.len() == 3));
}

#[test]
fn controller_requirements_are_checked_before_the_run() {
    // The QP's rows: the CLF, 2 barriers and 2 × 9 torque bounds = 21 > 20.
    let nine = with(
        &with(
            GOOD,
            "{ joint = \"wrist_3\" }]",
            "{ joint = \"wrist_3\" }, { base = \"fx\" }, { base = \"fy\" }]",
        ),
        "p_delta = 1e-5",
        "p_delta = 1e-5\ntorque_bounds = [1, 1, 1, 1, 1, 1, 1, 1, 1]",
    );
    refused(
        &nine,
        "[control.tracker]",
        &["`control.tracker`", "rows = 21"],
    );
    // relocate_and_track's relocation phase has no base inputs.
    let relocate = with(
        &with(
            GOOD,
            "controller = \"tracking\"",
            "controller = \"relocate_and_track\"\ncenter = [2, 1, -0.08]",
        ),
        "{ joint = \"wrist_3\" }]",
        "{ joint = \"wrist_3\" }, { base = \"fx\" }]",
    );
    let relocate = relocate.replace(
        "[control.end_effector_reference]\ntype = \"circle\"\ncenter = [0.5, 1.0, -0.08]\n",
        "",
    );
    refused(
        &relocate,
        "\"relocate_and_track\"",
        &[
            "`control`: the relocate-and-track maneuver",
            "joint actuators only",
        ],
    );
}

/// Numbers beyond `MAX_MAGNITUDE` (1e12) are refused at their position, floats and integers
/// (decimal or hexadecimal) alike; digit separators are read as TOML writes them.
#[test]
fn huge_numbers_are_refused_anywhere() {
    assert_eq!(smm::scenario::MAX_MAGNITUDE, 1e12);
    refused(
        &with(GOOD, "duration = 2.0", "duration = 1e308"),
        "1e308",
        &["`duration` = 1e308", "at most 1e12 in magnitude"],
    );
    refused(
        &with(
            GOOD,
            "gamma_dot_deg = [0, 10,",
            "gamma_dot_deg = [0, -2e12,",
        ),
        "-2e12",
        &["`initial.gamma_dot_deg[1]` = -2e12", "at most 1e12"],
    );
    refused(
        &with(GOOD, "rate = 1000", "rate = 9_000_000_000_000"),
        "9_000",
        &["`control.rate`", "at most 1e12"],
    );
    refused(
        &with(GOOD, "amplitude = 0.25", "amplitude = 0x7fffffffffffffff"),
        "0x7f",
        &["`disturbance[0].amplitude`", "at most 1e12"],
    );
    refused(
        &with(GOOD, "[0.5, 1.0, -0.08]", "[0.5, 1.0, -1e13]"),
        "-1e13",
        &["control.end_effector_reference.center[2]", "at most 1e12"],
    );
    // At the bound, and with digit separators, a number is read as written.
    let s = parse(&with(GOOD, "duration = 2.0", "duration = 2_000.0")).unwrap();
    assert_eq!(s.duration, 2000.0);
    assert!(parse(&with(GOOD, "omega = 10.0", "omega = 1e12")).is_ok());
}
