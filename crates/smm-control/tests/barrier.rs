//! Configuration barriers (Sec. 4.3.3): the QP rows against finite differences of the barrier
//! conditions (4.38)–(4.44) and of the exponential CBF; the reciprocal condition's creep toward
//! the boundary (`docs/thesis-errata.md`) on a double integrator with these rows and an exact
//! 1-D QP; the wrist functions at θ = 0 and θ = π (4.34); errors; no allocation.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use smm_control::barrier::{
    Barrier, BarrierError, Configuration, Exponential, FnConfiguration, JointFunction, Reciprocal,
    ReciprocalGains,
};
use smm_control::thesis;
use smm_control::{ActiveSetSolver, DenseQp, QpSource};
use smm_testkit::{SplitMix64, allocations_in};

#[global_allocator]
static GLOBAL: smm_testkit::Counting = smm_testkit::Counting;

/// The shared seeded generator.
struct Rng(SplitMix64);

impl Rng {
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.range(lo, hi)
    }
}

/// A configuration function of two coordinates, `h = sin²(Γ_i − Γ_j)`, written here to test
/// the gradient and curvature paths of more than one coordinate.
struct Difference {
    coords: [usize; 2],
}

impl Configuration for Difference {
    fn coordinates(&self) -> &[usize] {
        &self.coords
    }
    fn h(&self, gamma: &[f64]) -> f64 {
        (gamma[self.coords[0]] - gamma[self.coords[1]])
            .sin()
            .powi(2)
    }
    fn gradient(&self, gamma: &[f64], f: &mut dyn FnMut(usize, f64)) {
        let g = (2.0 * (gamma[self.coords[0]] - gamma[self.coords[1]])).sin();
        f(self.coords[0], g);
        f(self.coords[1], -g);
    }
    fn curvature(&self, gamma: &[f64], v: &[f64]) -> f64 {
        let c = 2.0 * (2.0 * (gamma[self.coords[0]] - gamma[self.coords[1]])).cos();
        c * (v[self.coords[0]] - v[self.coords[1]]).powi(2)
    }
}

/// A named configuration function and its closed form.
type Case = (&'static str, Box<dyn Configuration>, fn(&[f64]) -> f64);

/// Every configuration function under test, each with an h that this file evaluates on its
/// own from the closed form (not through the crate).
fn configurations() -> Vec<Case> {
    vec![
        (
            "elbow sin²θ₃",
            Box::new(JointFunction::elbow(thesis::ELBOW_COORDINATE)),
            |g| g[3].sin().powi(2),
        ),
        (
            "thesis wrist sin²(θ₅/2)",
            Box::new(JointFunction::thesis_wrist(thesis::WRIST_COORDINATE)),
            |g| (g[5] / 2.0).sin().powi(2),
        ),
        (
            "wrist sin²θ₅",
            Box::new(JointFunction::wrist(thesis::WRIST_COORDINATE)),
            |g| g[5].sin().powi(2),
        ),
        (
            "distance |θ₅ − kπ| from the singular angles",
            Box::new(JointFunction::singular_distance(thesis::WRIST_COORDINATE)),
            |g| {
                let r = g[5].rem_euclid(PI);
                r.min(PI - r)
            },
        ),
        (
            "limits on Γ[1]",
            Box::new(JointFunction::limits(1, -2.5, 2.0).unwrap()),
            |g| (g[1] + 2.5) * (2.0 - g[1]),
        ),
        (
            "closure 1 − cos Γ[2]",
            Box::new(FnConfiguration::new(2, |t: f64| {
                [1.0 - t.cos(), t.sin(), t.cos()]
            })),
            |g| 1.0 - g[2].cos(),
        ),
        (
            "two coordinates sin²(Γ[2] − Γ[4])",
            Box::new(Difference { coords: [2, 4] }),
            |g| (g[2] - g[4]).sin().powi(2),
        ),
    ]
}

/// A random state, drift, input map and input: D = 7 joint coordinates, m = 8 inputs.
struct Instance {
    gamma: Vec<f64>,
    gamma_dot: Vec<f64>,
    drift: Vec<f64>,
    input_map: DMatrix<f64>,
    u: DVector<f64>,
}

impl Instance {
    fn random(rng: &mut Rng) -> Self {
        let (d, m) = (7, 8);
        let mut v = |n: usize, s: f64| (0..n).map(|_| rng.range(-s, s)).collect::<Vec<_>>();
        let gamma = v(d, 1.8);
        let gamma_dot = v(d, 2.0);
        let drift = v(d, 3.0);
        let input_map = DMatrix::from_vec(d, m, v(d * m, 1.0));
        let u = DVector::from_vec(v(m, 2.0));
        Self {
            gamma,
            gamma_dot,
            drift,
            input_map,
            u,
        }
    }

    /// `Γ̈ = Δ + H V_map ũ` (3.49).
    fn gamma_ddot(&self) -> Vec<f64> {
        let acc = &self.input_map * &self.u;
        self.drift
            .iter()
            .zip(acc.iter())
            .map(|(a, b)| a + b)
            .collect()
    }

    /// The state at time t along the motion with constant Γ̈: (Γ + tΓ̇ + ½t²Γ̈, Γ̇ + tΓ̈).
    fn at(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
        let acc = self.gamma_ddot();
        let g = (0..acc.len())
            .map(|k| self.gamma[k] + t * self.gamma_dot[k] + 0.5 * t * t * acc[k])
            .collect();
        let gd = (0..acc.len())
            .map(|k| self.gamma_dot[k] + t * acc[k])
            .collect();
        (g, gd)
    }

    /// `a ũ − b` of a barrier's row.
    fn row_residual(&self, barrier: &dyn Barrier) -> Result<f64, BarrierError> {
        let mut a = DMatrix::zeros(1, self.u.len());
        let b = barrier.write_row(
            &self.gamma,
            &self.gamma_dot,
            &self.drift,
            self.input_map.as_view(),
            a.row_mut(0),
        )?;
        Ok((&a * &self.u)[0] - b)
    }
}

/// Five-point central difference (error O(ε⁴)) of `f` along the instance's motion at t = 0.
fn rate(inst: &Instance, f: impl Fn(&[f64], &[f64]) -> f64) -> f64 {
    let eps = 1e-4;
    let at = |t: f64| {
        let (g, gd) = inst.at(t);
        f(&g, &gd)
    };
    (-at(2.0 * eps) + 8.0 * at(eps) - 8.0 * at(-eps) + at(-2.0 * eps)) / (12.0 * eps)
}

/// B of (4.38), written out here.
fn b_of(gains: ReciprocalGains, h: f64, h_dot: f64) -> f64 {
    let e = gains.b * h_dot * h_dot;
    -(h / (1.0 + h)).ln() + gains.alpha * e / (1.0 + e)
}

#[test]
fn h_and_h_dot_match_the_closed_forms_and_finite_differences() {
    let mut rng = Rng(SplitMix64::new(1));
    for (name, config, closed_form) in configurations() {
        let barrier = Exponential::new(&*config, 0.0, 1.0, 1.0).unwrap();
        for _ in 0..200 {
            let inst = Instance::random(&mut rng);
            let h = barrier.h(&inst.gamma);
            assert!((h - closed_form(&inst.gamma)).abs() < 1e-14, "{name}: h");
            let h_dot = barrier.h_dot(&inst.gamma, &inst.gamma_dot);
            let fd = rate(&inst, |g, _| closed_form(g));
            assert!(
                (h_dot - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                "{name}: ḣ = {h_dot}, finite difference {fd}"
            );
        }
    }
}

/// (a), reciprocal form: `a ũ − b = Ḃ − γ/B`, Ḃ by central differences of (4.38) along
/// `Γ̈ = Δ + H V_map ũ`.
#[test]
fn reciprocal_row_is_b_dot_minus_gamma_over_b() {
    let mut rng = Rng(SplitMix64::new(2));
    let gains = [
        thesis::WRIST_GAINS,
        thesis::ELBOW_GAINS,
        ReciprocalGains {
            alpha: 3.0,
            b: 0.2,
            gamma: 0.5,
        },
    ];
    let mut worst = 0.0_f64;
    let mut checked = 0;
    for (name, config, closed_form) in configurations() {
        for &g in &gains {
            let barrier = Reciprocal::new(&*config, g).unwrap();
            for _ in 0..300 {
                let inst = Instance::random(&mut rng);
                if closed_form(&inst.gamma) < 1e-2 {
                    // Outside or at the edge of the safe set: see `reciprocal_refuses_outside`.
                    continue;
                }
                let residual = inst.row_residual(&barrier).unwrap();
                let b_fn = |gm: &[f64], gd: &[f64]| b_of(g, closed_form(gm), barrier.h_dot(gm, gd));
                let b_now = b_fn(&inst.gamma, &inst.gamma_dot);
                assert!(
                    (barrier.value(&inst.gamma, &inst.gamma_dot) - b_now).abs() < 1e-12 * b_now
                );
                let b_dot = rate(&inst, b_fn);
                let expected = b_dot - g.gamma / b_now;
                let err = (residual - expected).abs() / (1.0 + expected.abs());
                worst = worst.max(err);
                assert!(
                    err < 1e-6,
                    "{name} {g:?}: a ũ − b = {residual}, Ḃ − γ/B = {expected}"
                );
                checked += 1;
            }
        }
    }
    assert!(
        checked > 4000,
        "only {checked} instances inside the safe set"
    );
    println!("reciprocal rows: {checked} instances, worst relative error {worst:.1e}");
}

/// (a), exponential form: `a ũ − b = −(ḧ + k₁ ḣ + k₀ (h − h_min))`, ḧ by central differences
/// of ḣ along `Γ̈ = Δ + H V_map ũ`.
#[test]
fn exponential_row_is_minus_the_exponential_condition() {
    let mut rng = Rng(SplitMix64::new(3));
    let mut worst = 0.0_f64;
    for (name, config, closed_form) in configurations() {
        for (h_min, k1, k0) in [(0.01, 10.0, 25.0), (0.2, 3.0, 1.0), (-0.5, 1.0, 4.0)] {
            let barrier = Exponential::new(&*config, h_min, k1, k0).unwrap();
            for _ in 0..300 {
                let inst = Instance::random(&mut rng);
                let residual = inst.row_residual(&barrier).unwrap();
                let h = closed_form(&inst.gamma);
                let h_dot = barrier.h_dot(&inst.gamma, &inst.gamma_dot);
                let h_ddot = rate(&inst, |g, gd| barrier.h_dot(g, gd));
                let psi = h_ddot + k1 * h_dot + k0 * (h - h_min);
                let err = (residual + psi).abs() / (1.0 + psi.abs());
                worst = worst.max(err);
                assert!(err < 1e-6, "{name}: a ũ − b = {residual}, ψ = {psi}");
                // Equal up to the round-off of two ways of writing h (|θ − kπ| by the remainder
                // here, by rounding θ/π in the crate).
                let value = barrier.value(&inst.gamma, &inst.gamma_dot);
                assert!(
                    (value - (h - h_min)).abs() <= 1e-15,
                    "{name}: h − h_min = {value}"
                );
            }
        }
    }
    println!("exponential rows: worst relative error {worst:.1e}");
}

/// A 1-D double integrator θ̈ = u with a PD nominal `u_nom = −k_p θ − k_d θ̇`
/// driving θ to the wrist singularity θ = 0, filtered by the exact QP
/// `min ½ (u − u_nom)²  s.t.  a u ≤ b`. The control is a function of the state, evaluated at
/// every RK4 stage (the continuous-time closed loop).
struct DoubleIntegrator<'a> {
    barrier: &'a dyn Barrier,
    target: f64,
    kp: f64,
    kd: f64,
    solver: ActiveSetSolver,
    qp: DenseQp,
    h_map: DMatrix<f64>,
}

impl<'a> DoubleIntegrator<'a> {
    fn new(barrier: &'a dyn Barrier, target: f64) -> Self {
        let mut qp = DenseQp::zeros(1, 1);
        qp.h[(0, 0)] = 1.0;
        Self {
            barrier,
            target,
            kp: 1.0,
            kd: 2.0,
            solver: ActiveSetSolver::new(1, 1).unwrap(),
            qp,
            h_map: DMatrix::from_element(1, 1, 1.0),
        }
    }

    fn control(&mut self, x: [f64; 2]) -> Result<f64, BarrierError> {
        let u_nom = -self.kp * (x[0] - self.target) - self.kd * x[1];
        self.qp.f[0] = -u_nom;
        let b = self.barrier.write_row(
            &x[..1],
            &x[1..],
            &[0.0],
            self.h_map.as_view(),
            self.qp.a.row_mut(0),
        )?;
        self.qp.b[0] = b;
        let a = self.qp.a[(0, 0)];
        let sol = self.solver.solve(&self.qp).unwrap();
        assert_eq!(sol.source, QpSource::ActiveSet);
        let u = sol.u[0];
        // The same QP by hand: u_nom if it satisfies the row, else the row's boundary.
        let by_hand = if a * u_nom <= b { u_nom } else { b / a };
        assert!(
            (u - by_hand).abs() <= 1e-9 * (1.0 + by_hand.abs()),
            "QP {u} vs by hand {by_hand}"
        );
        Ok(u)
    }

    /// RK4 with step `dt` for `t_end`; returns the extremes of h and θ and the final state.
    fn run(&mut self, x0: [f64; 2], dt: f64, t_end: f64) -> Result<Run, BarrierError> {
        let mut x = x0;
        let mut run = Run {
            h_min: self.barrier.h(&x[..1]),
            theta_min: x[0],
            theta_max: x[0],
            end: x,
        };
        let steps = (t_end / dt).round() as usize;
        for _ in 0..steps {
            let f = |s: &mut Self, x: [f64; 2]| -> Result<[f64; 2], BarrierError> {
                Ok([x[1], s.control(x)?])
            };
            let k1 = f(self, x)?;
            let k2 = f(self, [x[0] + 0.5 * dt * k1[0], x[1] + 0.5 * dt * k1[1]])?;
            let k3 = f(self, [x[0] + 0.5 * dt * k2[0], x[1] + 0.5 * dt * k2[1]])?;
            let k4 = f(self, [x[0] + dt * k3[0], x[1] + dt * k3[1]])?;
            for i in 0..2 {
                x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            let h = self.barrier.h(&x[..1]);
            run.h_min = run.h_min.min(h);
            run.theta_min = run.theta_min.min(x[0]);
            run.theta_max = run.theta_max.max(x[0]);
        }
        run.end = x;
        Ok(run)
    }
}

#[derive(Debug)]
struct Run {
    h_min: f64,
    theta_min: f64,
    theta_max: f64,
    end: [f64; 2],
}

/// (b): the double integrator with `k_p = 1`, `k_d = 2`. With Table 5.15's
/// wrist values the thesis's reciprocal condition keeps θ > 0 but lets θ come within about a
/// milliradian of the singularity; the exponential CBF on `h − h_min` keeps its margin for the
/// whole run.
///
/// Near h = 0 the reciprocal closed loop is stiff (the active row gives `u = b/a` with
/// `a ∝ ∂B/∂ḣ → 0` as ḣ → 0), so the minimum depends on the step: min θ over 10 s was
/// 3.1e-3 rad with dt = 1e-3, 1.28e-3 with 1e-4, 8.36e-4 with 1e-5 and 8.26e-4 with 1e-6 (the
/// continuous-time value, still falling at 10 s); an earlier estimate of 0.0023 rad fits a
/// coarse step.
/// The run from rest at π/2 (0.847 rad at 10 s) and the exponential runs do not depend on dt.
#[test]
fn double_integrator_reciprocal_creeps_exponential_keeps_its_margin() {
    let dt = 1e-4;
    let wrist = Reciprocal::thesis_wrist(0);
    assert_eq!(wrist.gains(), thesis::WRIST_GAINS);

    let run = DoubleIntegrator::new(&wrist, 0.0)
        .run([0.5, -1.0], dt, 10.0)
        .expect("h stays positive");
    println!(
        "reciprocal, Table 5.15 wrist (150, 50, 10), from (0.5, −1): min θ = {:.3e} rad \
         (h = {:.2e}), θ(10 s) = {:.3e}",
        run.theta_min, run.h_min, run.end[0]
    );
    assert!(run.theta_min > 0.0, "the reciprocal barrier let θ cross 0");
    assert!(
        run.theta_min < 0.01,
        "θ stayed above 0.01 rad (min {}): the reciprocal condition should let it creep to ~1e-3",
        run.theta_min
    );

    let rest = DoubleIntegrator::new(&wrist, 0.0)
        .run([PI / 2.0, 0.0], dt, 10.0)
        .unwrap();
    println!(
        "reciprocal, Table 5.15 wrist, from rest at π/2: θ(10 s) = {:.3} rad, θ̇ = {:.2e}",
        rest.end[0], rest.end[1]
    );
    assert!(
        rest.end[0] > 0.8 && rest.end[0] < 0.9 && rest.end[1] < 0.0,
        "expected ≈ 0.85 rad at 10 s, still creeping toward 0"
    );

    let unit = Reciprocal::new(
        JointFunction::thesis_wrist(0),
        ReciprocalGains {
            alpha: 1.0,
            b: 1.0,
            gamma: 1.0,
        },
    )
    .unwrap();
    let gentle = DoubleIntegrator::new(&unit, 0.0)
        .run([0.5, -1.0], dt, 10.0)
        .unwrap();
    println!(
        "reciprocal, a = b = c = 1, from (0.5, −1): min θ = {:.3} rad",
        gentle.theta_min
    );
    assert!(
        gentle.theta_min > 0.1,
        "gentle gains should stay above 0.10 rad"
    );

    let theta_margin: f64 = 0.1;
    let h_min = (theta_margin / 2.0).sin().powi(2);
    let ecbf = Exponential::critically_damped(JointFunction::thesis_wrist(0), h_min, 5.0).unwrap();
    assert!(ecbf.in_invariant_set(&[0.5], &[-1.0]));
    let run = DoubleIntegrator::new(&ecbf, 0.0)
        .run([0.5, -1.0], dt, 10.0)
        .unwrap();
    println!(
        "exponential, h_min = sin²(0.05) = {h_min:.4e}, k₁ = 10, k₀ = 25, from (0.5, −1): \
         min h − h_min = {:.2e}, min θ = {:.6} rad",
        run.h_min - h_min,
        run.theta_min
    );
    assert!(run.h_min >= h_min - 1e-12, "h fell below h_min: {run:?}");
    assert!(run.theta_min >= theta_margin - 1e-9);
    // The nominal control pushes all the way: the margin is reached, not just kept far off.
    assert!((run.end[0] - theta_margin).abs() < 1e-3, "{run:?}");
}

/// (c) at the functions: `sin²θ` vanishes at both wrist singularities θ₅ = 0 and θ₅ = π; the
/// thesis's `sin²(θ₅/2)` (4.34) is 1 at π, its maximum.
#[test]
fn wrist_functions_at_zero_and_pi() {
    let ours = JointFunction::wrist(0);
    let thesis = JointFunction::thesis_wrist(0);
    for theta in [0.0, PI, -PI, 2.0 * PI] {
        assert!(ours.h(&[theta]) < 1e-30, "sin²θ at {theta}");
    }
    assert!(thesis.h(&[0.0]) == 0.0 && thesis.h(&[2.0 * PI]) < 1e-30);
    assert!((thesis.h(&[PI]) - 1.0).abs() < 1e-15);
    assert!((thesis.h(&[-PI]) - 1.0).abs() < 1e-15);
    // Near π the thesis's reciprocal barrier stays at its floor ln 2 while ours blows up.
    let near_pi = [PI - 1e-4];
    let thesis_b = Reciprocal::thesis_wrist(0).value(&near_pi, &[0.0]);
    let our_b = Reciprocal::new(ours, thesis::WRIST_GAINS)
        .unwrap()
        .value(&near_pi, &[0.0]);
    assert!((thesis_b - 2f64.ln()).abs() < 1e-8);
    assert!(our_b > 18.0, "B = {our_b}");
}

/// The hump: at θ = π/2, moving at 2 rad/s, the exponential condition on `sin²θ` (h_min =
/// sin²0.1, k₁ = 4, k₀ = 4) has lost its input, `h' = sin 2θ = 0`, while its curvature term
/// `h'' θ̇² = −8` outweighs `k₀ (h − h_min) ≈ 4`: the row reads `0 · ũ ≤ b` with `b < 0`, which
/// no input satisfies. On the distance `|θ − kπ|`, the same set for h_min = 0.1, the row keeps
/// `|a| = 1` (a unit input map) and any deceleration it asks for is finite.
#[test]
fn the_top_of_sin_squared_takes_the_input_away_the_distance_does_not() {
    let (gamma, gamma_dot, drift) = ([PI / 2.0], [2.0], [0.0]);
    let input_map = DMatrix::<f64>::identity(1, 1);
    let row = |barrier: &dyn Barrier| {
        let mut a = DMatrix::zeros(1, 1);
        let b = barrier
            .write_row(
                &gamma,
                &gamma_dot,
                &drift,
                input_map.as_view(),
                a.row_mut(0),
            )
            .unwrap();
        (a[(0, 0)], b)
    };
    let margin: f64 = 0.1;
    let squared =
        Exponential::new(JointFunction::wrist(0), margin.sin().powi(2), 4.0, 4.0).unwrap();
    let (a, b) = row(&squared);
    assert!(a.abs() < 1e-15 && b < -3.9, "sin²θ: a = {a}, b = {b}");
    let distance = Exponential::new(JointFunction::singular_distance(0), margin, 4.0, 4.0).unwrap();
    let (a, b) = row(&distance);
    assert!(
        (a.abs() - 1.0).abs() < 1e-15 && b.is_finite(),
        "distance: a = {a}, b = {b}"
    );
    // The two functions have the same zeros and the same safe set: sin²h = sin²θ.
    for theta in [-4.0, -PI, -1.0, 0.0, 0.3, PI / 2.0, 2.0, PI, 5.0, 7.0] {
        let h = JointFunction::singular_distance(0).h(&[theta]);
        assert!(
            (h.sin().powi(2) - theta.sin().powi(2)).abs() < 1e-15,
            "θ = {theta}"
        );
        assert!((0.0..=PI / 2.0).contains(&h));
    }
}

/// (c) in closed loop: a nominal control that drives the wrist to θ = π. The exponential CBF
/// on `sin²θ` stops it `0.1` rad short; on the thesis's `sin²(θ/2)` nothing stops it.
#[test]
fn double_integrator_toward_pi() {
    let dt = 1e-4;
    let margin: f64 = 0.1;
    let h_min = margin.sin().powi(2);
    let ours = Exponential::critically_damped(JointFunction::wrist(0), h_min, 5.0).unwrap();
    let run = DoubleIntegrator::new(&ours, PI)
        .run([2.5, 0.5], dt, 10.0)
        .unwrap();
    println!(
        "exponential on sin²θ toward π: max θ = {:.6} (π − 0.1 = {:.6})",
        run.theta_max,
        PI - margin
    );
    assert!(run.h_min >= h_min - 1e-12 && run.theta_max <= PI - margin + 1e-9);

    let thesis_h_min = (margin / 2.0).sin().powi(2);
    let thesis =
        Exponential::critically_damped(JointFunction::thesis_wrist(0), thesis_h_min, 5.0).unwrap();
    let run = DoubleIntegrator::new(&thesis, PI)
        .run([2.5, 0.5], dt, 10.0)
        .unwrap();
    println!(
        "exponential on sin²(θ/2) toward π: θ(10 s) = {:.6}",
        run.end[0]
    );
    assert!(
        (run.end[0] - PI).abs() < 1e-3,
        "the thesis's h_w guards π: {run:?}"
    );
}

#[test]
fn table_5_15_constructors() {
    let elbow = Reciprocal::thesis_elbow(thesis::ELBOW_COORDINATE);
    assert_eq!(
        elbow.gains(),
        ReciprocalGains {
            alpha: 1.0,
            b: 1.0,
            gamma: 1.0
        }
    );
    assert_eq!(elbow.config(), &JointFunction::elbow(3));
    let wrist = Reciprocal::thesis_wrist(thesis::WRIST_COORDINATE);
    assert_eq!(
        wrist.gains(),
        ReciprocalGains {
            alpha: 150.0,
            b: 50.0,
            gamma: 10.0
        }
    );
    assert_eq!(wrist.config(), &JointFunction::thesis_wrist(5));
    // (4.40) at a sample point, written out as the thesis prints it.
    let (t, td) = (0.7_f64, -0.3_f64);
    let s = (t / 2.0).sin().powi(2);
    let hd = (t / 2.0).sin() * (t / 2.0).cos() * td;
    let printed = -(s / (1.0 + s)).ln() + 150.0 * 50.0 * hd * hd / (1.0 + 50.0 * hd * hd);
    let mut gamma = [0.0; 7];
    let mut gamma_dot = [0.0; 7];
    gamma[5] = t;
    gamma_dot[5] = td;
    assert!((wrist.value(&gamma, &gamma_dot) - printed).abs() < 1e-12 * printed);
}

#[test]
fn errors_are_values() {
    let d = 3;
    let input_map = DMatrix::<f64>::identity(d, 2);
    let mut a = DMatrix::<f64>::zeros(1, 2);
    let ok_state = [0.3, 0.4, 0.5];
    let wrist = Reciprocal::new(JointFunction::wrist(2), thesis::WRIST_GAINS).unwrap();
    let row =
        |b: &dyn Barrier,
         g: &[f64],
         gd: &[f64],
         dr: &[f64],
         m: &DMatrix<f64>,
         a: &mut DMatrix<f64>| { b.write_row(g, gd, dr, m.as_view(), a.row_mut(0)) };

    assert!(row(&wrist, &ok_state, &ok_state, &ok_state, &input_map, &mut a).is_ok());
    assert!(matches!(
        row(&wrist, &[0.3, 0.4, 0.0], &ok_state, &ok_state, &input_map, &mut a),
        Err(BarrierError::Outside { h }) if h == 0.0
    ));
    assert!(matches!(
        row(&wrist, &ok_state, &[0.0; 2], &ok_state, &input_map, &mut a),
        Err(BarrierError::Shape {
            what: "Γ̇",
            expected: 3,
            found: 2
        })
    ));
    let mut wide = DMatrix::<f64>::zeros(1, 3);
    assert!(matches!(
        row(
            &wrist, &ok_state, &ok_state, &ok_state, &input_map, &mut wide
        ),
        Err(BarrierError::Shape {
            what: "a",
            expected: 2,
            found: 3
        })
    ));
    let far = Reciprocal::thesis_wrist(5);
    assert!(matches!(
        row(&far, &ok_state, &ok_state, &ok_state, &input_map, &mut a),
        Err(BarrierError::Coordinate { index: 5, len: 3 })
    ));
    assert!(far.h(&ok_state).is_nan() && far.h_dot(&ok_state, &ok_state).is_nan());
    assert!(matches!(
        row(
            &wrist,
            &ok_state,
            &ok_state,
            &[0.0, 0.0, f64::NAN],
            &input_map,
            &mut a
        ),
        Err(BarrierError::NonFinite { what: "Δ" })
    ));
    // A NaN in a coordinate the barrier does not read is no concern of it.
    assert!(
        row(
            &wrist,
            &ok_state,
            &ok_state,
            &[f64::NAN, 0.0, 0.0],
            &input_map,
            &mut a
        )
        .is_ok()
    );
    let mut bad_map = input_map.clone();
    bad_map[(2, 1)] = f64::INFINITY;
    assert!(matches!(
        row(&wrist, &ok_state, &ok_state, &ok_state, &bad_map, &mut a),
        Err(BarrierError::NonFinite { what: "H V_map" })
    ));
    // The exponential CBF writes a row below h_min and at h = 0 as well.
    let ecbf = Exponential::new(JointFunction::wrist(2), 0.01, 4.0, 4.0).unwrap();
    let b = row(
        &ecbf,
        &[0.3, 0.4, 0.0],
        &[0.0, 0.0, 0.0],
        &ok_state,
        &input_map,
        &mut a,
    )
    .unwrap();
    assert!((b + 0.04).abs() < 1e-12, "b = {b}");

    for bad in [
        ReciprocalGains {
            alpha: 0.0,
            ..thesis::WRIST_GAINS
        },
        ReciprocalGains {
            b: -1.0,
            ..thesis::WRIST_GAINS
        },
        ReciprocalGains {
            gamma: f64::NAN,
            ..thesis::WRIST_GAINS
        },
    ] {
        assert!(matches!(
            Reciprocal::new(JointFunction::wrist(0), bad),
            Err(BarrierError::Parameter { .. })
        ));
    }
    assert!(Exponential::new(JointFunction::wrist(0), 0.1, 0.0, 1.0).is_err());
    assert!(Exponential::new(JointFunction::wrist(0), f64::INFINITY, 1.0, 1.0).is_err());
    assert!(Exponential::critically_damped(JointFunction::wrist(0), 0.1, -1.0).is_err());
    assert!(JointFunction::limits(0, 1.0, 1.0).is_err());
    assert!(JointFunction::limits(0, f64::NEG_INFINITY, 1.0).is_err());
    // Underdamped gains are allowed but certify no invariant set.
    let under = Exponential::new(JointFunction::wrist(0), 0.01, 1.0, 4.0).unwrap();
    assert_eq!(under.certified_rate(), None);
    assert!(!under.in_invariant_set(&[1.0], &[0.0]));
    let over = Exponential::new(JointFunction::wrist(0), 0.01, 5.0, 4.0).unwrap();
    assert_eq!(over.certified_rate(), Some(4.0));
}

#[test]
fn write_row_does_not_allocate() {
    let mut rng = Rng(SplitMix64::new(4));
    let inst = Instance::random(&mut rng);
    let mut gamma = inst.gamma.clone();
    gamma[3] = 1.0;
    gamma[5] = 1.0;
    let barriers: Vec<Box<dyn Barrier>> = vec![
        Box::new(Reciprocal::thesis_elbow(3)),
        Box::new(Reciprocal::thesis_wrist(5)),
        Box::new(Exponential::critically_damped(JointFunction::wrist(5), 0.01, 5.0).unwrap()),
        Box::new(Exponential::new(Difference { coords: [2, 4] }, 0.0, 3.0, 2.0).unwrap()),
    ];
    let mut qp = DenseQp::zeros(9, barriers.len());
    let n = allocations_in(|| {
        for (r, barrier) in barriers.iter().enumerate() {
            let mut row = qp.a.row_mut(r);
            qp.b[r] = barrier
                .write_row(
                    &gamma,
                    &inst.gamma_dot,
                    &inst.drift,
                    inst.input_map.as_view(),
                    row.columns_mut(0, 8),
                )
                .unwrap();
            let _ = barrier.value(&gamma, &inst.gamma_dot);
        }
    });
    assert_eq!(n, 0);
    // The δ column of (4.48) is left alone.
    assert!(qp.a.column(8).iter().all(|&v| v == 0.0));
}
