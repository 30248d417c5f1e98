//! Sec. 5.5 reproduced: tracking the thesis's circle (Table 5.12) for 40 s from Table 5.5's
//! configuration on the faithful model, the cart held (Table 5.13's gains), with each way of
//! allocating `ũ`. Each test asserts the thesis's finding where our faithful run reproduces
//! it, and the measured difference where it does not (see the closing notes of the issue):
//!
//! - pseudoinverse (Sec. 5.5.1): passes close to the wrist singularity (Γ6 → 0.021 rad, the
//!   thesis 0.0107 rad; the manipulability (5.4) falls 25×) but without the thesis's torque
//!   spikes, and converges to the circle;
//! - SDA (Sec. 5.5.2): a larger position error than the pseudoinverse, but it does not cross
//!   Γ6 = 0 here;
//! - CLF-CBF-QP with the thesis's barriers and Table 5.15 (Sec. 5.5.3): the barriers stay
//!   positive, but the wrist barrier slows the arm, the least-squares cost lets the cart drift
//!   0.32 m along the rail, and the arm runs into a singularity that neither barrier sees (E
//!   loses rank: the task manipulability `w_T` falls below 1e-3 while (5.4) stays above 0.4);
//!   the QP's Hessian `EᵀE` turns singular and the command blows up near t = 4.88 s;
//! - the recommended configuration, the same QP plus an exponential CBF `w_T ≥ 5e-3`: it
//!   avoids that singularity, keeps `h_e, h_w > 0` and `w_T ≥ 5e-3` at every step, keeps the
//!   minimum manipulability above the other two, and converges to the circle (below 1 mm after
//!   25 s); the CLF row holds whenever δ = 0, and every barrier row at every step.

mod common;

use nalgebra::DMatrix;
use smm_control::barrier::Configuration;
use smm_control::controller::Tracking;
use smm_control::settings::AllocationSettings;
use smm_control::thesis;
use smm_control::{
    Actuator, Barrier, Circle, ClosedLoop, ConstantPose, Exponential, Integrator, Linearization,
    Reciprocal, TaskManipulability,
};
use smm_dynamics::{Model, Workspace, body_jacobian, forward_kinematics, manipulability};

/// Simulated time [s]: more than a lap of the circle (2π/0.2 = 31.4 s).
const DURATION: f64 = 40.0;

/// The end of the transient [s] for the tracking-error bound.
const TRANSIENT: f64 = 25.0;

/// The recommended configuration's margin on the task manipulability, and its rate.
const W_T_MIN: f64 = 5e-3;
const W_T_RATE: f64 = 2.0;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scheme {
    Pseudoinverse,
    Sda,
    ThesisQp,
    RecommendedQp,
}

#[derive(Debug, Default)]
struct Run {
    /// Minima over the run: |Γ6|, the manipulability (5.4), the task manipulability, h_e, h_w.
    gamma6: f64,
    w: f64,
    w_t: f64,
    h_e: f64,
    h_w: f64,
    /// w and w_T at the start.
    w0: f64,
    w_t0: f64,
    /// Largest |ũ| in the first second and after it.
    u_start: f64,
    u_after: f64,
    /// Largest end-effector position error after the transient [m], and at the end.
    error_after: f64,
    error_end: f64,
    /// Largest cart position error [m].
    cart: f64,
    /// QP runs: the largest `V̇ + W` at a step with δ = 0, the largest barrier-row excess
    /// `a ũ − b`, and the number of relaxed steps.
    worst_clf: f64,
    worst_row: f64,
    relaxed: usize,
    /// When and why the run stopped early.
    failure: Option<(f64, String)>,
}

fn thesis_barriers() -> Vec<Box<dyn Barrier + Send>> {
    vec![
        Box::new(Reciprocal::thesis_elbow(thesis::ELBOW_COORDINATE)),
        Box::new(Reciprocal::thesis_wrist(thesis::WRIST_COORDINATE)),
    ]
}

fn barriers(model: &Model, allocation: Scheme) -> Vec<Box<dyn Barrier + Send>> {
    let mut barriers = thesis_barriers();
    if allocation == Scheme::RecommendedQp {
        let (cart, hand) = (1, model.n_bodies() - 1);
        let w_t = TaskManipulability::new(model, &[cart, hand]).unwrap();
        barriers.push(Box::new(
            Exponential::critically_damped(w_t, W_T_MIN, W_T_RATE).unwrap(),
        ));
    }
    barriers
}

fn run(allocation: Scheme) -> Run {
    let (model, _, state) = common::ur10e_at_rest();
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let (cart, hand) = (1, model.n_bodies() - 1);
    let base_ref = ConstantPose::new(ws.body_pose(cart)).unwrap();
    let tracker = match allocation {
        Scheme::Sda => common::thesis_tracker(&model, AllocationSettings::thesis_sda()),
        Scheme::Pseudoinverse => common::thesis_tracker(&model, AllocationSettings::Pseudoinverse),
        // p_δ = H_δ of Table 5.15; the barriers given as code, user-defined rows of the QP.
        Scheme::ThesisQp | Scheme::RecommendedQp => {
            common::thesis_qp_tracker(&model, common::bare_qp(), barriers(&model, allocation))
        }
    };
    // The barrier rows recomputed from a second linearization, to check them at the command.
    let check = barriers(&model, allocation);
    let actuators: Vec<Actuator> = (0..7).map(Actuator::Joint).collect();
    let mut lin = Linearization::new(&model, &actuators).unwrap();
    let exogenous = vec![dq::DualQuaternion::ZERO; model.n_bodies()];
    let mut row = DMatrix::zeros(1, 7);
    let w_t = TaskManipulability::new(&model, &[cart, hand]).unwrap();
    let (elbow, wrist) = (
        Reciprocal::thesis_elbow(thesis::ELBOW_COORDINATE),
        Reciprocal::thesis_wrist(thesis::WRIST_COORDINATE),
    );

    let dt = 1e-3;
    let controller = Tracking::new(tracker, Box::new(base_ref), Box::new(Circle::thesis()));
    let mut closed = ClosedLoop::new(model.clone(), state, Integrator::Rk4 { step: dt })
        .with_controller(Box::new(controller), 1.0 / dt)
        .unwrap();
    let mut jac = DMatrix::zeros(8, model.dof());
    let mut r = Run {
        gamma6: f64::INFINITY,
        w: f64::INFINITY,
        w_t: f64::INFINITY,
        h_e: f64::INFINITY,
        h_w: f64::INFINITY,
        worst_clf: f64::NEG_INFINITY,
        worst_row: f64::NEG_INFINITY,
        ..Run::default()
    };
    let steps = (DURATION / dt).round() as usize;
    for n in 0..steps {
        let t = closed.time();
        let g = closed.state().gamma();
        r.gamma6 = r.gamma6.min(g[thesis::WRIST_COORDINATE].abs());
        r.h_e = r.h_e.min(elbow.h(g));
        r.h_w = r.h_w.min(wrist.h(g));
        if n % 10 == 0 {
            forward_kinematics(&model, &mut ws, closed.state());
            body_jacobian(&model, &ws, g, hand, &mut jac);
            let (w, wt) = (manipulability(&jac), w_t.h(g));
            if n == 0 {
                (r.w0, r.w_t0) = (w, wt);
            }
            r.w = r.w.min(w);
            r.w_t = r.w_t.min(wt);
        }
        if let Err(e) = closed.control() {
            r.failure = Some((t, e.to_string()));
            break;
        }
        let tracker = closed.controller().and_then(|c| c.tracker()).unwrap();
        let command = tracker.command();
        let u_max = command.u.amax();
        if u_max > 1e3 {
            r.failure = Some((t, format!("|ũ| = {u_max:.1e}")));
            break;
        }
        if t < 1.0 {
            r.u_start = r.u_start.max(u_max);
        } else {
            r.u_after = r.u_after.max(u_max);
        }
        let [base_error, hand_error] = *tracker.errors();
        r.cart = r.cart.max(base_error.position());
        r.error_end = hand_error.position();
        if t >= TRANSIENT {
            r.error_after = r.error_after.max(r.error_end);
        }
        if let Some(report) = command.qp {
            if report.delta.abs() < 1e-9 {
                r.worst_clf = r.worst_clf.max(tracker.clf_margin());
            } else {
                r.relaxed += 1;
            }
            lin.update(&model, closed.state(), &exogenous).unwrap();
            for barrier in &check {
                let b = barrier
                    .write_row(
                        closed.state().gamma(),
                        lin.joint_rates().as_slice(),
                        lin.joint_drift().as_slice(),
                        lin.joint_input_map().as_view(),
                        row.row_mut(0),
                    )
                    .unwrap();
                let excess = (row.row(0) * &command.u)[0] - b;
                r.worst_row = r.worst_row.max(excess / (1.0 + b.abs()));
            }
        }
        let next = closed.next_control_time();
        closed.advance_to(next, &mut |_| false).unwrap();
    }
    println!("{allocation:?}: {r:?}");
    r
}

#[test]
fn pseudoinverse_passes_close_to_the_wrist_singularity() {
    let r = run(Scheme::Pseudoinverse);
    assert!(r.failure.is_none(), "{:?}", r.failure);
    // Close to the wrist singularity: the thesis reports Γ6 = 0.0107 rad; the manipulability
    // falls by more than an order of magnitude from the start.
    assert!(r.gamma6 < 0.05, "min Γ6 {}", r.gamma6);
    assert!(r.w < r.w0 / 10.0, "min w {} of {}", r.w, r.w0);
    // Different from the thesis: no torque spikes — after the first second |ũ| stays below
    // the start's (with an exact E⁺ and Γ6 ≥ 0.021 rad, E keeps σ_min ≥ 0.027).
    assert!(r.u_after < r.u_start, "{} vs {}", r.u_after, r.u_start);
    // E⁺ solves E ũ = b exactly: the circle is tracked and the cart held.
    assert!(r.error_after < 1e-4, "{}", r.error_after);
    assert!(r.cart < 1e-5, "{}", r.cart);
}

#[test]
fn sda_loses_tracking_accuracy() {
    let sda = run(Scheme::Sda);
    let pinv = run(Scheme::Pseudoinverse);
    assert!(sda.failure.is_none(), "{:?}", sda.failure);
    // The thesis: SDA crosses the singularity at the price of accuracy. Here its error after
    // the transient is larger than the pseudoinverse's by orders of magnitude...
    assert!(
        sda.error_after > 100.0 * pinv.error_after,
        "{} vs {}",
        sda.error_after,
        pinv.error_after
    );
    // ...but it does not cross Γ6 = 0 (Γ6 ≥ 0.021 rad, as the pseudoinverse), and its minimum
    // manipulability is lower, not higher.
    assert!(sda.gamma6 > 0.01, "{}", sda.gamma6);
    assert!(sda.w < pinv.w, "{} vs {}", sda.w, pinv.w);
}

#[test]
fn thesis_clf_cbf_qp_runs_into_an_unguarded_singularity() {
    let r = run(Scheme::ThesisQp);
    let (t, why) = r.failure.clone().expect("the faithful run breaks down");
    assert!((3.0..8.0).contains(&t), "stopped at {t} s: {why}");
    // Until then both thesis barriers stay positive and the CLF row holds at δ = 0...
    assert!(r.h_e > 0.5 && r.h_w > 0.3, "{} {}", r.h_e, r.h_w);
    assert!(r.worst_clf <= 1e-8, "{}", r.worst_clf);
    // ...but the cart drifts along the rail and the arm meets a singularity that h_e and h_w
    // do not guard: the task manipulability collapses while (5.4) does not.
    assert!(r.cart > 0.2, "cart {}", r.cart);
    assert!(r.w_t < 1e-2 * r.w_t0, "w_T {} of {}", r.w_t, r.w_t0);
    assert!(r.w > 0.25, "w {}", r.w);
}

#[test]
fn recommended_clf_cbf_qp_avoids_the_singularities_and_tracks() {
    let r = run(Scheme::RecommendedQp);
    let pinv = run(Scheme::Pseudoinverse);
    let sda = run(Scheme::Sda);
    assert!(r.failure.is_none(), "{:?}", r.failure);
    // The thesis's barriers positive, and the margin of the exponential CBF kept (to the
    // sampling of the 1 ms zero-order hold).
    assert!(r.h_e > 0.0 && r.h_w > 0.0);
    assert!(r.w_t >= W_T_MIN * (1.0 - 1e-3), "w_T {}", r.w_t);
    assert!(pinv.w_t < W_T_MIN, "the nominal run goes below the margin");
    // The minimum manipulability above the other two allocations'.
    assert!(
        r.w > pinv.w && r.w > sda.w,
        "{} vs {} / {}",
        r.w,
        pinv.w,
        sda.w
    );
    // Converged to the circle after the transient.
    assert!(r.error_after < 1e-3, "{}", r.error_after);
    // The CLF condition at every step with δ = 0, every barrier row at every step.
    assert!(r.worst_clf <= 1e-8, "V̇ + W = {} at δ = 0", r.worst_clf);
    assert!(r.worst_row <= 1e-7, "a ũ − b = {}", r.worst_row);
}
