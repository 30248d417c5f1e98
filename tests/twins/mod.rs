//! Two descriptions of one robot compared: the largest relative difference of their dynamics
//! at random states (shared by `tests/mounts.rs` and `tests/export.rs`).

use dq::{DualQuaternion, Quaternion};
use nalgebra::{DVector, Vector3};
use smm_dynamics::{
    Input, Model, Workspace, forward_dynamics, forward_kinematics, state_from_joints,
};
use smm_testkit::SplitMix64;

/// The largest of `max |a − b| / max(‖b‖, 1e-300)` over `samples` random states and inputs
/// (base pose and velocity, `Γ`, `Γ̇`, joint actuation, base wrench), for `Γ̈`, the base's
/// dual acceleration and every body's centre of mass (inertial). The models must have the same
/// joints in the same order and the same base frame; body `i` of `a` is compared with body
/// `body_map[i]` of `b` (their axes may differ).
pub fn worst_difference(
    a: &Model,
    b: &Model,
    body_map: &[usize],
    samples: usize,
    seed: u64,
) -> f64 {
    assert_eq!(a.dof(), b.dof());
    let mut rng = SplitMix64::new(seed);
    let (mut wa, mut wb) = (Workspace::new(a), Workspace::new(b));
    let mut worst: f64 = 0.0;
    let rel = |x: &[f64], y: &[f64]| {
        let diff = x
            .iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        let norm = y.iter().map(|q| q * q).sum::<f64>().sqrt();
        diff / norm.max(1e-300)
    };
    for _ in 0..samples {
        let mut v3 = |s: f64| Vector3::new(rng.range(-s, s), rng.range(-s, s), rng.range(-s, s));
        let axis = v3(1.0);
        let pose = DualQuaternion::from_rotation_translation_reference(
            Quaternion::from_axis_angle(axis / axis.norm().max(1e-9), 2.0),
            v3(2.0),
        );
        let twist = DualQuaternion::pure(v3(1.0), v3(1.0));
        let wrench = DualQuaternion::pure(v3(10.0), v3(10.0));
        let d = a.dof();
        let gamma: Vec<f64> = (0..d).map(|_| rng.range(-1.2, 1.2)).collect();
        let rates: Vec<f64> = (0..d).map(|_| rng.range(-1.0, 1.0)).collect();
        let tau = DVector::from_fn(d, |_, _| rng.range(-10.0, 10.0));
        let (sa, sb) = (
            state_from_joints(a, &pose, &twist, &gamma, &rates),
            state_from_joints(b, &pose, &twist, &gamma, &rates),
        );
        let input = |m: &Model| {
            let mut u = Input::zero(m);
            u.joint_actuation = tau.clone();
            u.base_wrench = wrench;
            u
        };
        forward_dynamics(a, &mut wa, &sa, &input(a)).unwrap();
        forward_dynamics(b, &mut wb, &sb, &input(b)).unwrap();
        worst = worst.max(rel(wa.gamma_ddot().as_slice(), wb.gamma_ddot().as_slice()));
        worst = worst.max(rel(
            wa.y_dot(0).to_vec8().as_slice(),
            wb.y_dot(0).to_vec8().as_slice(),
        ));
        forward_kinematics(a, &mut wa, &sa);
        forward_kinematics(b, &mut wb, &sb);
        for (i, &j) in body_map.iter().enumerate() {
            let (ca, cb) = (
                wa.body_pose(i).translation_reference(),
                wb.body_pose(j).translation_reference(),
            );
            worst = worst.max(rel(ca.as_slice(), cb.as_slice()));
        }
    }
    worst
}
