//! What a scenario takes from its model file by default: a named frame as the end effector,
//! the joints' position limits for a `limits` barrier, their effort limits for
//! `torque_bounds = "effort"` — each checked against the vendored Panda URDF's own numbers, and
//! refused, at the offending value, where the model gives none.

use std::path::Path;

use smm::scenario::{Controller, Scenario, ScenarioError, parse_scenario};
use smm_control::settings::{AllocationSettings, FunctionSettings, TrackerSettings};

/// The Panda on its bus tracking with the QP; `{allocation}` is replaced by extra
/// `[control.tracker.allocation]` keys and `{barrier}` by barrier tables.
const PANDA: &str = r#"name = "test"
model = "../models/panda_on_bus.toml"
duration = 1.0

[initial]
gamma = [0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398, 0.02, 0.02]

[control]
controller = "tracking"

[control.tracker]
base = "bus"
end_effector = "panda_link7"
actuators = [{ joint = "panda_joint1" }, { joint = "panda_joint2" }, { joint = "panda_joint3" }, { joint = "panda_joint4" }, { joint = "panda_joint5" }, { joint = "panda_joint6" }, { joint = "panda_joint7" }]

[control.tracker.allocation]
method = "qp"
p_delta = 1e-5
{allocation}
{barrier}
"#;

fn panda(allocation: &str, barrier: &str) -> Result<Scenario, ScenarioError> {
    parse(&panda_text(allocation, barrier))
}

/// [`PANDA`]'s text with its `{allocation}` and `{barrier}` replaced.
fn panda_text(allocation: &str, barrier: &str) -> String {
    PANDA
        .replace("{allocation}", allocation)
        .replace("{barrier}", barrier)
}

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    parse_scenario(text, "test.toml", Path::new("scenarios"))
}

fn tracker(s: &Scenario) -> &TrackerSettings {
    match &s.control.as_ref().unwrap().controller {
        Controller::Tracking(t) => &t.tracker,
        other => panic!("{other:?}"),
    }
}

/// The error of `result`, which must start with `test.toml:line:` of the line holding `needle`.
fn refused(result: Result<Scenario, ScenarioError>, text: &str, needle: &str) -> String {
    let message = result.unwrap_err().to_string();
    let line = 1 + text[..text.find(needle).unwrap()].matches('\n').count();
    assert!(
        message.starts_with(&format!("test.toml:{line}:")),
        "{message} (expected line {line})"
    );
    message
}

#[test]
fn end_effector_takes_a_frame_by_name() {
    let s = panda("", "").unwrap();
    let frame = s.model.frame("panda_hand_tcp").unwrap().clone();
    let body = tracker(&s).end_effector;
    assert_eq!(s.model.model.bodies()[body].name, "panda_link7");
    assert_eq!(
        tracker(&s).end_effector_offset,
        dq::DualQuaternion::IDENTITY
    );
    let tcp = parse(&panda_text("", "").replace("\"panda_link7\"", "\"panda_hand_tcp\"")).unwrap();
    assert_eq!(tracker(&tcp).end_effector, frame.body);
    assert_eq!(tracker(&tcp).end_effector_offset, frame.pose);
    // An unknown name lists the bodies and the frames.
    let bad = panda_text("", "").replace("\"panda_link7\"", "\"tcp\"");
    let message = refused(parse(&bad), &bad, "\"tcp\"");
    assert!(message.contains("no body or frame `tcp`"), "{message}");
    assert!(message.contains("`panda_hand_tcp`"), "{message}");
}

#[test]
fn a_limits_barrier_takes_the_urdf_range_by_default() {
    let barrier = |extra: &str| {
        format!(
            "[[control.tracker.allocation.barriers]]\nname = \"j4\"\n\
             function = {{ type = \"limits\", index = \"panda_joint4\"{extra} }}\n\
             condition = {{ type = \"exponential\", h_min = 1e-3, k1 = 4.0, k0 = 4.0 }}\n"
        )
    };
    let range = |s: &Scenario| match &tracker(s).allocation {
        AllocationSettings::Qp(qp) => match qp.barriers[0].function {
            FunctionSettings::Limits { index, min, max } => (index, min, max),
            ref f => panic!("{f:?}"),
        },
        a => panic!("{a:?}"),
    };
    // panda.urdf: <limit effort="87.0" lower="-3.0718" upper="-0.0698" velocity="2.175"/>.
    assert_eq!(
        range(&panda("", &barrier("")).unwrap()),
        (3, -3.0718, -0.0698)
    );
    // Either bound given wins over the model's.
    assert_eq!(
        range(&panda("", &barrier(", min = -2.5")).unwrap()),
        (3, -2.5, -0.0698)
    );
    assert_eq!(
        range(&panda("", &barrier(", max = -0.5")).unwrap()),
        (3, -3.0718, -0.5)
    );
    // A given bound beyond the model's other one: refused at its barrier.
    let text = panda_text("", &barrier(", min = 0.5"));
    let message = refused(
        parse(&text),
        &text,
        "[[control.tracker.allocation.barriers]]",
    );
    assert!(
        message.contains("barrier `j4`: max = -0.0698: must be finite and above min"),
        "{message}"
    );
}

#[test]
fn a_model_without_limits_is_refused_with_the_joint_named() {
    let text = r#"name = "test"
model = "../models/ur10e_rail.toml"
duration = 1.0

[control]
controller = "tracking"

[control.tracker]
base = "cart"
end_effector = "wrist_3"

[control.tracker.allocation]
method = "qp"
p_delta = 1e-5

[[control.tracker.allocation.barriers]]
name = "elbow_range"
function = { type = "limits", index = "elbow" }
condition = { type = "exponential", h_min = 1e-3, k1 = 4.0, k0 = 4.0 }
"#;
    let message = refused(parse(text), text, "function = {");
    assert!(
        message
            .contains("needs `min` [rad or m]: the model gives no lower limit for joint `elbow`"),
        "{message}"
    );
    let with_min = text.replace("index = \"elbow\" }", "index = \"elbow\", min = -1.0 }");
    let message = refused(parse(&with_min), &with_min, "function = {");
    assert!(
        message.contains("no upper limit for joint `elbow`"),
        "{message}"
    );
    let efforts = text.replace(
        "p_delta = 1e-5\n",
        "p_delta = 1e-5\ntorque_bounds = \"effort\"\n",
    );
    let efforts = efforts.replace(
        &efforts[efforts
            .find("[[control.tracker.allocation.barriers]]")
            .unwrap()..],
        "",
    );
    let message = refused(parse(&efforts), &efforts, "torque_bounds");
    assert!(
        message.contains("no effort limit for joint `rail`"),
        "{message}"
    );
}

#[test]
fn torque_bounds_effort_takes_the_urdf_efforts() {
    let s = panda("torque_bounds = \"effort\"", "").unwrap();
    let AllocationSettings::Qp(qp) = &tracker(&s).allocation else {
        panic!("the QP");
    };
    // panda.urdf: effort 87 N m on joints 1–4, 12 N m on joints 5–7.
    assert_eq!(
        qp.torque_bounds.as_deref(),
        Some(&[87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0][..])
    );
    // Off unless asked for.
    let unbounded = panda("", "").unwrap();
    let AllocationSettings::Qp(qp) = &tracker(&unbounded).allocation else {
        panic!("the QP");
    };
    assert_eq!(qp.torque_bounds, None);
    // A thruster has no effort limit in the model.
    let text = panda_text("torque_bounds = \"effort\"", "").replace(
        "{ joint = \"panda_joint7\" }]",
        "{ joint = \"panda_joint7\" }, { base = \"fx\" }]",
    );
    assert!(
        text.contains("{ base = \"fx\" }"),
        "the actuators line moved"
    );
    let message = refused(parse(&text), &text, "torque_bounds");
    assert!(message.contains("base wrench component `fx`"), "{message}");
    // Another word is refused by the reader, which says what it expects.
    let allocation = "torque_bounds = \"urdf\"";
    let text = panda_text(allocation, "");
    let message = refused(panda(allocation, ""), &text, "torque_bounds");
    assert!(
        message.contains("\"effort\" or an array of numbers"),
        "{message}"
    );
}
