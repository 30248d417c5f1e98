//! The MCAP run log (`src/log`, `docs/mcap.md`) written from synthetic samples of the thesis's
//! UR10e (real forward kinematics, `examples/write_sample_log.rs`) and read back with the Rust
//! reader: channels, schemas, counts, values, metadata, summary; refusals; an unfinished log.

#[allow(dead_code)]
#[path = "../examples/write_sample_log.rs"]
mod write_sample_log;

use std::path::PathBuf;

use dq::DualQuaternion;
use serde_json::Value;
use smm::log::{Channel, LogError, LogMeta, LogThread, McapLog, read_log, read_log_topics};
use smm::sample::Sample;
use write_sample_log::{SCENARIO_TEXT, model, summary, synthetic_samples, write_log};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smm-mcap-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn samples(seconds: f64, rate: f64) -> (smm_dynamics::Model, Vec<Sample>) {
    let (model, gamma0) = model();
    let samples = synthetic_samples(&model, &gamma0, seconds, rate);
    (model, samples)
}

#[test]
fn round_trip_of_every_channel() {
    let (model, samples) = samples(2.0, 50.0);
    let path = temp("round_trip.mcap");
    write_log(&path, &model, &samples, &[]).expect("the log writes");
    let log = read_log(&path).expect("the log reads");
    let bytes = std::fs::metadata(&path).unwrap().len();
    println!("{} samples → {bytes} bytes", samples.len());

    // Channels: every group plus /summary and, with the frames, /scene; schema names and
    // encodings.
    let topics: Vec<&str> = log.channels.iter().map(|c| c.topic.as_str()).collect();
    let mut expected: Vec<&str> = Channel::ALL.iter().map(|c| c.topic()).collect();
    expected.extend(["/summary", "/scene"]);
    assert_eq!(topics, expected);
    for c in &log.channels {
        println!(
            "{:16} {:26} {:>5} messages",
            c.topic, c.schema_name, c.message_count
        );
        assert_eq!(c.schema_encoding, "jsonschema");
        assert_eq!(c.message_encoding, "json");
        assert!(c.schema.is_object(), "{} has a JSON schema", c.topic);
        assert_eq!(c.schema["title"], c.schema_name.as_str());
        let n = if matches!(c.topic.as_str(), "/summary" | "/scene") {
            1
        } else {
            samples.len() as u64
        };
        assert_eq!(c.message_count, n, "{}", c.topic);
    }
    assert_eq!(
        log.channel("/tf").unwrap().schema_name,
        "foxglove.FrameTransforms"
    );
    let stats = log.statistics.as_ref().expect("a summary section");
    assert_eq!(stats.message_count, 10 * samples.len() as u64 + 2);
    assert_eq!(
        stats.message_end_time,
        (samples.last().unwrap().t * 1e9).round() as u64
    );

    // Metadata.
    assert_eq!(log.metadata["scenario"]["name"], "synthetic");
    assert_eq!(
        log.metadata["scenario"]["origin"],
        "examples/write_sample_log.rs"
    );
    assert_eq!(log.metadata["scenario"]["text"], SCENARIO_TEXT);
    assert_eq!(log.metadata["smm"]["version"], env!("CARGO_PKG_VERSION"));

    // Summary.
    assert_eq!(log.summary.as_ref(), Some(&summary(&samples)));

    // Values: exact round trip of every float, log time = t in ns.
    for (k, s) in samples.iter().enumerate() {
        let ns = (s.t * 1e9).round() as u64;
        let at = |topic: &str| {
            let (time, v) = &log.topic(topic)[k];
            assert_eq!(*time, ns, "{topic} log time");
            assert_eq!(v.get("t").and_then(Value::as_f64).unwrap_or(s.t), s.t);
            v.clone()
        };
        let j = at("/joints");
        assert_eq!(floats(&j["gamma"]), s.gamma);
        assert_eq!(floats(&j["gamma_dot"]), s.gamma_dot);
        let a = at("/actuation");
        assert_eq!(floats(&a["joint_actuation"]), s.joint_actuation);
        assert_eq!(floats(&a["base_wrench"]), s.base_wrench);
        assert_eq!(floats(&at("/reactions")["reactions"]), s.reactions);
        let tr = s.tracking.as_ref().unwrap();
        let m = at("/tracking");
        assert_eq!(m["body_0"], "cart");
        assert_eq!(m["body_1"], "wrist_3");
        for i in 0..2 {
            assert_eq!(
                floats(&m[format!("dual_pose_error_{i}")]),
                tr.dual_pose_error[i]
            );
            assert_eq!(
                floats(&m[format!("dual_velocity_error_{i}")]),
                tr.dual_velocity_error[i]
            );
            assert_eq!(
                m[format!("position_error_{i}")].as_f64(),
                Some(tr.position_error[i])
            );
            assert_eq!(
                m[format!("attitude_error_{i}")].as_f64(),
                Some(tr.attitude_error[i])
            );
        }
        assert_eq!(m["lyapunov"].as_f64(), Some(tr.lyapunov));
        let e = at("/energy");
        assert_eq!(e["kinetic_energy"].as_f64(), Some(s.kinetic_energy));
        assert_eq!(floats(&e["dual_momentum"]), s.dual_momentum);
        assert_eq!(floats(&e["center_of_mass"]), s.center_of_mass);
        assert_eq!(
            at("/manipulability")["manipulability"].as_f64(),
            Some(s.manipulability)
        );
        let b = at("/barriers");
        let names: Vec<&str> = b["names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap())
            .collect();
        assert_eq!(names, ["w_T", "elbow"]);
        assert_eq!(
            floats(&b["h"]),
            s.barriers.iter().map(|b| b.h).collect::<Vec<_>>()
        );
        assert_eq!(
            floats(&b["value"]),
            s.barriers.iter().map(|b| b.value).collect::<Vec<_>>()
        );
        let qp = s.qp.as_ref().unwrap();
        let q = at("/qp");
        assert_eq!(q["status"], qp.status.as_str());
        assert_eq!(q["source"], qp.source.as_str());
        assert_eq!(q["iterations"].as_u64(), Some(u64::from(qp.iterations)));
        assert_eq!(q["delta"].as_f64(), Some(qp.delta));
        assert_eq!(q["solve_time_us"].as_f64(), Some(qp.solve_time_us));
        assert_eq!(at("/phase")["phase"], s.phase.unwrap());

        // Frames: every body, then every joint frame, each in its parent of the kinematic
        // tree: the base in the inertial frame "world", a joint frame in its parent body's, a
        // body in its parent joint's.
        let tf = at("/tf");
        let transforms = tf["transforms"].as_array().unwrap();
        assert_eq!(transforms.len(), model.n_bodies() + model.n_joints());
        // Joint frames are named after their joints, `joint/`-prefixed where a body has the
        // name (the UR10e's wrist_1..3 are bodies and joints).
        let is_body = |n: &str| model.bodies().iter().any(|b| b.name == n);
        let joint_id = |j: usize| {
            let name = &model.joints()[j].name;
            if is_body(name) {
                format!("joint/{name}")
            } else {
                name.clone()
            }
        };
        let body_id = |b: usize| model.bodies()[b].name.clone();
        let ids = (0..model.n_bodies())
            .map(body_id)
            .chain((0..model.n_joints()).map(joint_id));
        let parents = (0..model.n_bodies())
            .map(|b| match model.parent_joint(b) {
                None => ("world".to_owned(), DualQuaternion::IDENTITY),
                Some(j) => (joint_id(j), s.joint_frame_poses[j]),
            })
            .chain(
                model
                    .joints()
                    .iter()
                    .map(|j| (body_id(j.parent), s.body_poses[j.parent])),
            );
        let poses = s.body_poses.iter().chain(&s.joint_frame_poses);
        for (((x, id), (parent, q_parent)), q) in transforms.iter().zip(ids).zip(parents).zip(poses)
        {
            assert_eq!(x["child_frame_id"], id.as_str());
            if k == 0 {
                print!("{id} ");
            }
            assert_eq!(x["parent_frame_id"], parent.as_str());
            assert_eq!(x["timestamp"]["sec"].as_u64(), Some(ns / 1_000_000_000));
            assert_eq!(x["timestamp"]["nsec"].as_u64(), Some(ns % 1_000_000_000));
            let q = q_parent.conj() * *q;
            let r = q.translation_reference();
            let tr = &x["translation"];
            assert_eq!(
                [tr["x"].as_f64(), tr["y"].as_f64(), tr["z"].as_f64()],
                [Some(r.x), Some(r.y), Some(r.z)]
            );
            let a = q.rotation();
            let rot = &x["rotation"];
            assert_eq!(
                [
                    rot["w"].as_f64(),
                    rot["x"].as_f64(),
                    rot["y"].as_f64(),
                    rot["z"].as_f64()
                ],
                [Some(a.w), Some(a.x), Some(a.y), Some(a.z)]
            );
        }
    }
    // The end effector's frame is where the kinematics put it: off the base, ≈ 1 m reach.
    let last = log.topic("/tf").last().unwrap().1["transforms"][model.n_bodies() - 1].clone();
    assert_eq!(last["child_frame_id"], "wrist_3");
    println!("wrist_3 at the end: {}", last["translation"]);

    // Reading one topic only still yields the channels, statistics and summary.
    let only = read_log_topics(&path, &["/energy"]).unwrap();
    assert_eq!(only.messages.keys().collect::<Vec<_>>(), ["/energy"]);
    assert_eq!(only.summary, log.summary);
    assert_eq!(only.channels, log.channels);
}

#[test]
fn every_schema_field_is_described_and_the_summary_schema_matches_summary() {
    let (model, samples) = samples(0.1, 50.0);
    let path = temp("schemas.mcap");
    write_log(&path, &model, &samples, &[]).unwrap();
    let log = read_log(&path).unwrap();
    fn check(topic: &str, where_: &str, schema: &Value) {
        if let Some(props) = schema.get("properties").and_then(Value::as_object) {
            for (name, p) in props {
                let d = p.get("description").and_then(Value::as_str).unwrap_or("");
                assert!(!d.is_empty(), "{topic}: {where_}.{name} has no description");
                // Doc comments unwrapped: no rustdoc escape, no line break inside a paragraph.
                assert!(!d.contains('\\'), "{topic}: {where_}.{name}: {d}");
                assert!(
                    !d.replace("\n\n", "").contains('\n'),
                    "{topic}: {where_}.{name}: {d}"
                );
                check(topic, &format!("{where_}.{name}"), p);
            }
        }
        if let Some(items) = schema.get("items") {
            check(topic, &format!("{where_}[]"), items);
        }
    }
    for c in &log.channels {
        // Foxglove's official schemas leave some fields undescribed (`time`'s `sec`, `nsec`).
        if !c.schema_name.starts_with("foxglove.") {
            check(&c.topic, "", &c.schema);
        }
    }
    let gamma = &log.channel("/joints").unwrap().schema["properties"]["gamma"];
    println!("/joints gamma: {}", gamma["description"]);
    assert!(
        gamma["description"]
            .as_str()
            .unwrap()
            .contains("[0] rail [m], [1] shoulder_pan [rad]")
    );
    assert_eq!(gamma["minItems"], 7);
    // Every array whose length is the model's is sized for it.
    let n = [model.dof(), model.dof(), model.dof(), model.n_reactions()];
    let sized = [
        ("/joints", "gamma_dot"),
        ("/joints", "gamma"),
        ("/actuation", "joint_actuation"),
        ("/reactions", "reactions"),
    ];
    for ((topic, field), n) in sized.into_iter().zip(n) {
        let p = &log.channel(topic).unwrap().schema["properties"][field];
        assert_eq!(
            (p["minItems"].as_u64(), p["maxItems"].as_u64()),
            (Some(n as u64), Some(n as u64)),
            "{topic} {field}"
        );
        assert!(
            p["description"].as_str().unwrap().contains(" Entries: "),
            "{topic} {field}"
        );
    }

    let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    let listed = smm::summary::Summary {
        non_finite: vec!["wall_time = inf".into()],
        ..Default::default()
    };
    let written = serde_json::to_value(listed).unwrap();
    let schema = &log.channel("/summary").unwrap().schema;
    assert_eq!(keys(&schema["properties"]), keys(&written));
}

/// Whether `value` is what `schema` says, as far as our schemas say it: its `type`, an
/// object's keys equal to both its `properties` (`optional` aside: the properties a message
/// may leave out) and its `required` (when listed), an array's length within `minItems`..`maxItems`, and
/// so on down `properties`, `items` and `prefixItems`. The mismatches, by path.
fn mismatches(schema: &Value, value: &Value, path: &str, optional: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    let kind = match value {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Number(n) if n.is_u64() || n.is_i64() => "integer",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    };
    let types: Vec<&str> = match &schema["type"] {
        Value::String(t) => vec![t.as_str()],
        Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
        _ => vec![],
    };
    // An integer is also a number (a float that prints without a fraction never does here:
    // serde_json writes `1.0`).
    if !(types.contains(&kind) || (kind == "integer" && types.contains(&"number"))) {
        out.push(format!("{path}: {kind}, the schema says {types:?}"));
    }
    let names = |v: &Value| -> Vec<String> {
        let mut k: Vec<String> = match v {
            Value::Object(m) => m.keys().cloned().collect(),
            Value::Array(a) => a
                .iter()
                .filter_map(|x| x.as_str().map(String::from))
                .collect(),
            _ => vec![],
        };
        k.sort();
        k
    };
    match value {
        Value::Object(fields) => {
            let keys = names(value);
            let mut properties = names(&schema["properties"]);
            properties.retain(|p| keys.contains(p) || !optional.contains(&p.as_str()));
            if keys != properties {
                out.push(format!("{path}: keys {keys:?}, properties {properties:?}"));
            }
            // Foxglove's `time` lists no `required`: its keys are checked against `properties`.
            if schema.get("required").is_some() && keys != names(&schema["required"]) {
                out.push(format!(
                    "{path}: keys {keys:?}, required {:?}",
                    schema["required"]
                ));
            }
            for (k, v) in fields {
                let sub = &schema["properties"][k];
                out.extend(mismatches(sub, v, &format!("{path}.{k}"), &[]));
            }
        }
        Value::Array(items) => {
            let n = items.len() as u64;
            let min = schema["minItems"].as_u64().unwrap_or(0);
            let max = schema["maxItems"].as_u64().unwrap_or(u64::MAX);
            if !(min..=max).contains(&n) {
                out.push(format!("{path}: {n} items, the schema says {min}..={max}"));
            }
            for (i, v) in items.iter().enumerate() {
                let sub = match schema["prefixItems"].get(i) {
                    Some(s) => s,
                    None => &schema["items"],
                };
                out.extend(mismatches(sub, v, &format!("{path}[{i}]"), &[]));
            }
        }
        _ => {}
    }
    out
}

#[test]
fn every_message_has_the_fields_types_and_sizes_of_its_schema() {
    // Every channel filled: each message written must be exactly what the schema stored
    // beside it says, on every channel, the summary included.
    let (model, samples) = samples(0.2, 50.0);
    let path = temp("layout.mcap");
    write_log(&path, &model, &samples, &[]).unwrap();
    let log = read_log(&path).unwrap();
    let mut checked = 0;
    for c in &log.channels {
        let messages = log.topic(&c.topic);
        assert!(!messages.is_empty(), "{} has messages", c.topic);
        for (_, m) in messages {
            let bad = mismatches(&c.schema, m, &c.topic, &["non_finite"]);
            assert!(bad.is_empty(), "{bad:#?}");
            checked += 1;
        }
    }
    assert_eq!(
        checked,
        10 * samples.len() + 2,
        "every sample's, /summary and /scene"
    );

    // The summary's optional `non_finite`, and `null` where a figure is not finite.
    let diverged = smm::summary::Summary {
        wall_time: f64::INFINITY,
        barrier_min: vec![("w_T".into(), f64::NAN)],
        actuation_max: vec![1.0, f64::NAN],
        ..Default::default()
    }
    .with_non_finite_listed();
    let written = serde_json::to_value(&diverged).unwrap();
    assert_eq!(written["non_finite"].as_array().unwrap().len(), 3);
    let schema = &log.channel("/summary").unwrap().schema;
    let bad = mismatches(schema, &written, "/summary", &[]);
    // `non_finite` is present here but not required (it is left out when empty).
    assert_eq!(bad.len(), 1, "{bad:#?}");
    assert!(bad[0].contains("required"), "{bad:#?}");

    // And the check bites: a field the schema does not know, a wrong size, a wrong type.
    let joints = log.channel("/joints").unwrap();
    let (_, mut m) = log.topic("/joints")[0].clone();
    m["extra"] = 1.0.into();
    assert!(!mismatches(&joints.schema, &m, "/joints", &[]).is_empty());
    let (_, mut m) = log.topic("/joints")[0].clone();
    m["gamma"].as_array_mut().unwrap().pop();
    assert!(!mismatches(&joints.schema, &m, "/joints", &[]).is_empty());
    let (_, mut m) = log.topic("/joints")[0].clone();
    m["t"] = "0".into();
    assert!(!mismatches(&joints.schema, &m, "/joints", &[]).is_empty());
}

#[test]
fn channel_selection_and_absent_data() {
    let (model, mut samples) = samples(1.0, 20.0);
    for s in samples.iter_mut().skip(10) {
        s.tracking = None;
        s.qp = None;
        s.phase = None;
        s.barriers.clear();
    }
    let path = temp("selection.mcap");
    let channels = ["joints", "tracking", "frames", "joints"].map(String::from);
    write_log(&path, &model, &samples, &channels).unwrap();
    let log = read_log(&path).unwrap();
    let counts: Vec<(&str, u64)> = log
        .channels
        .iter()
        .map(|c| (c.topic.as_str(), c.message_count))
        .collect();
    println!("{counts:?}");
    assert_eq!(
        counts,
        [
            ("/joints", 20),
            ("/tracking", 10),
            ("/tf", 20),
            ("/summary", 1),
            ("/scene", 1)
        ]
    );

    let meta = LogMeta {
        scenario_name: "x",
        scenario_origin: "x",
        scenario_text: "",
        model: &model,
        visuals: &[],
        smm_version: "0",
    };
    let err = McapLog::create(
        &temp("unknown.mcap"),
        &meta,
        &["joints".into(), "torques".into()],
    )
    .unwrap_err();
    println!("{err}");
    assert!(matches!(&err, LogError::UnknownChannel { name, .. } if name == "torques"));
    assert!(err.to_string().contains("joints, actuation, reactions"));
}

#[test]
fn non_finite_is_refused_and_the_file_stays_readable() {
    let (model, samples) = samples(1.0, 20.0);
    let path = temp("nan.mcap");
    let meta = LogMeta {
        scenario_name: "nan",
        scenario_origin: "test",
        scenario_text: "",
        model: &model,
        visuals: &[],
        smm_version: "0",
    };
    let mut log = McapLog::create(&path, &meta, &[]).unwrap();
    for s in &samples[..5] {
        log.write(s).unwrap();
    }
    let mut bad = samples[5].clone();
    bad.gamma_dot[3] = f64::NAN;
    let err = log.write(&bad).unwrap_err();
    println!("{err}");
    match &err {
        LogError::NonFinite { channel, field, t } => {
            assert_eq!(
                (*channel, field.as_str(), *t),
                ("joints", "gamma_dot[3]", samples[5].t)
            );
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let mut bad = samples[5].clone();
    bad.barriers[0].value = f64::INFINITY;
    let err = log.write(&bad).unwrap_err();
    println!("{err}");
    assert!(
        matches!(&err, LogError::NonFinite { channel: "barriers", field, .. } if field == "value[w_T]")
    );
    let mut bad = samples[5].clone();
    bad.body_poses[2].d.y = f64::NAN;
    assert!(matches!(
        log.write(&bad),
        Err(LogError::NonFinite {
            channel: "frames",
            field,
            ..
        }) if field == "body_poses[2][6]"
    ));
    let mut bad = samples[5].clone();
    bad.gamma.pop();
    assert!(matches!(
        log.write(&bad),
        Err(LogError::Shape {
            field: "gamma",
            expected: 7,
            got: 6
        })
    ));
    let mut bad = samples[5].clone();
    bad.t = -1.0;
    assert!(matches!(
        log.write(&bad),
        Err(LogError::NegativeTime { .. })
    ));

    // A non-finite summary figure (a diverged run): written as null, named in `non_finite`.
    let mut s = summary(&samples[..5]);
    s.real_time_factor = f64::INFINITY;
    s.momentum_drift = Some(f64::NAN);
    s.actuation_max[2] = f64::NEG_INFINITY;
    log.finish(&s).expect("a non-finite summary is written");
    assert!(log.is_finished());
    assert!(matches!(log.write(&samples[6]), Err(LogError::Finished)));
    log.finish(&summary(&samples))
        .expect("finish again: a no-op");
    drop(log);

    let read = read_log(&path).expect("readable after the refusals");
    assert!(read.statistics.is_some() && read.complete());
    for c in &read.channels {
        let n = if matches!(c.topic.as_str(), "/summary" | "/scene") {
            1
        } else {
            5
        };
        assert_eq!(c.message_count, n, "{}", c.topic);
    }
    let raw = &read.topic("/summary")[0].1;
    assert!(raw["real_time_factor"].is_null() && raw["momentum_drift"].is_null());
    assert!(raw["actuation_max"][2].is_null());
    let back = read.summary.expect("the summary");
    assert_eq!(
        back.non_finite,
        [
            "real_time_factor = inf",
            "momentum_drift = NaN",
            "actuation_max[2] = -inf"
        ]
    );
    assert!(back.real_time_factor.is_nan() && back.actuation_max[2].is_nan());
    assert_eq!(back.momentum_drift, None);
    assert_eq!(back.actuation_max[..2], s.actuation_max[..2]);
    assert!(back.table().contains("not finite"));
}

#[test]
fn a_log_dropped_unfinished_is_readable_with_its_summary_section() {
    let (model, samples) = samples(1.0, 20.0);
    let path = temp("dropped.mcap");
    let meta = LogMeta {
        scenario_name: "dropped",
        scenario_origin: "test",
        scenario_text: "t",
        model: &model,
        visuals: &[],
        smm_version: "0",
    };
    let result = std::panic::catch_unwind(|| {
        let mut log = McapLog::create(&path, &meta, &[]).unwrap();
        for s in &samples[..7] {
            log.write(s).unwrap();
        }
        panic!("the run fails mid-way");
    });
    assert!(result.is_err());
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(
        &bytes[bytes.len() - 8..],
        b"\x89MCAP0\r\n",
        "ends with the MCAP magic"
    );
    let log = read_log(&path).unwrap();
    let stats = log.statistics.as_ref().expect("a summary section");
    println!("dropped log: {} bytes, {stats:?}", bytes.len());
    assert_eq!(
        stats.message_count, 71,
        "7 samples × 10 channels and /scene"
    );
    assert_eq!(log.metadata["scenario"]["name"], "dropped");
    assert!(log.summary.is_none());
    assert_eq!(log.topic("/joints").len(), 7);
    // `smm summary` recomputes one, saying the log is finished but has none.
    let (_, s, recomputed) = smm::log::read_summary(&path).unwrap();
    assert!(recomputed);
    assert!(
        s.outcome
            .starts_with("log without /summary (recomputed from 7 recovered log instants")
    );
    assert_eq!(s.simulated_time, samples[6].t);
}

#[test]
fn finishing_twice_keeps_the_first_summary() {
    let (model, samples) = samples(0.5, 20.0);
    let path = temp("twice.mcap");
    let mut log = write_log(&path, &model, &samples, &[]).unwrap();
    let mut other = summary(&samples);
    other.outcome = "interrupted".into();
    log.finish(&other).unwrap();
    drop(log);
    let read = read_log(&path).unwrap();
    assert_eq!(read.summary.as_ref().unwrap().outcome, "completed");
    assert_eq!(read.topic("/summary").len(), 1);
}

/// 40 s at 100 Hz, every channel: the write throughput (run with `--nocapture` to see it).
#[test]
fn write_throughput_40_s_at_100_hz() {
    let (model, samples) = samples(40.0, 100.0);
    let path = temp("throughput.mcap");
    let start = std::time::Instant::now();
    let log = write_log(&path, &model, &samples, &[]).unwrap();
    let wall = start.elapsed().as_secs_f64();
    let messages = log.message_count();
    drop(log);
    let bytes = std::fs::metadata(&path).unwrap().len();
    println!(
        "{} samples, {messages} messages, {bytes} bytes ({:.0} B/message), {wall:.3} s: \
         {:.0} messages/s, {:.1} µs/sample",
        samples.len(),
        bytes as f64 / messages as f64,
        messages as f64 / wall,
        wall / samples.len() as f64 * 1e6
    );
    assert_eq!(messages, 40_002);
    let read = read_log(&path).unwrap();
    assert_eq!(read.statistics.unwrap().message_count, 40_002);
}

#[test]
fn the_log_thread_writes_the_same_file_and_refuses_bad_samples_at_once() {
    let (model, samples) = samples(2.0, 50.0);
    let meta = |name| LogMeta {
        scenario_name: name,
        scenario_origin: "examples/write_sample_log.rs",
        scenario_text: SCENARIO_TEXT,
        model: &model,
        visuals: &[],
        smm_version: env!("CARGO_PKG_VERSION"),
    };
    let direct = temp("direct.mcap");
    write_log(&direct, &model, &samples, &[]).expect("the log writes");
    let threaded = temp("threaded.mcap");
    let mut log = LogThread::spawn(McapLog::create(&threaded, &meta("synthetic"), &[]).unwrap())
        .expect("the writer thread starts");
    for (k, s) in samples.iter().enumerate() {
        log.write(s).unwrap();
        if k == 10 {
            // Refused by the caller's check, before the queue: nothing of it is written.
            let mut bad = s.clone();
            bad.reactions[4] = f64::NAN;
            let err = log.write(&bad).unwrap_err();
            assert!(
                matches!(&err, LogError::NonFinite { channel: "reactions", field, t }
                    if field == "reactions[4]" && *t == s.t),
                "{err:?}"
            );
            bad = s.clone();
            bad.joint_frame_poses.pop();
            assert!(matches!(
                log.write(&bad),
                Err(LogError::Shape {
                    field: "joint_frame_poses",
                    ..
                })
            ));
        }
    }
    log.finish(&summary(&samples)).expect("finished");
    let (a, b) = (
        std::fs::read(&direct).unwrap(),
        std::fs::read(&threaded).unwrap(),
    );
    assert_eq!(a.len(), b.len());
    assert!(
        a == b,
        "the same samples give the same bytes on either path"
    );

    // Dropped unfinished: every queued sample is in the file, which ends with its summary
    // section but without /summary.
    let dropped = temp("thread_dropped.mcap");
    {
        let mut log =
            LogThread::spawn(McapLog::create(&dropped, &meta("dropped"), &[]).unwrap()).unwrap();
        for s in &samples[..30] {
            log.write(s).unwrap();
        }
    }
    let read = read_log(&dropped).unwrap();
    assert_eq!(read.statistics.as_ref().unwrap().message_count, 301);
    assert!(read.summary.is_none());
    assert_eq!(read.topic("/joints").len(), 30);
}

#[test]
fn a_summary_from_before_qp_clarabel_reads_back_with_zero() {
    let (_, samples) = samples(0.2, 20.0);
    let mut written = summary(&samples);
    let mut json = serde_json::to_value(&written).unwrap();
    json.as_object_mut().unwrap().remove("qp_clarabel");
    let read: smm::summary::Summary = serde_json::from_value(json).unwrap();
    written.qp_clarabel = 0;
    assert_eq!(read, written);
}
