//! The faithful UR10e model (`models/ur10e_rail.toml`) against the thesis's geometry: Table
//! 5.8's distances at Table 5.5's configuration, Table 5.3's attitudes at zero coordinates, and
//! the arm's lengths (Sec. 5.2; Table 4.1's a2 = 0.6127 m, a3 = 0.5716 m, Γ4 = 120°).

use std::path::Path;

use dq::Quaternion;
use nalgebra::{DVector, Vector3, Vector4};
use smm::model_file::{ModelFile, load_model};
use smm_dynamics::{State, Workspace, forward_kinematics};

/// Table 5.8 [mm], thesis data: the inertial-frame vectors from each frame origin to the next
/// along the chain o_1, 1, o_2, 2, …, 7, o_8 at the initial configuration.
const TABLE_5_8_MM: [[f64; 3]; 14] = [
    [190.045, 59.235, 45.001],    // r^I_{1/o_1}
    [-180.079, 104.3, -51.592],   // r^I_{o_2/1}
    [0.079, 39.947, 1.592],       // r^I_{2/o_2}
    [0.0, 83.39, -12.894],        // r^I_{o_3/2}
    [0.0, -1.99, -81.706],        // r^I_{3/o_3}
    [208.04, -36.683, -82.392],   // r^I_{o_4/3}
    [395.327, -69.896, 65.975],   // r^I_{4/o_4}
    [-83.06, 228.206, 62.011],    // r^I_{o_5/4}
    [-112.421, 308.875, -46.494], // r^I_{5/o_5}
    [-0.542, 1.487, -62.698],     // r^I_{o_6/5}
    [-19.097, 52.47, -15.952],    // r^I_{6/o_6}
    [-16.398, 50.235, 0.0],       // r^I_{o_7/6}
    [49.002, 28.069, 0.0],        // r^I_{7/o_7}
    [25.602, 9.318, 0.111],       // r^I_{o_8/7}
];

/// Table 5.5 [°], thesis data: the initial joint coordinates (Γ_{0,1} is the rail, 0 m).
const TABLE_5_5_DEG: [f64; 7] = [0.0, 90.0, 100.0, 120.0, 0.0, 90.0, 0.0];

/// Table 5.3, thesis data as printed (4 digits): q_{i/I} of joints 1…7 at Γ = 0, which are
/// also q_{o_{i+1}/I}.
#[allow(clippy::approx_constant)] // the printed digits, not 1/√2
const TABLE_5_3: [[f64; 4]; 7] = [
    [0.7071, 0.0, 0.7071, 0.0],
    [0.7071, -0.7071, 0.0, 0.0],
    [0.7071, 0.0, 0.7071, 0.0],
    [-0.7071, 0.0, 0.7071, 0.0],
    [0.7071, 0.0, 0.7071, 0.0],
    [0.7071, -0.7071, 0.0, 0.0],
    [0.7071, 0.0, -0.7071, 0.0],
];

/// Joints 3, 4, 5 (shoulder lift, elbow, wrist 1), whose parallel axes bound the upper arm and
/// the forearm.
const J3: usize = 2;
const J4: usize = 3;
const J5: usize = 4;

fn faithful() -> ModelFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/ur10e_rail.toml");
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn kinematics(file: &ModelFile, gamma: &[f64]) -> Workspace {
    let mut ws = Workspace::new(&file.model);
    let mut state = State::new(&file.model);
    state.gamma_mut().copy_from_slice(gamma);
    forward_kinematics(&file.model, &mut ws, &state);
    ws
}

/// Origin and Z axis (the joint axis) of joint frame `j`, in I.
fn axis(ws: &Workspace, j: usize) -> (Vector3<f64>, Vector3<f64>) {
    let pose = ws.joint_frame_pose(j);
    let z = pose.rotation().to_rotation_matrix() * Vector3::z();
    (pose.translation_reference(), z)
}

/// The component of `v` perpendicular to the unit vector `a`.
fn perpendicular(v: Vector3<f64>, a: Vector3<f64>) -> Vector3<f64> {
    v - a * v.dot(&a)
}

/// The upper arm and forearm spans: the perpendicular vectors between the parallel axis lines
/// J3–J4 and J4–J5.
fn spans(ws: &Workspace) -> (Vector3<f64>, Vector3<f64>) {
    let ((p3, a3), (p4, a4), (p5, a5)) = (axis(ws, J3), axis(ws, J4), axis(ws, J5));
    assert!(a3.cross(&a4).norm() < 1e-12 && a4.cross(&a5).norm() < 1e-12);
    (perpendicular(p4 - p3, a3), perpendicular(p5 - p4, a4))
}

#[test]
fn reference_configuration_is_table_5_5() {
    let file = faithful();
    let expected = DVector::from_iterator(7, TABLE_5_5_DEG.iter().map(|d| d.to_radians()));
    assert_eq!(file.reference_gamma, Some(expected));
}

/// Catches a wrong offset digit in the file or a wrong (5.5); not a wrong orientation, which
/// (5.5) and the forward kinematics would share (the attitude and length tests catch those).
#[test]
fn frame_origins_differ_by_table_5_8_at_the_initial_configuration() {
    let file = faithful();
    let gamma0 = file
        .reference_gamma
        .clone()
        .expect("a reference configuration");
    let ws = kinematics(&file, gamma0.as_slice());
    let mut origins = vec![ws.body_pose(0).translation_reference()];
    for j in 0..file.model.n_joints() {
        origins.push(ws.joint_frame_pose(j).translation_reference());
        origins.push(ws.body_pose(j + 1).translation_reference());
    }
    let mut worst: f64 = 0.0;
    for (k, mm) in TABLE_5_8_MM.iter().enumerate() {
        let measured = origins[k + 1] - origins[k];
        let residual = (measured - Vector3::from(*mm) * 1e-3).norm();
        assert!(residual < 1e-9, "Table 5.8 row {}: {measured:?}", k + 1);
        worst = worst.max(residual);
    }
    eprintln!("largest Table 5.8 residual: {worst:e} m");
}

#[test]
fn joint_attitudes_at_zero_are_table_5_3() {
    let file = faithful();
    let ws = kinematics(&file, &[0.0; 7]);
    let as_vec = |q: Quaternion| q.to_vector4();
    for (j, printed) in TABLE_5_3.iter().enumerate() {
        let table = Vector4::from(*printed);
        for (what, q) in [
            ("q_{i/I}", as_vec(ws.joint_frame_pose(j).rotation())),
            ("q_{o_{i+1}/I}", as_vec(ws.body_pose(j + 1).rotation())),
        ] {
            let error = (q - table).amax().min((q + table).amax());
            assert!(error < 1e-4, "joint {}: {what} = {q:?}", j + 1);
        }
    }
}

#[test]
fn upper_arm_forearm_and_elbow_angle_at_the_initial_configuration() {
    let file = faithful();
    let gamma0 = file
        .reference_gamma
        .clone()
        .expect("a reference configuration");
    let (upper, fore) = spans(&kinematics(&file, gamma0.as_slice()));
    let angle = upper.angle(&fore).to_degrees();
    eprintln!(
        "upper arm {:.6} m, forearm {:.6} m, angle {angle:.4}°",
        upper.norm(),
        fore.norm()
    );
    assert!(
        (upper.norm() - 0.6127).abs() < 1e-4,
        "upper arm {}",
        upper.norm()
    );
    assert!(
        (fore.norm() - 0.5716).abs() < 1e-4,
        "forearm {}",
        fore.norm()
    );
    assert!((angle - 120.0).abs() < 0.05, "elbow angle {angle}°");
}

#[test]
fn arm_lengths_do_not_depend_on_the_configuration() {
    let file = faithful();
    let (upper0, fore0) = spans(&kinematics(&file, &[0.0; 7]));
    // SplitMix64, so the configurations are the same on every run.
    let mut seed = 0x5EED_u64;
    let mut uniform = move || {
        seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64 * 2.0 - 1.0
    };
    for _ in 0..5 {
        let gamma: Vec<f64> = (0..7)
            .map(|j| uniform() * if j == 0 { 0.5 } else { std::f64::consts::PI })
            .collect();
        let (upper, fore) = spans(&kinematics(&file, &gamma));
        assert!((upper.norm() - upper0.norm()).abs() < 1e-12, "{gamma:?}");
        assert!((fore.norm() - fore0.norm()).abs() < 1e-12, "{gamma:?}");
        assert!((upper.norm() - 0.6127).abs() < 1e-4 && (fore.norm() - 0.5716).abs() < 1e-4);
    }
}
