//! Every bundled model in `models/` loads, and each has the topology and the geometry its
//! documentation (`docs/models.md`) claims.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};
use smm::model_file::{ModelFile, load_model};
use smm_dynamics::{JointType, Model, State, Workspace, forward_kinematics};

fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models")
}

fn load(name: &str) -> ModelFile {
    let path = models_dir().join(format!("{name}.toml"));
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn joint(model: &Model, name: &str) -> usize {
    model
        .joint_index(name)
        .unwrap_or_else(|| panic!("no joint {name}"))
}

fn body(model: &Model, name: &str) -> usize {
    model
        .body_index(name)
        .unwrap_or_else(|| panic!("no body {name}"))
}

/// Forward kinematics at zero coordinates, the base at the origin.
fn at_zero(model: &Model) -> Workspace {
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, &State::new(model));
    ws
}

/// The unit eigenvector of the smallest eigenvalue of a symmetric matrix.
fn smallest_axis(m: &Matrix3<f64>) -> Vector3<f64> {
    let eig = m.symmetric_eigen();
    eig.eigenvectors.column(eig.eigenvalues.imin()).into_owned()
}

#[test]
fn every_model_file_loads_and_is_named_after_its_file() {
    let mut count = 0;
    for entry in std::fs::read_dir(models_dir()).expect("models/ exists") {
        let path = entry.expect("a directory entry").path();
        if path.extension().is_some_and(|e| e == "toml") {
            let file = load_model(&path).unwrap_or_else(|e| panic!("{e}"));
            let stem = path.file_stem().and_then(|s| s.to_str());
            assert_eq!(Some(file.name.as_str()), stem);
            assert!(!file.description.is_empty(), "{}", path.display());
            count += 1;
        }
    }
    assert!(count >= 4, "only {count} models");
}

#[test]
fn ur10e_models_have_the_topology_of_table_3_1() {
    for name in ["ur10e_rail", "ur10e_rail_corrected"] {
        let m = load(name).model;
        assert_eq!(
            (m.n_bodies(), m.n_joints(), m.dof(), m.n_reactions()),
            (8, 7, 7, 35),
            "{name}"
        );
        assert_eq!(m.n_branches(), 1, "{name}");
        assert_eq!(m.joints()[0].kind, JointType::Prismatic);
        assert!(
            m.joints()[1..]
                .iter()
                .all(|j| j.kind == JointType::Revolute)
        );
        // Table 5.1: the guide, and the cart plus arm.
        assert_eq!(m.bodies()[0].mass, 1.02180978e12);
        assert!((m.total_mass() - m.bodies()[0].mass - 31.715).abs() < 1e-3);
    }
}

/// The inconsistency the corrected model fixes (docs/models.md): by (5.5) the upper arm's span
/// (shoulder-lift joint → its CoM → elbow joint) lies along body y, but the faithful Table 5.4
/// puts the upper arm's smallest moment along body x; wrist 3's axial moment belongs on its
/// joint axis, body z.
#[test]
fn corrected_model_aligns_inertia_axes_with_the_links() {
    let faithful = load("ur10e_rail").model;
    let corrected = load("ur10e_rail_corrected").model;
    let (lift, elbow) = (joint(&faithful, "shoulder_lift"), joint(&faithful, "elbow"));
    let span = faithful.joints()[lift].pose_child_joint.translation_local()
        + faithful.joints()[elbow]
            .pose_joint_parent
            .translation_reference();
    // Perpendicular to the joint axes (body z), the span lies along body y.
    assert!(span.y > 0.6127 && span.x.abs() < 1e-3, "span {span:?}");
    let axis = |m: &Model, b: &str| smallest_axis(&m.bodies()[body(m, b)].inertia);
    assert!(axis(&faithful, "upper_arm").x.abs() > 0.999);
    assert!(axis(&corrected, "upper_arm").y.abs() > 0.999);
    assert!(axis(&faithful, "forearm").x.abs() > 0.999);
    assert!(axis(&corrected, "forearm").y.abs() > 0.999);
    let axial = |m: &Model| m.bodies()[body(m, "wrist_3")].inertia.diagonal().imax();
    assert_eq!((axial(&faithful), axial(&corrected)), (1, 2));
}

#[test]
fn two_arm_spacecraft_has_two_mirrored_ur5_like_arms() {
    let m = load("two_arm_spacecraft").model;
    assert_eq!((m.n_bodies(), m.dof(), m.n_branches()), (13, 12, 2));
    let ws = at_zero(&m);
    let axis = |j: usize| ws.joint_frame_pose(j).rotation().to_rotation_matrix() * Vector3::z();
    let origin = |j: usize| ws.joint_frame_pose(j).translation_reference();
    let names = [
        "shoulder_pan",
        "shoulder_lift",
        "elbow",
        "wrist_1",
        "wrist_2",
        "wrist_3",
    ];
    let (x, y) = (Vector3::x(), Vector3::y());
    for (name, expected) in names.iter().zip([y, x, x, x, y, x]) {
        let a = joint(&m, &format!("arm_a_{name}"));
        let b = joint(&m, &format!("arm_b_{name}"));
        assert!((axis(a) - expected).norm() < 1e-12, "{name}: {:?}", axis(a));
        // Arm B is arm A turned by π about the bus's z.
        let turned = |v: Vector3<f64>| Vector3::new(-v.x, -v.y, v.z);
        assert!((axis(b) - turned(axis(a))).norm() < 1e-12, "{name}");
        assert!((origin(b) - turned(origin(a))).norm() < 1e-12, "{name}");
    }
    // UR5 lengths between the parallel axes: a2 = 0.425 m, a3 = 0.39225 m.
    let gap = |j: &str, k: &str| {
        let (j, k) = (joint(&m, j), joint(&m, k));
        (origin(k) - origin(j)).cross(&axis(j)).norm()
    };
    assert!((gap("arm_a_shoulder_lift", "arm_a_elbow") - 0.425).abs() < 1e-12);
    assert!((gap("arm_a_elbow", "arm_a_wrist_1") - 0.39225).abs() < 1e-12);
}

#[test]
fn scu_chain_uses_spherical_cylindrical_and_cartesian_joints() {
    let m = load("scu_chain").model;
    let kinds: Vec<JointType> = m.joints().iter().map(|j| j.kind).collect();
    for kind in [
        JointType::Spherical,
        JointType::Cylindrical,
        JointType::Cartesian,
        JointType::Revolute,
    ] {
        assert!(kinds.contains(&kind), "no {kind} joint");
    }
    assert_eq!((m.n_bodies(), m.dof(), m.n_reactions()), (5, 9, 15));
    assert_eq!(m.n_branches(), 1);
}
