//! The task manipulability `w_T` (barrier::TaskManipulability) on the thesis model: with the
//! end effector alone it is the manipulability index (5.4); with the cart and the end
//! effector it vanishes at the wrist and elbow singularities; its gradient and curvature agree
//! with differences of `w_T` along curves; its barrier row allocates nothing.

mod common;

use nalgebra::{DMatrix, DVector};
use smm_control::barrier::{Barrier, Configuration, Exponential, TaskManipulability};
use smm_dynamics::{State, Workspace, body_jacobian, forward_kinematics, manipulability};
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
    let (model, _, _) = common::ur10e_at_rest();
    let w_t = TaskManipulability::new(&model, &[1, model.n_bodies() - 1]).unwrap();
    let d = model.dof();
    let mut rng = SplitMix64::new(11);
    let (mut worst_slope, mut worst_curvature) = (0.0_f64, 0.0_f64);
    for _ in 0..50 {
        let gamma = DVector::from_vec(random_gamma(&mut rng, d));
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
        let scale = 1.0 + h_at(0.0).abs();
        worst_slope = worst_slope.max((grad_v - slope).abs() / scale);
        worst_curvature = worst_curvature.max((c - curvature).abs() / scale);
    }
    println!("∇w_T·v: {worst_slope:.1e}, vᵀ∇²w_T v: {worst_curvature:.1e}");
    assert!(worst_slope < 1e-7, "{worst_slope:e}");
    assert!(worst_curvature < 1e-4, "{worst_curvature:e}");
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
