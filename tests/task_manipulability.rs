//! The task manipulability `w_T` (barrier::TaskManipulability) on the thesis model: with the
//! end effector alone it is the manipulability index (5.4); with the cart and the end
//! effector it vanishes at the wrist and elbow singularities; its gradient and curvature agree
//! with differences of `w_T` along curves (on `scu_chain` too, where a spherical joint makes the
//! curvature a difference of the gradient); its analytic gradient agrees with central
//! differences of `w_T` on the thesis model and on `scu_chain` (S, C and U joints), and the Lie
//! bracket it rests on with differences of the body Jacobian; its barrier row allocates
//! nothing.

mod common;

use std::path::Path;

use nalgebra::{DMatrix, DVector, Vector3};
use smm::model_file::load_model;
use smm_control::barrier::{Barrier, Configuration, Exponential, TaskManipulability};
use smm_dynamics::{Model, State, Workspace, body_jacobian, forward_kinematics, manipulability};
use smm_testkit::{SplitMix64, allocations_in};

#[global_allocator]
static GLOBAL: smm_testkit::Counting = smm_testkit::Counting;

fn random_gamma(rng: &mut SplitMix64, d: usize) -> Vec<f64> {
    (0..d)
        .map(|k| {
            if k == 0 {
                rng.range(-0.5, 0.5)
            } else {
                rng.range(-3.0, 3.0)
            }
        })
        .collect()
}

#[test]
fn end_effector_alone_is_the_manipulability_index() {
    let (model, _, _) = common::ur10e_at_rest();
    let hand = model.n_bodies() - 1;
    let w_t = TaskManipulability::new(&model, &[hand]).unwrap();
    let mut ws = Workspace::new(&model);
    let mut state = State::new(&model);
    let mut jac = DMatrix::zeros(8, model.dof());
    let mut rng = SplitMix64::new(5);
    let mut worst = 0.0_f64;
    for _ in 0..200 {
        let gamma = random_gamma(&mut rng, model.dof());
        state.gamma_mut().copy_from_slice(&gamma);
        forward_kinematics(&model, &mut ws, &state);
        body_jacobian(&model, &ws, &gamma, hand, &mut jac);
        let w = manipulability(&jac);
        worst = worst.max((w_t.h(&gamma) - w).abs() / w.max(1e-3));
    }
    println!("w_T([hand]) vs (5.4): max relative difference {worst:.1e}");
    assert!(worst < 1e-10, "{worst:e}");
}

#[test]
fn cart_and_hand_vanish_at_the_wrist_and_elbow_singularities() {
    let (model, gamma0, _) = common::ur10e_at_rest();
    let w_t = TaskManipulability::new(&model, &[1, model.n_bodies() - 1]).unwrap();
    let at = |k: usize, value: f64| {
        let mut g = gamma0.clone();
        g[k] = value;
        w_t.h(g.as_slice())
    };
    let w0 = w_t.h(gamma0.as_slice());
    // Zero to the floor of √det in floating point (√(1e-16 · scale) ≈ 1e-8). Γ[5] = θ5
    // (wrist 2) at 0 and π.
    for value in [0.0, std::f64::consts::PI] {
        let w = at(5, value);
        println!("w_T with Γ[5] = {value:.3}: {w:.1e} (at Γ0: {w0:.3e})");
        assert!(w < 1e-6 * w0, "Γ[5] = {value}: {w:e}");
    }
    // Γ[3] = θ3 (elbow): the model's CAD offsets (Table 5.8) put the straight arm a little off
    // θ3 = 0, where the thesis's h_e = sin²θ3 vanishes. Find the zero of w_T nearby by golden
    // section.
    let (mut lo, mut hi) = (-0.05, 0.05);
    let phi = 0.5 * (5.0_f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (a, b) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
        if at(3, a) < at(3, b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    let straight = 0.5 * (lo + hi);
    println!(
        "w_T with Γ[3] = 0: {:.1e}; its zero at Γ[3] = {straight:.3e} rad: {:.1e}",
        at(3, 0.0),
        at(3, straight)
    );
    assert!(at(3, straight) < 1e-6 * w0);
    assert!(straight.abs() < 1e-2 && at(3, 0.0) < 1e-2 * w0);
    assert!(w0 > 0.05);
}

#[test]
fn gradient_and_curvature_agree_with_differences_along_curves() {
    let (ur10e, _, _) = common::ur10e_at_rest();
    let cu = cylindrical_and_cartesian_chain();
    let cases = [
        (&ur10e, vec![1, ur10e.n_bodies() - 1]),
        (&cu, vec![cu.n_bodies() - 1]),
        (&cu, vec![2, cu.n_bodies() - 1]),
    ];
    for (model, bodies) in cases {
        let d = model.dof();
        curvature_agrees_with_differences(model, &bodies, |rng| random_gamma(rng, d), 1e-7);
    }
}

/// With a spherical joint on the tracked body's path the curvature is a forward difference of
/// the analytic gradient (`CURVATURE_STEP`), of the accuracy its doc gives (≈ 4e-6 relative to
/// 1 + w_T).
#[test]
fn curvature_with_a_spherical_joint_agrees_with_differences() {
    let model = load_model(Path::new("models/scu_chain.toml"))
        .expect("scu_chain loads")
        .model;
    let d = model.dof();
    // The S joint's θ (Γ[1]) away from the gimbal lock at ±π/2.
    let gamma = |rng: &mut SplitMix64| -> Vec<f64> {
        (0..d)
            .map(|k| rng.range(-1.5, 1.5) * if k == 1 { 0.8 } else { 1.0 })
            .collect()
    };
    for bodies in [vec![4], vec![3]] {
        curvature_agrees_with_differences(&model, &bodies, gamma, 1e-5);
    }
}

/// `w_T`'s slope and curvature along 50 random curves from Γ drawn by `gamma_of` against
/// differences of `w_T`, and the curvature against differences of the analytic gradient, to
/// `central_bound`.
fn curvature_agrees_with_differences(
    model: &Model,
    bodies: &[usize],
    mut gamma_of: impl FnMut(&mut SplitMix64) -> Vec<f64>,
    central_bound: f64,
) {
    let w_t = TaskManipulability::new(model, bodies).unwrap();
    let d = model.dof();
    let mut rng = SplitMix64::new(11);
    let (mut worst_slope, mut worst_curvature, mut worst_central) = (0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..50 {
        let gamma = DVector::from_vec(gamma_of(&mut rng));
        let v = DVector::from_fn(d, |_, _| rng.range(-1.0, 1.0));
        let h_at = |s: f64| w_t.h((&gamma + &v * s).as_slice());
        // Richardson-extrapolated first and second differences with a larger step than the
        // configuration's own (1e-6 and 1e-4).
        let s = 2e-3;
        let d1 = |s: f64| (h_at(s) - h_at(-s)) / (2.0 * s);
        let d2 = |s: f64| (h_at(s) - 2.0 * h_at(0.0) + h_at(-s)) / (s * s);
        let slope = (4.0 * d1(s / 2.0) - d1(s)) / 3.0;
        let curvature = (4.0 * d2(s / 2.0) - d2(s)) / 3.0;
        let mut grad_v = 0.0;
        w_t.gradient(gamma.as_slice(), &mut |k, g| grad_v += g * v[k]);
        let c = w_t.curvature(gamma.as_slice(), v.as_slice());
        // A sharper reference for the curvature: Richardson-extrapolated central differences
        // of the analytic gradient along v (steps 1e-3 and 5e-4: truncation ≈ 1e-13 · ∂⁵w_T,
        // round-off ≈ 1e-10 / 5e-4 where w_T is small), against which the closed form shows
        // only round-off (a forward difference of the gradient, as the spherical joints' path
        // takes, is 4e-6 off).
        let slope_at = |s: f64| {
            let mut g = 0.0;
            w_t.gradient((&gamma + &v * s).as_slice(), &mut |k, d| g += d * v[k]);
            g
        };
        let central_at = |h: f64| (slope_at(h) - slope_at(-h)) / (2.0 * h);
        let central = (4.0 * central_at(5e-4) - central_at(1e-3)) / 3.0;
        let scale = 1.0 + h_at(0.0).abs();
        worst_slope = worst_slope.max((grad_v - slope).abs() / scale);
        worst_curvature = worst_curvature.max((c - curvature).abs() / scale);
        worst_central = worst_central.max((c - central).abs() / scale);
    }
    println!(
        "bodies {bodies:?} (D = {d}): ∇w_T·v: {worst_slope:.1e}, vᵀ∇²w_T v: {worst_curvature:.1e} (against the central \
         differences of the gradient: {worst_central:.1e})"
    );
    assert!(worst_slope < 1e-7, "{worst_slope:e}");
    assert!(worst_curvature < 1e-4, "{worst_curvature:e}");
    assert!(worst_central < central_bound, "{worst_central:e}");
}

/// A chain of R, C, U, R and R joints (no S, whose columns depend on their own angles) in
/// tilted, offset frames: the closed-form curvature's joint types beyond the thesis's R and P.
/// The hand alone has more columns than rows (`G = J Jᵀ`); the hand and body 2 stacked, more
/// rows than columns (`G = Jᵀ J`).
fn cylindrical_and_cartesian_chain() -> Model {
    use dq::Quaternion;
    use smm_dynamics::{Body, JointSpec, JointType, ModelBuilder};
    let kinds = [
        JointType::Revolute,
        JointType::Cylindrical,
        JointType::Cartesian,
        JointType::Revolute,
        JointType::Revolute,
    ];
    let tilt =
        |k: f64| Quaternion::from_axis_angle(Vector3::new(1.0, k, -0.5).normalize(), 0.4 * k);
    let mut b = ModelBuilder::new();
    b.body(Body {
        name: "b0".into(),
        mass: 100.0,
        inertia: nalgebra::Matrix3::identity() * 20.0,
    });
    for (k, kind) in kinds.into_iter().enumerate() {
        let x = k as f64 + 1.0;
        b.body(Body {
            name: format!("b{}", k + 1),
            mass: 2.0 + x,
            inertia: nalgebra::Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.15)) * x,
        });
        b.joint(JointSpec {
            name: format!("j{}", k + 1),
            kind,
            parent: format!("b{k}"),
            child: format!("b{}", k + 1),
            q_joint_parent: tilt(x),
            r_joint_parent: Vector3::new(0.3, -0.1 * x, 0.2),
            q_child_joint: tilt(-0.5 * x),
            r_child_joint: Vector3::new(0.05 * x, 0.25, -0.1),
        });
    }
    b.build().expect("the chain is valid")
}

#[test]
fn refuses_empty_or_unknown_bodies() {
    let (model, _, _) = common::ur10e_at_rest();
    assert!(TaskManipulability::new(&model, &[]).is_err());
    let err = TaskManipulability::new(&model, &[model.n_bodies()]).unwrap_err();
    assert!(err.to_string().contains("no such body"), "{err}");
}

#[test]
fn barrier_row_does_not_allocate() {
    let (model, gamma0, _) = common::ur10e_at_rest();
    let d = model.dof();
    let w_t = TaskManipulability::new(&model, &[1, model.n_bodies() - 1]).unwrap();
    let barrier = Exponential::critically_damped(w_t, 5e-3, 2.0).unwrap();
    let gamma_dot = vec![0.1; d];
    let drift = vec![0.0; d];
    let input_map = DMatrix::<f64>::identity(d, d);
    let mut row = DMatrix::zeros(1, d);
    let mut write = || {
        barrier
            .write_row(
                gamma0.as_slice(),
                &gamma_dot,
                &drift,
                input_map.as_view(),
                row.row_mut(0),
            )
            .unwrap()
    };
    write();
    assert_eq!(allocations_in(|| assert!(write().is_finite())), 0);
}

/// The largest difference, over `configurations` random Γ, between the analytic gradient of
/// `w_T(bodies)` and a Richardson-extrapolated central difference of `w_T` (steps 1e-3 and
/// 5e-4, error O(h⁴) ≈ 1e-12), relative to the gradient's largest component.
fn worst_gradient_error(
    model: &Model,
    bodies: &[usize],
    configurations: usize,
    gamma_of: &mut dyn FnMut() -> Vec<f64>,
) -> (f64, f64) {
    let w_t = TaskManipulability::new(model, bodies).unwrap();
    let d = model.dof();
    let (mut worst, mut smallest_w) = (0.0_f64, f64::INFINITY);
    for _ in 0..configurations {
        let gamma = gamma_of();
        let mut analytic = vec![0.0; d];
        w_t.gradient(&gamma, &mut |k, g| analytic[k] = g);
        let w = w_t.h(&gamma);
        smallest_w = smallest_w.min(w);
        let mut difference = vec![0.0; d];
        for (k, out) in difference.iter_mut().enumerate() {
            let d1 = |s: f64| {
                let (mut up, mut down) = (gamma.clone(), gamma.clone());
                up[k] += s;
                down[k] -= s;
                (w_t.h(&up) - w_t.h(&down)) / (2.0 * s)
            };
            *out = (4.0 * d1(5e-4) - d1(1e-3)) / 3.0;
        }
        let scale = analytic.iter().fold(0.0_f64, |m, g| m.max(g.abs()));
        let error = analytic
            .iter()
            .zip(&difference)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        worst = worst.max(error / scale);
    }
    (worst, smallest_w)
}

#[test]
fn analytic_gradient_matches_central_differences_on_the_thesis_model() {
    let (model, _, _) = common::ur10e_at_rest();
    let hand = model.n_bodies() - 1;
    let mut rng = SplitMix64::new(23);
    for bodies in [vec![1, hand], vec![hand]] {
        let (worst, smallest_w) =
            worst_gradient_error(&model, &bodies, 200, &mut || random_gamma(&mut rng, 7));
        println!(
            "bodies {bodies:?}: ∇w_T vs central differences over 200 Γ: max relative \
             difference {worst:.1e} (smallest w_T {smallest_w:.1e})"
        );
        assert!(worst < 1e-8, "{bodies:?}: {worst:e}");
    }
}

#[test]
fn analytic_gradient_matches_central_differences_with_s_c_and_u_joints() {
    let model = load_model(Path::new("models/scu_chain.toml"))
        .expect("scu_chain loads")
        .model;
    // Tool and carriage alone: stacks of two bodies are singular everywhere on this model
    // (the telescope's axis passes through the shoulder's centre, so the two joints share a
    // rotation and J_T has rank 8 < D = 9).
    let (carriage, tool) = (3, 4);
    let d = model.dof();
    let mut rng = SplitMix64::new(29);
    for bodies in [vec![tool], vec![carriage]] {
        // The S joint's θ (Γ[1]) away from the gimbal lock at ±π/2.
        let mut gamma_of = || -> Vec<f64> {
            (0..d)
                .map(|k| {
                    if k == 1 {
                        rng.range(-1.2, 1.2)
                    } else {
                        rng.range(-1.5, 1.5)
                    }
                })
                .collect()
        };
        let (worst, smallest_w) = worst_gradient_error(&model, &bodies, 200, &mut gamma_of);
        println!(
            "scu_chain, bodies {bodies:?}: ∇w_T vs central differences over 200 Γ: max \
             relative difference {worst:.1e} (smallest w_T {smallest_w:.1e})"
        );
        assert!(worst < 1e-8, "{bodies:?}: {worst:e}");
    }
}

/// The identity the analytic gradient rests on, checked on the body Jacobian itself: for
/// joints n < m on the path (1-DOF, the thesis model), `∂J_n/∂Γ_m = [J_n, J_m]` with
/// `[(ω, v), (ω', v')] = (ω × ω', ω × v' + v × ω')`, and `∂J_n/∂Γ_m = 0` for m ≤ n.
#[test]
fn body_jacobian_columns_differentiate_to_lie_brackets() {
    let (model, _, _) = common::ur10e_at_rest();
    let hand = model.n_bodies() - 1;
    let d = model.dof();
    let mut ws = Workspace::new(&model);
    let mut state = State::new(&model);
    let mut jacobian_at = |gamma: &[f64]| {
        let mut jac = DMatrix::zeros(8, d);
        state.gamma_mut().copy_from_slice(gamma);
        forward_kinematics(&model, &mut ws, &state);
        body_jacobian(&model, &ws, gamma, hand, &mut jac);
        jac
    };
    let split = |j: &DMatrix<f64>, c: usize| {
        (
            Vector3::new(j[(1, c)], j[(2, c)], j[(3, c)]),
            Vector3::new(j[(5, c)], j[(6, c)], j[(7, c)]),
        )
    };
    let mut rng = SplitMix64::new(31);
    let (mut worst, mut worst_opposite) = (0.0_f64, f64::INFINITY);
    for _ in 0..20 {
        let gamma = random_gamma(&mut rng, d);
        let jac = jacobian_at(&gamma);
        for m in 0..d {
            let step = 1e-6;
            let (mut up, mut down) = (gamma.clone(), gamma.clone());
            up[m] += step;
            down[m] -= step;
            let derivative = (jacobian_at(&up) - jacobian_at(&down)) / (2.0 * step);
            for n in 0..d {
                let (w_n, v_n) = split(&jac, n);
                let (w_m, v_m) = split(&jac, m);
                let bracket = if n < m {
                    (w_n.cross(&w_m), w_n.cross(&v_m) + v_n.cross(&w_m))
                } else {
                    (Vector3::zeros(), Vector3::zeros())
                };
                let (dw, dv) = split(&derivative, n);
                worst = worst.max((dw - bracket.0).norm().max((dv - bracket.1).norm()));
                if n < m && (bracket.0.norm() + bracket.1.norm()) > 1e-3 {
                    // The other sign, [J_m, J_n], is far off.
                    let opposite = (dw + bracket.0).norm() + (dv + bracket.1).norm();
                    worst_opposite = worst_opposite.min(opposite);
                }
            }
        }
    }
    println!(
        "∂J_n/∂Γ_m vs [J_n, J_m]: max difference {worst:.1e}; with the opposite sign: at least \
         {worst_opposite:.1e}"
    );
    assert!(worst < 1e-8, "{worst:e}");
    assert!(worst_opposite > 1e-3, "{worst_opposite:e}");
}
