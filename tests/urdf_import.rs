//! What the URDF importer makes of a URDF, checked against hand computation: fixed joints
//! merged with their inertias lumped, link frames kept, an off-Z axis turned onto the joint
//! frame's Z, limits and mimic joints kept; and the three ways in (`load_model`, a scenario's
//! `model`, `smm check`). Agreement with Pinocchio's parser is
//! `tests/python/test_urdf_pinocchio.py`.

use std::path::{Path, PathBuf};
use std::process::Command;

use dq::DualQuaternion;
use nalgebra::{Matrix3, Vector3};
use smm::model_file::{PackagePath, load_model, parse_urdf};
use smm::scenario::parse_scenario;
use smm_dynamics::{State, Workspace, forward_kinematics, state_from_joints};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `tests/urdfs/arm.urdf`: a base with a hinge about its Y axis at 0.5 m up, carrying `arm` (its CoM 0.25 m up, a
/// cylinder's inertia about a turned inertial frame) and, fixed 0.6 m up, `tcp` with 0.2 kg
/// at 0.1 m beyond it; a continuous `roll` and a mimic `slide` below.
const ARM: &str = include_str!("urdfs/arm.urdf");

fn arm() -> smm::model_file::ModelFile {
    parse_urdf(ARM, "arm.urdf", Path::new("."), &PackagePath::default()).unwrap()
}

/// The inertial pose of frame `name` at joint coordinates `gamma`, the base at the identity.
fn frame_at(file: &smm::model_file::ModelFile, name: &str, gamma: &[f64]) -> DualQuaternion {
    let model = &file.model;
    let zero = vec![0.0; model.dof()];
    let state = state_from_joints(
        model,
        &State::new(model).q_base(),
        &DualQuaternion::ZERO,
        gamma,
        &zero,
    );
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, &state);
    let base_link = file.frame(model.bodies()[0].name.as_str()).unwrap();
    // From the base link's frame, so that the base's CoM offset drops out.
    base_link.inertial_pose(&ws).conj() * file.frame(name).unwrap().inertial_pose(&ws)
}

#[test]
fn joints_and_bodies_follow_the_file_depth_first() {
    let file = arm();
    let bodies: Vec<&str> = file
        .model
        .bodies()
        .iter()
        .map(|b| b.name.as_str())
        .collect();
    let joints: Vec<&str> = file
        .model
        .joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect();
    assert_eq!(bodies, ["base", "arm", "wheel", "pad"]);
    assert_eq!(joints, ["hinge", "roll", "slide"]);
    let frames: Vec<&str> = file.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(frames, ["base", "arm", "tcp", "wheel", "pad"]);
}

#[test]
fn a_fixed_joint_lumps_its_child_and_keeps_its_frame() {
    let file = arm();
    let arm = &file.model.bodies()[1];
    assert_eq!(arm.mass, 1.2);
    // CoM: (1 · 0.25 + 0.2 · 0.7) / 1.2 up the link.
    let com = (0.25 + 0.2 * 0.7) / 1.2;
    // The inertial frame is turned by q_y(π/2): its x (0.001) lies along the link's z.
    let (d1, d2) = (0.25 - com, 0.7 - com);
    let expected = Matrix3::from_diagonal(&Vector3::new(
        0.02 + 0.0001 + d1 * d1 + 0.2 * d2 * d2,
        0.02 + 0.0001 + d1 * d1 + 0.2 * d2 * d2,
        0.001 + 0.0001,
    ));
    assert!(
        (arm.inertia - expected).abs().max() < 1e-15,
        "{}",
        arm.inertia
    );
    let tcp = file.frame("tcp").unwrap();
    assert_eq!(tcp.body, 1);
    let r = tcp.pose.translation_reference();
    assert!(
        (r - Vector3::new(0.0, 0.0, 0.6 - com)).norm() < 1e-15,
        "{r}"
    );
}

#[test]
fn an_off_z_axis_turns_the_link_about_that_axis() {
    let file = arm();
    // Hinge about base y by 0.3 rad: the tcp, 0.6 m up the arm from the hinge at 0.5 m, moves
    // to 0.5 + 0.6 (sin 0.3 x̂ + cos 0.3 ẑ).
    let pose = frame_at(&file, "tcp", &[0.3, 0.0, 0.0]);
    let expected = Vector3::new(0.6 * 0.3f64.sin(), 0.0, 0.5 + 0.6 * 0.3f64.cos());
    assert!((pose.translation_reference() - expected).norm() < 1e-15);
    // The slide along (1, 1, 0)/√2 by 0.2 m.
    let pad = frame_at(&file, "pad", &[0.0, 0.0, 0.2]);
    let s = 0.2 / 2f64.sqrt();
    assert!((pad.translation_reference() - Vector3::new(s, s, 0.0)).norm() < 1e-15);
    // The roll about −z by 0.4 rad: the wheel's x axis turns to (cos 0.4, −sin 0.4, 0).
    let wheel = frame_at(&file, "wheel", &[0.0, 0.4, 0.0]);
    let x = wheel.rotation().to_rotation_matrix() * Vector3::x();
    assert!((x - Vector3::new(0.4f64.cos(), -0.4f64.sin(), 0.0)).norm() < 1e-15);
}

#[test]
fn limits_and_mimic_joints_are_kept() {
    let file = arm();
    let hinge = file.joint_limits[0];
    assert_eq!(
        (hinge.lower, hinge.upper, hinge.velocity, hinge.effort),
        (Some(-1.0), Some(1.5), Some(2.0), Some(30.0))
    );
    // A continuous joint has no position limits, whatever its <limit> says.
    let roll = file.joint_limits[1];
    assert_eq!(
        (roll.lower, roll.upper, roll.velocity, roll.effort),
        (None, None, Some(5.0), Some(4.0))
    );
    assert_eq!(file.joint_limits[2], Default::default());
    assert_eq!(file.mimics.len(), 1);
    assert_eq!(
        (
            file.mimics[0].joint.as_str(),
            file.mimics[0].leader.as_str()
        ),
        ("slide", "hinge")
    );
    assert_eq!(file.mimics[0].multiplier, 0.5);
    assert_eq!(file.warnings.len(), 1);
    assert!(file.warnings[0].contains("joint `slide` mimics `hinge`"));
}

#[test]
fn load_model_a_scenario_and_smm_check_take_a_urdf() {
    let path = root().join("models/example-robot-data/panda.urdf");
    let file = load_model(&path).unwrap();
    assert_eq!(file.name, "panda");
    assert_eq!(file.model.dof(), 9);
    assert!(file.frame("panda_hand_tcp").is_some());

    let scenario = r#"name = "panda_free"
model = "../models/example-robot-data/panda.urdf"
duration = 0.1
[initial]
gamma_dot = [0, 0.1, 0, 0, 0, 0, 0, 0, 0]
"#;
    let s = parse_scenario(scenario, "panda_free.toml", &root().join("scenarios")).unwrap();
    assert_eq!(s.model.model.dof(), 9);

    let out = Command::new(env!("CARGO_BIN_EXE_smm"))
        .args(["check", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stdout.starts_with("model `panda`: valid\n"), "{stdout}");
    assert!(stdout.contains("panda_finger_joint2"), "{stdout}");
    assert!(
        stderr.contains("warning:") && stderr.contains("mesh file(s) not found"),
        "{stderr}"
    );
}

#[test]
fn package_path_finds_a_mesh() {
    let dir = std::env::temp_dir().join(format!("smm_urdf_packages_{}", std::process::id()));
    std::fs::create_dir_all(dir.join("tools/meshes")).unwrap();
    std::fs::write(
        dir.join("tools/meshes/tool.stl"),
        "solid tool\nendsolid tool\n",
    )
    .unwrap();
    let text = ARM.replace(
        "<link name=\"pad\">",
        "<link name=\"pad\"><visual><geometry><mesh filename=\"package://tools/meshes/tool.stl\"/></geometry></visual>",
    );
    let packages = PackagePath(vec![dir.clone()]);
    let found = parse_urdf(&text, "arm.urdf", Path::new("."), &packages).unwrap();
    assert!(
        !found.warnings.iter().any(|w| w.contains("mesh")),
        "{:?}",
        found.warnings
    );
    let missing = parse_urdf(&text, "arm.urdf", Path::new("."), &PackagePath::default()).unwrap();
    assert!(
        missing
            .warnings
            .iter()
            .any(|w| w.contains("1 mesh file(s) not found"))
    );
    let out = Command::new(env!("CARGO_BIN_EXE_smm"))
        .arg("check")
        .arg(dir.join("arm.urdf"))
        .output()
        .unwrap();
    // No such file yet: write it, then check with --package-path.
    assert!(!out.status.success());
    std::fs::write(dir.join("arm.urdf"), &text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_smm"))
        .arg("check")
        .arg(dir.join("arm.urdf"))
        .arg("--package-path")
        .arg(&dir)
        .env_remove("SMM_PACKAGE_PATH")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("mesh file(s)"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn visuals_are_kept_on_their_bodies_and_drawn_in_the_scene() {
    let text = ARM
        .replace(
            "<link name=\"tcp\">",
            "<link name=\"tcp\"><visual><origin xyz=\"0 0 0.05\"/><geometry><box size=\"0.1 0.2 0.3\"/></geometry><material name=\"red\"/></visual>",
        )
        .replace(
            "<link name=\"wheel\">",
            "<link name=\"wheel\"><visual><geometry><cylinder radius=\"0.05\" length=\"0.02\"/></geometry><material name=\"m\"><color rgba=\"0 0 1 1\"/></material></visual><visual><geometry><mesh filename=\"package://nowhere/w.stl\" scale=\"2 2 2\"/></geometry></visual>",
        )
        .replace(
            "<robot name=\"arm\">",
            "<robot name=\"arm\">\n  <material name=\"red\"><color rgba=\"1 0 0 1\"/></material>",
        );
    let file = parse_urdf(&text, "arm.urdf", Path::new("."), &PackagePath::default()).unwrap();
    assert_eq!(file.visuals.len(), 3);
    let (tcp_box, wheel, mesh) = (&file.visuals[0], &file.visuals[1], &file.visuals[2]);
    // The tcp's box sits on the arm body (merged), at the tcp frame + 0.05 m.
    assert_eq!(file.model.bodies()[tcp_box.body].name, "arm");
    let expected =
        file.frame("tcp").unwrap().pose.translation_reference() + Vector3::new(0.0, 0.0, 0.05);
    assert!((tcp_box.pose.translation_reference() - expected).norm() < 1e-15);
    assert_eq!(tcp_box.shape, smm::model_file::Shape::Box([0.1, 0.2, 0.3]));
    assert_eq!(tcp_box.color, Some([1.0, 0.0, 0.0, 1.0]));
    assert_eq!(wheel.color, Some([0.0, 0.0, 1.0, 1.0]));
    assert_eq!(
        mesh.shape,
        smm::model_file::Shape::Mesh {
            url: "package://nowhere/w.stl".into(),
            scale: [2.0; 3]
        }
    );

    // In a log: the arm's entity draws the box, the wheel's its cylinder and mesh, the others
    // their equivalent-inertia boxes.
    let path = std::env::temp_dir().join(format!("smm_visuals_{}.mcap", std::process::id()));
    let meta = smm::log::LogMeta {
        scenario_name: "visuals",
        scenario_origin: "test",
        scenario_text: "",
        model: &file.model,
        visuals: &file.visuals,
        smm_version: "0",
    };
    let mut log = smm::log::McapLog::create(&path, &meta, &[]).unwrap();
    log.finish(&Default::default()).unwrap();
    let read = smm::log::read_log(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    let (_, scene) = &read.topic("/scene")[0];
    let entity = |id: &str| {
        scene["entities"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["id"] == id)
            .unwrap()
            .clone()
    };
    let count = |e: &serde_json::Value, list: &str| e[list].as_array().unwrap().len();
    let arm = entity("arm");
    assert_eq!((count(&arm, "cubes"), count(&arm, "cylinders")), (1, 0));
    assert_eq!(arm["cubes"][0]["size"]["z"], 0.3);
    assert_eq!(arm["cubes"][0]["color"]["r"], 1.0);
    let wheel = entity("wheel");
    assert_eq!(
        (count(&wheel, "cylinders"), count(&wheel, "models")),
        (1, 1)
    );
    assert_eq!(wheel["cylinders"][0]["size"]["x"], 0.1);
    assert_eq!(wheel["models"][0]["url"], "package://nowhere/w.stl");
    let base = entity("base");
    // The base carries the hinge (0.5 m up) and the slide (at its CoM: no cylinder).
    assert_eq!((count(&base, "cubes"), count(&base, "cylinders")), (1, 1));
}
