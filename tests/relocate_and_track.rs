//! The maneuver of Sec. 5.6 on the faithful thesis model from Table 5.5's configuration: the
//! circle of Table 5.16 (centre [2, 1, −0.08] m) is out of the UR10e's reach, so the cart slides
//! along the rail to the (5.12)–(5.13) target, `δ/2` from the centre, while the arm holds its
//! configuration ((3.82) with Table 5.17's gains, the rail with `k_B = 1`, `p_B = 0.3`); once the
//! joints are at rest (`Γ̇ · Γ̇ < 10⁻⁵`) the controller switches, once, to base / end-effector
//! pose tracking (3.106) with the pseudoinverse, and the end effector converges to the moving
//! circle. With the thesis's CLF-CBF-QP in the tracking phase the run breaks down at the
//! singularity its barriers do not guard; with the recommended task-manipulability barrier
//! added it converges. RK4 at 1 ms, the control at 1 kHz held between samples.

mod common;

use nalgebra::Vector3;
use smm_control::barrier::Configuration;
use smm_control::controller::Maneuver;
use smm_control::settings::{
    AllocationSettings, BarrierSettings, ConditionSettings, FunctionSettings, QpSettings,
};
use smm_control::thesis;
use smm_control::{
    Barrier, Circle, ClosedLoop, Integrator, ManeuverSettings, Phase, Reciprocal, Reference,
    RelocateAndTrack, TaskManipulability,
};
use smm_dynamics::{Model, State, Workspace, forward_kinematics};

/// The closed loop of `maneuver` following `circle` in its tracking phase, RK4 at `dt` and the
/// control at 1/`dt`.
fn closed_loop(
    model: &Model,
    state: State,
    maneuver: RelocateAndTrack,
    circle: Circle,
    dt: f64,
) -> ClosedLoop {
    ClosedLoop::new(model.clone(), state, Integrator::Rk4 { step: dt })
        .with_controller(
            Box::new(Maneuver::new(maneuver, Box::new(circle))),
            1.0 / dt,
        )
        .unwrap()
}

/// The maneuver that `closed` runs.
fn maneuver_of(closed: &ClosedLoop) -> &RelocateAndTrack {
    closed.controller().and_then(|c| c.maneuver()).unwrap()
}

#[test]
fn cart_relocates_then_the_end_effector_tracks_the_circle() {
    let (model, gamma0, state) = common::ur10e_at_rest();
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let (cart, hand) = (1, model.n_bodies() - 1);
    let cart_start = ws.body_pose(cart).translation_reference();
    let hand_start = ws.body_pose(hand).translation_reference();
    let center = Vector3::new(2.0, 1.0, -0.08); // Table 5.16
    let circle = Circle::thesis_at(center).unwrap();
    let tracker = common::thesis_settings(&model, AllocationSettings::Pseudoinverse);
    let settings = ManeuverSettings::thesis();
    let (delta, margin, rest) = (settings.delta, settings.margin, settings.rest);
    let maneuver = RelocateAndTrack::from_settings(
        &model,
        &state,
        &tracker,
        gamma0.as_slice(),
        center,
        settings,
    )
    .unwrap();
    let axis = maneuver.rail_axis();
    let target = maneuver
        .base_reference()
        .sample(0.0)
        .pose
        .translation_reference();
    println!(
        "cart starts at {:.4?} m, hand at {:.4?} m; rail axis {:.3?}; (5.12) Δ = {:.4} m, \
         (5.13) target {:.4?} m",
        cart_start.as_slice(),
        hand_start.as_slice(),
        axis.as_slice(),
        maneuver.offset(),
        target.as_slice()
    );
    assert!(
        (axis - Vector3::x()).norm() < 1e-9,
        "the rail is not along X"
    );
    assert_eq!(maneuver.phase(), Phase::Relocating);
    // (5.12): the target is δ/2 before the centre along X, on the cart's side.
    assert!((target.x - (center.x - 0.5 * delta)).abs() < 1e-12);
    assert!((target - cart_start - axis * maneuver.offset()).norm() < 1e-12);

    let dt = 1e-3;
    let steps = 60_000; // one full period of the circle after the switch
    let mut phases = vec![(0.0, maneuver.phase())];
    let mut closed = closed_loop(&model, state, maneuver, circle, dt);
    let mut arm_deviation: f64 = 0.0;
    let mut cart_at_switch = None;
    let mut worst_late_error: f64 = 0.0;
    let mut worst_late_attitude: f64 = 0.0;
    let mut first_error = None;
    let mut cart_drift: f64 = 0.0;
    let mut peak_rail_force: f64 = 0.0;
    let mut sigma_min = f64::INFINITY;
    let late = 15.0; // s after the switch
    for n in 0..steps {
        let t = closed.time();
        closed.control().unwrap();
        // The rail is coordinate 0: its held actuation is the command's u[0].
        let rail_force = closed.held().joint_actuation[0];
        let maneuver = maneuver_of(&closed);
        let state = closed.state();
        if maneuver.phase() != Phase::Tracking {
            peak_rail_force = peak_rail_force.max(rail_force.abs());
        }
        if maneuver.phase() != phases.last().unwrap().1 {
            phases.push((t, maneuver.phase()));
        }
        match maneuver.switch_time() {
            None => {
                for k in 1..7 {
                    arm_deviation = arm_deviation.max((state.gamma()[k] - gamma0[k]).abs());
                }
            }
            Some(ts) => {
                forward_kinematics(&model, &mut ws, state);
                let cart_now = ws.body_pose(cart).translation_reference();
                let cart_switch = *cart_at_switch.get_or_insert(cart_now);
                cart_drift = cart_drift.max((cart_now - cart_switch).norm());
                sigma_min = sigma_min.min(maneuver.tracker().smallest_singular_value());
                let [_, hand_error] = *maneuver.tracker().errors();
                first_error.get_or_insert(hand_error.position());
                if t - ts >= late {
                    worst_late_error = worst_late_error.max(hand_error.position());
                    worst_late_attitude = worst_late_attitude.max(hand_error.attitude());
                }
            }
        }
        if n % 5000 == 0 {
            forward_kinematics(&model, &mut ws, state);
            println!(
                "t = {t:5.1} s {:?}: cart x {:.4} m, Γ̇·Γ̇ {:.1e}, hand error {:.2e} m",
                maneuver.phase(),
                ws.body_pose(cart).translation_reference().x,
                maneuver.rest_measure(),
                maneuver.tracker().errors()[1].position()
            );
        }
        let next = closed.next_control_time();
        closed.advance_to(next, &mut |_| false).unwrap();
    }
    let maneuver = maneuver_of(&closed);
    let state = closed.state();
    let ts = maneuver
        .switch_time()
        .expect("the controller switched to tracking");
    let cart_switch = cart_at_switch.unwrap();
    forward_kinematics(&model, &mut ws, state);
    let cart_end = ws.body_pose(cart).translation_reference();
    println!(
        "phases {phases:?}; switch at t = {ts:.3} s; cart travelled {:.4} m to {:.5?} m \
         ({:.1e} m from the (5.13) target), peak rail force {peak_rail_force:.2} N; arm off \
         Table 5.5 by at most {arm_deviation:.1e} rad while relocating; hand error {:.3} m at the \
         switch, ≤ {worst_late_error:.1e} m and {worst_late_attitude:.1e} rad from {late} s after \
         it to t = {:.0} s (σ_min(E) ≥ {sigma_min:.1e}); cart moved {cart_drift:.1e} m while \
         tracking, ending {:.1e} m from the target",
        (cart_switch - cart_start).dot(&axis),
        cart_switch.as_slice(),
        (cart_switch - target).norm(),
        first_error.unwrap(),
        steps as f64 * dt,
        (cart_end - target).norm()
    );
    // One pass through the phases, one switch, and it came when the joints were at rest.
    let order: Vec<Phase> = phases.iter().map(|p| p.1).collect();
    assert_eq!(
        order,
        [Phase::Relocating, Phase::Settling, Phase::Tracking],
        "phases {phases:?}"
    );
    assert_eq!(phases[2].0, ts);
    assert!(maneuver.rest_measure() < rest);
    // The cart reached the (5.13) target, δ/2 from the centre along X: at the switch within
    // what the rest test leaves (|ẋ| < √rest on the slow mode ẍ + ẋ + 0.15 x = 0, whose rate is
    // λ = (1 − √0.4)/2 ≈ 0.184 /s, so at most √rest/λ ≈ 1.7 cm), then exactly while tracking.
    let slow = (1.0 - 0.4f64.sqrt()) / 2.0;
    let left = (cart_switch - target).norm();
    assert!(
        left < 1.05 * rest.sqrt() / slow,
        "cart {left:e} m off the (5.13) target at the switch"
    );
    assert!((cart_switch.x - center.x).abs() <= 0.5 * delta + margin);
    assert!(
        (cart_end - target).norm() < 1e-4,
        "cart {:e} m off the (5.13) target at the end",
        (cart_end - target).norm()
    );
    // The arm held Table 5.5's configuration while the cart moved.
    assert!(
        arm_deviation < 1e-9,
        "the arm moved {arm_deviation:e} rad off Table 5.5"
    );
    // The end effector converged to the moving circle; the cart stayed within the margin.
    assert!(
        worst_late_error < 1e-4,
        "hand {worst_late_error:e} m off the circle"
    );
    assert!(cart_drift < margin, "the cart drifted {cart_drift:e} m");
}

/// What a run of the maneuver with the CLF-CBF-QP in the tracking phase measured.
#[derive(Debug)]
struct QpRun {
    switch: f64,
    /// Minima over the tracking phase of h_e, h_w and the task manipulability w_T.
    h_e: f64,
    h_w: f64,
    w_t: f64,
    /// The largest hand position error over the last 3 s, and at the end.
    error_last: f64,
    error_end: f64,
    /// When and why the run stopped early.
    failure: Option<(f64, String)>,
}

/// The maneuver with the CLF-CBF-QP (4.48)–(4.53) in the tracking phase: the thesis's elbow and
/// wrist barriers (4.39)–(4.40) with Table 5.15 (`H_δ = p_δ = 10⁻⁵`), plus, if `w_t_min` is
/// given, the recommended exponential CBF `w_T ≥ w_t_min`; run until `duration` s.
fn run_with_qp(w_t_min: Option<f64>, duration: f64) -> QpRun {
    let (model, gamma0, state) = common::ur10e_at_rest();
    let center = Vector3::new(2.0, 1.0, -0.08); // Table 5.16
    let circle = Circle::thesis_at(center).unwrap();
    let tracked = [1, model.n_bodies() - 1];
    // Table 5.15's QP: the elbow and wrist barriers, p_δ = 10⁻⁵.
    let mut qp = QpSettings::default();
    if let Some(margin) = w_t_min {
        // Critically damped at λ = 2/s: k₁ = 2λ, k₀ = λ².
        qp.barriers.push(BarrierSettings {
            name: "w_T".into(),
            function: FunctionSettings::TaskManipulability {
                bodies: tracked.to_vec(),
            },
            condition: ConditionSettings::Exponential {
                h_min: margin,
                k1: 4.0,
                k0: 4.0,
            },
        });
    }
    // The barrier functions, recomputed to check them along the run.
    let elbow = Reciprocal::thesis_elbow(thesis::ELBOW_COORDINATE);
    let wrist = Reciprocal::thesis_wrist(thesis::WRIST_COORDINATE);
    let w_t = TaskManipulability::new(&model, &tracked).unwrap();
    let tracker = common::thesis_settings(&model, AllocationSettings::Qp(qp));
    let maneuver = RelocateAndTrack::from_settings(
        &model,
        &state,
        &tracker,
        gamma0.as_slice(),
        center,
        ManeuverSettings::thesis(),
    )
    .unwrap();
    let dt = 1e-3;
    let mut closed = closed_loop(&model, state, maneuver, circle, dt);
    let mut r = QpRun {
        switch: f64::NAN,
        h_e: f64::INFINITY,
        h_w: f64::INFINITY,
        w_t: f64::INFINITY,
        error_last: 0.0,
        error_end: f64::NAN,
        failure: None,
    };
    let steps = (duration / dt).round() as usize;
    for _ in 0..steps {
        let t = closed.time();
        if let Err(e) = closed.control() {
            r.failure = Some((t, e.to_string()));
            break;
        }
        let maneuver = maneuver_of(&closed);
        let u_max = match maneuver.phase() {
            Phase::Tracking => maneuver.tracker().command().u.amax(),
            _ => closed.held().joint_actuation.amax(),
        };
        if u_max > 1e3 {
            r.failure = Some((t, format!("|ũ| = {u_max:.1e}")));
            break;
        }
        if maneuver.phase() == Phase::Tracking {
            let g = closed.state().gamma();
            r.h_e = r.h_e.min(elbow.h(g));
            r.h_w = r.h_w.min(wrist.h(g));
            r.w_t = r.w_t.min(w_t.h(g));
            r.error_end = maneuver.tracker().errors()[1].position();
            if t >= duration - 3.0 {
                r.error_last = r.error_last.max(r.error_end);
            }
        }
        let next = closed.next_control_time();
        closed.advance_to(next, &mut |_| false).unwrap();
    }
    r.switch = maneuver_of(&closed).switch_time().unwrap_or(f64::NAN);
    println!("w_T margin {w_t_min:?}: {r:?}");
    r
}

/// With the thesis's QP the relocation is the same, but after the switch the QP relaxes the
/// CLF, the cart slides a further ~0.4 m along the rail, and the arm runs into the singularity
/// that the thesis's barriers do not guard (the task manipulability w_T collapses; (5.4)
/// stays near 0.39): the command blows up about 5.4 s after the switch, as on Sec. 5.5's
/// circle (`tests/circle_tracking.rs`).
#[test]
fn thesis_clf_cbf_qp_breaks_down_after_the_switch() {
    let r = run_with_qp(None, 40.0);
    assert!((r.switch - 25.664).abs() < 1e-9, "switch at {}", r.switch);
    let (t, why) = r.failure.expect("the faithful run breaks down");
    assert!(t > r.switch + 2.0 && t < r.switch + 10.0, "at {t} s: {why}");
    assert!(r.h_e > 0.0 && r.h_w > 0.0, "a barrier reached zero");
    assert!(r.w_t < 1e-3, "w_T {}", r.w_t);
}

/// With the recommended exponential CBF `w_T ≥ 5e-3` added, the run goes through: the margin
/// holds, the thesis's barriers stay positive, and the end effector converges to the circle.
#[test]
fn recommended_clf_cbf_qp_relocates_and_tracks() {
    let margin = 5e-3;
    let r = run_with_qp(Some(margin), 60.0);
    assert!(r.failure.is_none(), "{:?}", r.failure);
    assert!((r.switch - 25.664).abs() < 1e-9, "switch at {}", r.switch);
    assert!(r.h_e > 0.0 && r.h_w > 0.0, "a barrier reached zero");
    assert!(r.w_t >= margin * (1.0 - 1e-3), "w_T {}", r.w_t);
    assert!(r.error_last < 1e-3, "{}", r.error_last);
    assert!(r.error_end < 1e-4, "{}", r.error_end);
}
