//! `smm export`: every bundled model written as URDF and read back is the same model (the same
//! joints in the same order, the same dynamics to 1e-12), S, C and U joints included through
//! their chains of single-axis joints; and the command itself.

mod twins;

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::{Matrix3, Vector3};
use smm::model_file::{ModelFile, PackagePath, Shape, load_model, parse_urdf, to_urdf};
use smm_dynamics::{State, Workspace, forward_kinematics};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn bundled() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.push(root().join("models/example-robot-data/panda.urdf"));
    paths.sort();
    paths
}

#[test]
fn every_bundled_model_survives_the_round_trip() {
    let paths = bundled();
    assert!(paths.len() >= 6);
    for path in paths {
        let original = load_model(&path).unwrap();
        let text = to_urdf(&original);
        let back = parse_urdf(
            &text,
            "export.urdf",
            Path::new("."),
            &PackagePath::default(),
        )
        .unwrap_or_else(|e| panic!("{}: {e}\n{text}", path.display()));
        let (a, b) = (&original.model, &back.model);
        let names = |m: &smm_dynamics::Model| -> Vec<(String, &'static str)> {
            m.joints()
                .iter()
                .map(|j| (j.name.clone(), j.kind.letter()))
                .collect()
        };
        assert_eq!(names(a), names(b), "{}", path.display());
        let map: Vec<usize> = a
            .bodies()
            .iter()
            .map(|body| b.body_index(&body.name).unwrap())
            .collect();
        assert_eq!(a.total_mass(), b.total_mass());
        let worst = twins::worst_difference(a, b, &map, 100, 9);
        println!("{}: round trip differs by {worst:.1e}", path.display());
        assert!(worst < 1e-12, "{}: {worst:e}", path.display());
        // Limits and frames come back.
        assert_eq!(
            original.joint_limits,
            back.joint_limits,
            "{}",
            path.display()
        );
        for frame in &original.frames {
            let again = back.frame(&frame.name).unwrap();
            assert_eq!(a.bodies()[frame.body].name, b.bodies()[again.body].name);
        }
        // Mimic joints keep their <mimic> (the Panda's second finger), independent again.
        assert_eq!(original.mimics, back.mimics, "{}", path.display());
    }
}

/// A coupled model's export: the `<mimic>` is written, and the URDF mounted back with
/// `mimic = "coupled"` has the same coupling.
#[test]
fn a_coupling_is_exported_as_its_mimic() {
    let urdf = root().join("models/example-robot-data/panda.urdf");
    let text = format!(
        "name = \"p\"\n[[body]]\nname = \"bus\"\nmass = 300.0\n\
         inertia = [[50, 0, 0], [0, 50, 0], [0, 0, 50]]\n[[mount]]\nurdf = \"{}\"\n\
         body = \"bus\"\nmimic = \"coupled\"\n",
        urdf.display()
    );
    let coupled = smm::model_file::parse_model(&text, "p.toml").unwrap();
    let exported = to_urdf(&coupled);
    assert!(
        exported.contains("<mimic joint=\"panda_finger_joint1\" multiplier=\"1\" offset=\"0\"/>"),
        "{exported}"
    );
    let dir = std::env::temp_dir().join(format!("smm_export_mimic_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("p.urdf"), &exported).unwrap();
    let again = text.replace(&urdf.display().to_string(), "p.urdf");
    let back = smm::model_file::parse_model(&again, dir.join("p.toml").to_str().unwrap()).unwrap();
    let names = |f: &ModelFile| -> Vec<(String, String, f64, f64)> {
        let joints = f.model.joints();
        f.model
            .couplings()
            .iter()
            .map(|c| {
                let (a, b) = (&joints[c.follower].name, &joints[c.leader].name);
                (a.clone(), b.clone(), c.multiplier, c.offset)
            })
            .collect()
    };
    assert_eq!(names(&coupled), names(&back));
    assert_eq!(names(&back).len(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A visual's body name, inertial rotation and position, shape and colour.
type Placed = (String, Matrix3<f64>, Vector3<f64>, Shape, Option<[f64; 4]>);

/// Each visual's placement in the inertial frame at `gamma` (base at rest at the identity), by
/// its body's name: `(body, rotation matrix, translation, shape, colour)` — the frame in which
/// a round trip must keep them (the importer may turn a body's frame: its axes are the link's).
fn placed_visuals(file: &ModelFile, gamma: &[f64]) -> Vec<Placed> {
    let model = &file.model;
    let mut state = State::new(model);
    state.gamma_mut().copy_from_slice(gamma);
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, &state);
    let mut out: Vec<_> = file
        .visuals
        .iter()
        .map(|v| {
            let pose = ws.body_pose(v.body) * v.pose;
            (
                model.bodies()[v.body].name.clone(),
                pose.rotation().to_rotation_matrix(),
                pose.translation_reference(),
                v.shape.clone(),
                v.color,
            )
        })
        .collect();
    // By body, in file order within each (the export groups them so).
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn the_round_trip_keeps_the_visuals() {
    let (mut drawn, mut worst) = (Vec::new(), 0.0_f64);
    let urdfs = ["baxter.urdf", "ur10_robot.urdf"]
        .map(|n| root().join("models/example-robot-data").join(n));
    for path in bundled().into_iter().chain(urdfs) {
        let original = load_model(&path).unwrap();
        let text = to_urdf(&original);
        let back = parse_urdf(
            &text,
            "export.urdf",
            Path::new("."),
            &PackagePath::default(),
        )
        .unwrap();
        let gamma: Vec<f64> = (0..original.model.dof())
            .map(|k| 0.3 * (k as f64 + 1.0).sin())
            .collect();
        let (a, b) = (
            placed_visuals(&original, &gamma),
            placed_visuals(&back, &gamma),
        );
        assert_eq!(a.len(), b.len(), "{}", path.display());
        for (va, vb) in a.iter().zip(&b) {
            assert_eq!(
                (&va.0, &va.3, va.4),
                (&vb.0, &vb.3, vb.4),
                "{}",
                path.display()
            );
            let gap = (va.1 - vb.1).abs().max() + (va.2 - vb.2).abs().max();
            // Poses pass through the URDF's printed rpy angles, joint after joint: Baxter's
            // fingertips, a dozen joints out, come back within 2e-11.
            assert!(gap < 1e-10, "{}: {} moved by {gap:e}", path.display(), va.0);
            worst = worst.max(gap);
        }
        drawn.extend(a.into_iter().map(|v| v.3));
    }
    // Boxes, cylinders, spheres and meshes all went through (Baxter has each).
    println!("{} visuals kept, placed within {worst:e}", drawn.len());
    assert!(drawn.iter().any(|s| matches!(s, Shape::Box(_))));
    assert!(drawn.iter().any(|s| matches!(s, Shape::Cylinder { .. })));
    assert!(drawn.iter().any(|s| matches!(s, Shape::Sphere(_))));
    assert!(drawn.iter().any(|s| matches!(s, Shape::Mesh { .. })));
}

#[test]
fn the_round_trip_notices_a_wrong_export() {
    // The check above is not vacuous: a model exported with one inertia changed differs.
    let original = load_model(&root().join("models/scu_chain.toml")).unwrap();
    let text = to_urdf(&original).replacen("<mass value=\"200\"/>", "<mass value=\"201\"/>", 1);
    let back = parse_urdf(&text, "x.urdf", Path::new("."), &PackagePath::default()).unwrap();
    let map: Vec<usize> = (0..original.model.n_bodies()).collect();
    let worst = twins::worst_difference(&original.model, &back.model, &map, 20, 9);
    assert!(worst > 1e-6, "{worst:e}");
}

#[test]
fn smm_export_writes_a_urdf_and_keeps_an_existing_file() {
    let dir = std::env::temp_dir().join(format!("smm_export_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("two_arm.urdf");
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_smm"))
            .arg("export")
            .arg(root().join("models/two_arm_spacecraft.toml"))
            .arg("-o")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    let first = run(&[]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(String::from_utf8_lossy(&first.stdout).contains("13 links, 12 moving joints"));
    let back = load_model(&out).unwrap();
    assert_eq!(back.model.dof(), 12);
    let again = run(&[]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("exists; pass --force"));
    assert!(run(&["--force"]).status.success());
    let _ = std::fs::remove_dir_all(&dir);
}
