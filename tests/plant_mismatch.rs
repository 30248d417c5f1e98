//! Plant and controller models that differ (`[[plant.perturbation]]`, `[control] model`): a
//! zero perturbation changes no logged number; a perturbed plant still conserves dual momentum
//! (2.71) and kinetic energy (2.72) when nothing acts on it, and dual momentum when only joint
//! torques do; its geometry is the nominal one; and the controller keeps the nominal model
//! while the plant integrates the perturbed one.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use smm::run::{RunOutput, simulate};
use smm::sample::Sample;
use smm::scenario::{Override, Scenario, load_scenario, parse_scenario_with_model};
use smm_dynamics::{State, Workspace, forward_kinematics};

fn bundled(name: &str) -> Scenario {
    load_scenario(Path::new(&format!("scenarios/{name}.toml"))).unwrap()
}

fn with(s: &Scenario, overrides: &[(&str, &str)]) -> Result<Scenario, String> {
    let overrides: Vec<Override> = overrides
        .iter()
        .map(|(k, v)| Override::parse(&format!("{k}={v}")).unwrap())
        .collect();
    s.with_overrides(&overrides).map_err(|e| e.to_string())
}

/// `s` without the QP's solve time, the one logged number that measures wall time.
fn untimed(s: &Sample) -> Sample {
    let mut s = s.clone();
    if let Some(qp) = s.qp.as_mut() {
        qp.solve_time_us = 0.0;
    }
    s
}

fn run(s: &Scenario) -> (RunOutput, Vec<Sample>) {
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
    assert!(out.error.is_none(), "{}: {:?}", s.name, out.error);
    (out, samples)
}

/// Every body's mass ×1.1 and inertia ×0.9, the two wrists' centres of mass moved, one inertia
/// made less symmetric: ±10 % errors of the kind the study samples.
const PERTURBATION: &str = r#"[
    { name = "all", body = "*", mass_scale = 1.1, inertia_scale = 0.9 },
    { body = "arm_a_wrist_3", com_offset = [0.01, -0.02, 0.03] },
    { body = 0, com_offset = [0.05, 0.0, -0.04], inertia_add = [[1, 0.5, 0], [0.5, 2, 0], [0, 0, 1]] },
    { body = "arm_b_forearm", mass_add = 0.4, com_offset = [0.0, 0.02, 0.0] },
]"#;

#[test]
fn a_zero_perturbation_changes_no_sample() {
    for name in ["tracking_cbf", "two_arm_tracking"] {
        let nominal = with(&bundled(name), &[("duration", "0.5")]).unwrap();
        let zero = with(
            &nominal,
            &[(
                "plant.perturbation",
                r#"[{ body = "*", mass_scale = 1.0, mass_add = 0.0, inertia_scale = 1.0, com_offset = [0, 0, 0] }]"#,
            )],
        )
        .unwrap();
        assert!(zero.mismatched() && !nominal.mismatched());
        let (a, b) = (run(&nominal).1, run(&zero).1);
        assert_eq!(a.len(), b.len());
        // `Sample`'s `PartialEq`: every logged number, bit for bit (NaN-free here), but the
        // QP's wall time.
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(untimed(x), untimed(y), "{name}: t = {}", x.t);
        }
    }
}

#[test]
fn the_perturbed_plant_keeps_the_nominal_geometry() {
    let s = with(
        &bundled("two_arm_tracking"),
        &[("plant.perturbation", PERTURBATION)],
    )
    .unwrap();
    let (nominal, plant) = (&s.model.model, &s.plant_model().model);
    let offsets = &s.plant.as_ref().unwrap().com_offset;
    let mut state = State::new(nominal);
    for (k, g) in state.gamma_mut().iter_mut().enumerate() {
        *g = 0.3 + 0.7 * (k as f64).sin();
    }
    let (mut wn, mut wp) = (Workspace::new(nominal), Workspace::new(plant));
    forward_kinematics(nominal, &mut wn, &state);
    let c0 = offsets[0];
    // The plant's base frame sits c₀ from the nominal one: placed there, the plant's joint
    // frames are the nominal model's, and its body frames at the points c_i of the nominal
    // body frames.
    let mut shifted = state.clone();
    let to_c0 = dq::DualQuaternion::from_rotation_translation_local(dq::Quaternion::IDENTITY, c0);
    shifted.set_q_base(&(state.q_base() * to_c0));
    forward_kinematics(plant, &mut wp, &shifted);
    for j in 0..nominal.n_joints() {
        let d = (wp.joint_frame_pose(j).to_vec8() - wn.joint_frame_pose(j).to_vec8())
            .abs()
            .max();
        assert!(d < 1e-14, "joint {j}: {d:e}");
    }
    for (i, c) in offsets.iter().enumerate() {
        let expected = wn.body_pose(i).transform_point(c);
        let got = wp.body_pose(i).translation_reference();
        assert!((got - expected).norm() < 1e-14, "body {i}");
        let (mn, mp) = (nominal.bodies()[i].mass, plant.bodies()[i].mass);
        let add = if plant.bodies()[i].name == "arm_b_forearm" {
            0.4
        } else {
            0.0
        };
        assert!((mp - (1.1 * mn + add)).abs() <= 1e-15 * mp, "body {i} mass");
    }
}

#[test]
fn the_perturbed_plant_conserves_momentum_and_energy() {
    // Free response of the two-arm spacecraft (no control, no disturbance), joints moving:
    // the tracking scenario without its `[control]` table.
    let text = std::fs::read_to_string("scenarios/two_arm_tracking.toml").unwrap();
    let (cut, log) = (text.find("[control]").unwrap(), text.find("[log]").unwrap());
    let text = format!("{}{}", &text[..cut], &text[log..]);
    let s = smm::scenario::parse_scenario(&text, "free.toml", Path::new("scenarios")).unwrap();
    let free = with(
        &s,
        &[
            ("duration", "5"),
            (
                "initial.gamma_dot",
                "[0.3, -0.2, 0.1, 0.4, 0, 0.2, -0.3, 0.1, 0.2, 0, -0.4, 0.1]",
            ),
            ("initial.base_omega", "[0.02, -0.01, 0.03]"),
            (
                "integrator",
                r#"{ method = "dopri", rtol = 1e-12, atol = 1e-20 }"#,
            ),
            ("plant.perturbation", PERTURBATION),
        ],
    );
    let free = free.unwrap();
    assert!(free.control.is_none() && free.plant.is_some());
    let (out, samples) = run(&free);
    let (de, dh) = (
        out.summary.energy_drift.unwrap(),
        out.summary.momentum_drift.unwrap(),
    );
    println!("perturbed free response: dE/E {de:.1e}, dH/|H| {dh:.1e}");
    assert!(de <= 1e-9 && dh <= 1e-9, "dE/E {de:e}, dH/|H| {dh:e}");
    // The energy and momentum are the perturbed plant's, not the nominal model's.
    let nominal = with(&free, &[("plant", "{}")]).unwrap();
    let (_, nominal_samples) = run(&with(&nominal, &[("duration", "0.01")]).unwrap());
    let e = |s: &[Sample]| s[0].kinetic_energy;
    assert!((e(&samples) - e(&nominal_samples)).abs() > 1e-3 * e(&samples));
}

#[test]
fn joint_torques_leave_the_perturbed_plants_momentum_zero() {
    // Tracking on the free-flying two-arm spacecraft with joint torques only: internal
    // forces, so the plant's dual momentum stays at its initial zero whatever the controller's
    // model thinks.
    let s = with(
        &bundled("two_arm_tracking"),
        &[
            ("duration", "3"),
            ("control.end_effector_reference.start", "0.0"),
            ("control.end_effector_reference.duration", "3.0"),
            (
                "integrator",
                r#"{ method = "dopri", rtol = 1e-11, atol = 1e-14 }"#,
            ),
            ("plant.perturbation", PERTURBATION),
        ],
    )
    .unwrap();
    let (_, samples) = run(&s);
    let largest = samples
        .iter()
        .map(|x| x.dual_momentum.iter().fold(0.0_f64, |m, v| m.max(v.abs())))
        .fold(0.0, f64::max);
    let moving = samples.iter().map(|x| x.kinetic_energy).fold(0.0, f64::max);
    println!("perturbed plant under joint torques: max |H| {largest:.1e}, max E {moving:.1e} J");
    assert!(moving > 1e-4, "the arms move: E {moving:e}");
    assert!(largest < 1e-9, "|H| {largest:e}");
}

#[test]
fn the_controller_keeps_the_nominal_model() {
    // At t = 0 the plant and the nominal model are in the same motion (at rest, same
    // geometry), so a nominal controller commands exactly what it commands without a
    // perturbation, while a controller that knew the perturbed masses commands something else;
    // the plant's reactions to the command are the perturbed model's.
    let nominal = with(&bundled("tracking_cbf"), &[("duration", "0.01")]).unwrap();
    // Not one factor for all (that scales the accelerations and keeps the reactions).
    let masses = r#"[{ body = "*", mass_scale = 1.5, inertia_scale = 1.2 }]"#;
    let perturbed = with(&nominal, &[("plant.perturbation", masses)]).unwrap();
    let informed = parse_scenario_with_model(
        &nominal.source,
        "informed.toml",
        &nominal.dir,
        perturbed.plant_model().clone(),
    )
    .unwrap();
    let first = |s: &Scenario| run(s).1.remove(0);
    let (a, b, c) = (first(&nominal), first(&perturbed), first(&informed));
    assert_eq!(a.joint_actuation, b.joint_actuation, "nominal controller");
    let differs = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
            > 1e-3 * x.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    assert!(
        differs(&a.joint_actuation, &c.joint_actuation),
        "informed controller"
    );
    assert!(differs(&a.reactions, &b.reactions), "the plant's reactions");
}

#[test]
fn a_centre_of_mass_offset_is_seen_through_the_controllers_frames() {
    // A base whose centre of mass moved: the controller, seeing the plant's state in its own
    // frames, starts from the nominal run's state and commands the nominal run's torques (to
    // rounding).
    let nominal = with(&bundled("two_arm_tracking"), &[("duration", "0.01")]).unwrap();
    let shifted = with(
        &nominal,
        &[(
            "plant.perturbation",
            r#"[{ body = "bus", com_offset = [0.1, -0.05, 0.2] }, { body = "arm_a_wrist_3", com_offset = [0, 0, 0.03] }]"#,
        )],
    )
    .unwrap();
    let (a, b) = (run(&nominal).1.remove(0), run(&shifted).1.remove(0));
    let scale = a
        .joint_actuation
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    for (x, y) in a.joint_actuation.iter().zip(&b.joint_actuation) {
        assert!((x - y).abs() <= 1e-9 * scale.max(1.0), "{x} vs {y}");
    }
    // Both tracking errors start at zero: the references hold the poses the controller sees.
    let t = b.tracking.as_ref().unwrap();
    assert!(t.position_error[0] < 1e-12 && t.position_error[1] < 1e-12);
}

#[test]
fn unphysical_perturbations_and_other_topologies_are_refused_at_their_key() {
    let s = bundled("tracking_cbf");
    let refused = |key: &str, value: &str| with(&s, &[(key, value)]).unwrap_err();
    let cases = [
        (
            "plant.perturbation",
            r#"[{ body = "wrist_3", inertia_add = [[-1, 0, 0], [0, 0, 0], [0, 0, 0]] }]"#,
            "body `wrist_3`: inertia is not positive definite",
        ),
        (
            "plant.perturbation",
            r#"[{ name = "flat", body = "forearm", inertia_add = [[0, 0, 0], [0, 0, 0], [0, 0, 5]] }]"#,
            "`plant.perturbation` `flat`: the perturbed body `forearm`",
        ),
        (
            "plant.perturbation",
            r#"[{ body = "cart", mass_add = -1e9 }]"#,
            "mass must be positive",
        ),
        (
            "plant.perturbation",
            r#"[{ body = "*", mass_scale = -1.1 }]"#,
            "`mass_scale` must be positive",
        ),
        (
            "plant.perturbation",
            r#"[{ body = "hand", mass_scale = 1.1 }]"#,
            "the model has no body `hand`",
        ),
        (
            "plant.perturbation",
            r#"[{ body = 8, mass_scale = 1.1 }]"#,
            "index 8 is out of range",
        ),
        (
            "control.model",
            "../models/two_arm_spacecraft.toml",
            "`control.model`: its bodies are",
        ),
    ];
    for (key, value, expected) in cases {
        let e = refused(key, value);
        assert!(e.contains(expected), "{key} = {value}: {e}");
        assert!(e.contains("tracking_cbf.toml"), "{e}");
    }
    // The triangle inequality: I₃ > I₁ + I₂ is refused too (above: a forearm with a huge
    // z moment).
    assert!(
        refused(
            "plant.perturbation",
            r#"[{ body = "forearm", inertia_add = [[0, 0, 0], [0, 0, 0], [0, 0, 5]] }]"#
        )
        .contains("triangle")
    );
}

#[test]
fn a_controller_model_file_drives_the_scenarios_plant() {
    // The thesis's model as the plant, its corrected twin (same bodies and joints, other
    // inertias) as the controller's model.
    let s = with(
        &bundled("tracking_cbf"),
        &[
            ("duration", "2"),
            ("control.model", "../models/ur10e_rail_corrected.toml"),
        ],
    )
    .unwrap();
    assert!(s.mismatched() && s.plant.is_none());
    assert_eq!(s.controller_model().name, "ur10e_rail_corrected");
    assert_eq!(s.plant_model().name, "ur10e_rail");
    let (out, _) = run(&s);
    assert_eq!(out.summary.outcome, "completed");
    let nominal = with(&bundled("tracking_cbf"), &[("duration", "0.01")]).unwrap();
    let informed = with(
        &nominal,
        &[("control.model", "../models/ur10e_rail_corrected.toml")],
    )
    .unwrap();
    let (a, b) = (run(&nominal).1.remove(0), run(&informed).1.remove(0));
    assert_ne!(a.joint_actuation, b.joint_actuation);
}
