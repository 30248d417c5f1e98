//! Disturbances (thesis Sec. 5.6.1, (5.14), Table 5.18) on free-floating models with no
//! control, checked against the momentum laws rather than against stored numbers: the linear
//! momentum changes by the impulse of the external force, the center of mass moves as a point
//! of the total mass under it, and the angular momentum about the inertial origin changes by the
//! moment of the force applied at the body's CoM plus the torque. A force taken in the wrong
//! frame (body instead of inertial axes, on moving bodies), with the wrong sign, or at the wrong
//! point fails one of them.

use std::path::Path;

use dq::{DualQuaternion, Quaternion};
use nalgebra::{DVector, Vector3};
use smm::model_file::load_model;
use smm_control::disturbance::{Profile, apply_all};
use smm_control::thesis;
use smm_control::{Disturbance, DisturbanceError};
use smm_dynamics::diagnostics::{center_of_mass, dual_momentum};
use smm_dynamics::{
    Body, DormandPrince, Input, Model, ModelBuilder, State, Workspace, forward_kinematics,
    set_body_velocities, state_derivative,
};
use smm_testkit::allocations_in;

#[global_allocator]
static GLOBAL: smm_testkit::Counting = smm_testkit::Counting;

fn model(name: &str) -> Model {
    load_model(Path::new(&format!("models/{name}.toml")))
        .expect("model loads")
        .model
}

/// A state far from every special frame: base turned and displaced, joints away from zero,
/// everything moving (deterministic values, different per joint).
fn moving_state(model: &Model) -> State {
    let mut state = State::new(model);
    let mut ws = Workspace::new(model);
    let q = Quaternion::from_axis_angle(Vector3::new(1.0, -2.0, 0.7).normalize(), 0.9);
    state.set_q_base(&DualQuaternion::from_rotation_translation_reference(
        q,
        Vector3::new(0.4, -1.1, 0.3),
    ));
    for (k, g) in state.gamma_mut().iter_mut().enumerate() {
        *g = 0.3 + 0.5 * ((k as f64 + 1.0) * 1.7).sin();
    }
    let rates: Vec<f64> = (0..model.dof())
        .map(|k| 0.4 * ((k as f64 + 1.0) * 2.3).sin())
        .collect();
    let w_base = DualQuaternion::pure(
        Vector3::new(0.02, -0.01, 0.03),
        Vector3::new(0.05, 0.0, -0.02),
    );
    set_body_velocities(model, &mut ws, &mut state, &w_base, &rates);
    state
}

/// What one sample of the trajectory records.
struct Sample {
    /// Linear momentum, inertial [N s].
    p: Vector3<f64>,
    /// Angular momentum about the inertial origin, inertial [N m s].
    l: Vector3<f64>,
    /// System CoM [m].
    com: Vector3<f64>,
    /// The disturbed body's CoM [m].
    r_body: Vector3<f64>,
}

fn sample(model: &Model, ws: &mut Workspace, state: &State, body: usize) -> Sample {
    forward_kinematics(model, ws, state);
    let h = dual_momentum(model, ws, state);
    Sample {
        p: h.r.vector(),
        l: h.d.vector(),
        com: center_of_mass(model, ws),
        r_body: ws.body_pose(body).translation_reference(),
    }
}

/// Free response under `disturbances` alone, Dormand–Prince at rtol = atol = 1e-12, sampled at
/// `n + 1` equally spaced times on `[0, t_end]`.
fn simulate(
    model: &Model,
    mut state: State,
    disturbances: &[Disturbance],
    t_end: f64,
    n: usize,
) -> Vec<Sample> {
    let body = disturbances[0].body();
    let mut ws = Workspace::new(model);
    let mut input = Input::zero(model);
    let mut dp = DormandPrince::new(model, 1e-12, 1e-12);
    let mut out = vec![sample(model, &mut ws, &state, body)];
    let mut t = 0.0;
    for k in 1..=n {
        let t_k = t_end * k as f64 / n as f64;
        let f = |t: f64, s: &State, x_dot: &mut DVector<f64>| {
            input.body_wrenches.fill(DualQuaternion::ZERO);
            forward_kinematics(model, &mut ws, s);
            apply_all(disturbances, model, &ws, t, &mut input).expect("valid disturbances");
            state_derivative(model, &mut ws, s, &input, x_dot)
        };
        dp.advance(f, &mut state, &mut t, t_k, |_, _| {})
            .expect("integrates");
        out.push(sample(model, &mut ws, &state, body));
    }
    println!("  {:?}", dp.stats());
    out
}

/// Composite Simpson's rule over equally spaced samples (`n` even).
fn simpson(values: &[Vector3<f64>], h: f64) -> Vector3<f64> {
    let n = values.len() - 1;
    assert!(n.is_multiple_of(2));
    let mut sum = values[0] + values[n];
    for (k, v) in values.iter().enumerate().take(n).skip(1) {
        sum += v * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * (h / 3.0)
}

fn rel(err: f64, scale: f64) -> f64 {
    err / scale
}

#[test]
fn constant_force_changes_momentum_by_impulse_and_moves_com_as_a_point_mass() {
    for (name, body_name, force) in [
        // Distal, spinning bodies: body axes differ from inertial ones and keep turning.
        (
            "two_arm_spacecraft",
            "arm_a_wrist_3",
            Vector3::new(0.3, -0.2, 0.5),
        ),
        ("scu_chain", "tool", Vector3::new(-0.4, 0.25, 0.1)),
        // The base.
        ("two_arm_spacecraft", "bus", Vector3::new(20.0, 35.0, -10.0)),
    ] {
        let model = model(name);
        let body = model.body_index(body_name).expect("body exists");
        let d = Disturbance::constant(&model, body, force, Vector3::zeros()).unwrap();
        let t_end = 2.0;
        println!("{name}, force {force:?} N on {body_name} for {t_end} s:");
        let s = simulate(&model, moving_state(&model), &[d], t_end, 4);
        let (s0, s1) = (&s[0], &s[s.len() - 1]);
        let m = model.total_mass();

        let impulse = force * t_end;
        let dp_err = rel((s1.p - s0.p - impulse).norm(), impulse.norm());
        // CoM: c(T) = c(0) + P(0)/M T + ½ F/M T².
        let shift = force / m * (0.5 * t_end * t_end);
        let com_expected = s0.com + s0.p / m * t_end + shift;
        let com_err = rel((s1.com - com_expected).norm(), shift.norm());
        println!(
            "  ΔP {:?} vs F·T {:?}: rel err {dp_err:.1e}; CoM shift ½F/M T² = {:.3e} m, rel err {com_err:.1e}",
            s1.p - s0.p,
            impulse,
            shift.norm()
        );
        assert!(dp_err < 1e-9, "{name}: momentum change off by {dp_err:e}");
        assert!(com_err < 1e-9, "{name}: CoM off by {com_err:e}");
    }
}

#[test]
fn sinusoid_5_14_momentum_follows_its_analytic_integral() {
    let model = model("two_arm_spacecraft");
    let body = model.body_index("arm_b_forearm").unwrap();
    let axis = Vector3::new(1.0, 2.0, -0.5);
    let (a, omega, phase) = (2.5, 10.0, 0.3);
    // Not normalized on purpose: the constructor must normalize.
    let d = Disturbance::sinusoid(&model, body, axis * 3.0, a, omega, phase).unwrap();
    let n_hat = axis.normalize();
    let (t_end, n) = (1.3, 26);
    println!("sinusoid {a} sin({omega} t + {phase}) N along {n_hat:?} on arm_b_forearm:");
    let s = simulate(&model, moving_state(&model), &[d], t_end, n);
    let mut worst: f64 = 0.0;
    for (k, sk) in s.iter().enumerate() {
        let t = t_end * k as f64 / n as f64;
        // ∫₀ᵗ A sin(ω τ + φ) dτ = A (cos φ − cos(ω t + φ)) / ω.
        let expected = n_hat * (a * (phase.cos() - (omega * t + phase).cos()) / omega);
        let err = (sk.p - s[0].p - expected).norm();
        worst = worst.max(err);
        assert!(
            (d.impulse(0.0, t) - expected).norm() < 1e-14,
            "impulse() at t = {t}"
        );
    }
    let scale = 2.0 * a / omega;
    println!(
        "  max |ΔP(t) − ∫f| over {n} samples: {worst:.1e} N s ({:.1e} of 2A/ω)",
        worst / scale
    );
    assert!(worst / scale < 1e-9, "momentum off the integral of (5.14)");
}

#[test]
fn thesis_disturbance_on_the_cart_pushes_the_system_along_inertial_x() {
    // Table 5.18 on the thesis model (base 1e12 kg): only the total momentum is checked, and
    // only its direction and size, as the base's tiny velocity limits what tolerances mean.
    let file = load_model(Path::new("models/ur10e_rail.toml")).unwrap();
    let model = file.model;
    let d = Disturbance::thesis(&model).unwrap();
    assert_eq!(d.body(), thesis::DISTURBED_BODY);
    assert_eq!(model.bodies()[d.body()].name, "cart");
    let gamma0 = file.reference_gamma.unwrap();
    let state = smm_dynamics::state_from_joints(
        &model,
        &dq::DualQuaternion::IDENTITY,
        &dq::DualQuaternion::ZERO,
        gamma0.as_slice(),
        &[0.0; 7],
    );
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &state);
    let rot = ws.body_pose(1).r.to_rotation_matrix();
    let rail = ws
        .joint_frame_pose(0)
        .r
        .to_rotation_matrix()
        .column(2)
        .into_owned();
    println!(
        "cart body x in inertial axes {:?}, rail (joint 0 z) {:?}",
        rot.column(0).into_owned(),
        rail
    );
    let t_end = 0.25 * std::f64::consts::PI; // ω t = 2.5π: sin peaks, the impulse is 2A/ω·½
    let s = simulate(&model, state, &[d], t_end, 2);
    let dp = s[2].p - s[0].p;
    let expected = Vector3::x() * (thesis::DISTURBANCE_AMPLITUDE / thesis::DISTURBANCE_OMEGA);
    println!("  ΔP {dp:?} vs A/ω x̂ {expected:?}");
    assert!((dp - expected).norm() < 1e-8 * expected.norm());
}

#[test]
fn torque_and_force_change_angular_momentum_by_their_moment() {
    for (name, body_name) in [
        ("two_arm_spacecraft", "arm_a_forearm"),
        ("scu_chain", "carriage"),
    ] {
        let model = model(name);
        let body = model.body_index(body_name).unwrap();
        let force = Vector3::new(0.2, 0.3, -0.25);
        let torque = Vector3::new(-0.05, 0.02, 0.04);
        let d = [
            Disturbance::constant(&model, body, force, Vector3::zeros()).unwrap(),
            Disturbance::constant(&model, body, Vector3::zeros(), torque).unwrap(),
        ];
        let (t_end, n) = (1.0, 200);
        println!("{name}: force {force:?} N and torque {torque:?} N m on {body_name}:");
        let s = simulate(&model, moving_state(&model), &d, t_end, n);
        // dL_O/dt = r_b × F + τ (the force acts at the body's CoM r_b, the torque is free).
        let r: Vec<Vector3<f64>> = s.iter().map(|x| x.r_body).collect();
        let expected = simpson(&r, t_end / n as f64).cross(&force) + torque * t_end;
        let dl = s[n].l - s[0].l;
        let err = rel((dl - expected).norm(), expected.norm());
        // The same force taken about the inertial origin instead (no r × F) would give:
        let wrong = rel((dl - torque * t_end).norm(), expected.norm());
        println!(
            "  ΔL_O {dl:?} vs ∫r×F + τT {expected:?}: rel err {err:.1e} (without r×F: {wrong:.1e})"
        );
        assert!(err < 1e-9, "{name}: angular momentum off by {err:e}");
        assert!(wrong > 1e-2, "the test must see the moment of the force");
        let dp_err = rel(
            (s[n].p - s[0].p - force * t_end).norm(),
            force.norm() * t_end,
        );
        assert!(dp_err < 1e-9, "{name}: the torque moved the momentum");
    }
}

#[test]
fn body_wrench_is_the_inertial_wrench_in_body_axes() {
    // A body turned by +90° about inertial z: inertial x is its −y, inertial y its +x.
    let q = Quaternion::from_axis_angle(Vector3::z(), std::f64::consts::FRAC_PI_2);
    let pose = DualQuaternion::from_rotation_translation_reference(q, Vector3::new(3.0, 4.0, 5.0));
    let m = ball_model();
    let d = Disturbance::constant(&m, 0, Vector3::x(), Vector3::y() * 2.0).unwrap();
    let w = d.body_wrench(&pose, 0.0);
    println!(
        "force x, torque 2y in a body turned 90° about z: {:?}",
        w.to_vec8()
    );
    assert!((w.r.vector() - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-15);
    assert!((w.d.vector() - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-15);
    // No transport: the position of the body does not enter.
    assert_eq!(
        w,
        d.body_wrench(
            &DualQuaternion::from_rotation_translation_reference(q, Vector3::zeros()),
            0.0
        )
    );
    // (5.14): A sin(ω t) along the axis, zero torque.
    let s = Disturbance::thesis(&model("scu_chain")).unwrap();
    let (f, tau) = s.force_at(0.1);
    assert_eq!(f, Vector3::x() * (0.25 * 1.0_f64.sin()));
    assert_eq!(tau, Vector3::zeros());
    assert!(matches!(s.profile(), Profile::Sinusoid { omega, .. } if *omega == 10.0));
}

fn ball_model() -> Model {
    let mut b = ModelBuilder::new();
    b.body(Body {
        name: "ball".into(),
        mass: 1.0,
        inertia: nalgebra::Matrix3::identity(),
    });
    b.build().unwrap()
}

#[test]
fn bad_disturbances_are_refused() {
    let m = model("scu_chain");
    let n = m.n_bodies();
    let x = Vector3::x();
    let z = Vector3::zeros();
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    let cases: Vec<(
        &str,
        Result<Disturbance, DisturbanceError>,
        DisturbanceError,
    )> = vec![
        (
            "body out of range",
            Disturbance::sinusoid(&m, n, x, 1.0, 1.0, 0.0),
            DisturbanceError::BodyOutOfRange {
                body: n,
                n_bodies: n,
            },
        ),
        (
            "constant body out of range",
            Disturbance::constant(&m, 99, x, z),
            DisturbanceError::BodyOutOfRange {
                body: 99,
                n_bodies: n,
            },
        ),
        (
            "thesis on one body",
            Disturbance::thesis(&ball_model()),
            DisturbanceError::BodyOutOfRange {
                body: 1,
                n_bodies: 1,
            },
        ),
        (
            "zero axis",
            Disturbance::sinusoid(&m, 0, z, 1.0, 1.0, 0.0),
            DisturbanceError::ZeroAxis,
        ),
        (
            "subnormal axis",
            Disturbance::sinusoid(&m, 0, x * 1e-310, 1.0, 1.0, 0.0),
            DisturbanceError::ZeroAxis,
        ),
        (
            "NaN axis",
            Disturbance::sinusoid(&m, 0, Vector3::new(1.0, nan, 0.0), 1.0, 1.0, 0.0),
            DisturbanceError::NonFinite { what: "axis" },
        ),
        (
            "NaN amplitude",
            Disturbance::sinusoid(&m, 0, x, nan, 1.0, 0.0),
            DisturbanceError::NonFinite { what: "amplitude" },
        ),
        (
            "infinite omega",
            Disturbance::sinusoid(&m, 0, x, 1.0, inf, 0.0),
            DisturbanceError::NonFinite { what: "omega" },
        ),
        (
            "NaN phase",
            Disturbance::sinusoid(&m, 0, x, 1.0, 1.0, nan),
            DisturbanceError::NonFinite { what: "phase" },
        ),
        (
            "infinite force",
            Disturbance::constant(&m, 0, Vector3::new(0.0, -inf, 0.0), z),
            DisturbanceError::NonFinite { what: "force" },
        ),
        (
            "NaN torque",
            Disturbance::constant(&m, 0, z, Vector3::new(nan, 0.0, 0.0)),
            DisturbanceError::NonFinite { what: "torque" },
        ),
    ];
    // A huge axis is fine: it is normalized without overflow.
    let huge = Disturbance::sinusoid(&m, 0, Vector3::new(1e300, -1e300, 0.0), 1.0, 1.0, 0.0);
    let Profile::Sinusoid { axis, .. } = *huge.unwrap().profile() else {
        panic!("a sinusoid")
    };
    assert!((axis - Vector3::new(1.0, -1.0, 0.0).normalize()).norm() < 1e-15);
    for (what, got, expected) in cases {
        println!(
            "{what}: {:?}",
            got.as_ref().map(|_| ()).unwrap_err().to_string()
        );
        assert_eq!(got, Err(expected), "{what}");
    }

    // apply: NaN time, an input or a model that does not fit.
    let d = Disturbance::constant(&m, n - 1, x, z).unwrap();
    let (state, mut ws) = (State::new(&m), Workspace::new(&m));
    forward_kinematics(&m, &mut ws, &state);
    let mut input = Input::zero(&m);
    assert_eq!(
        d.apply(&m, &ws, nan, &mut input),
        Err(DisturbanceError::NonFinite { what: "time" })
    );
    let small = ball_model();
    let mut small_input = Input::zero(&small);
    assert_eq!(
        d.apply(&m, &ws, 0.0, &mut small_input),
        Err(DisturbanceError::InputLength {
            got: 1,
            expected: n
        })
    );
    assert_eq!(
        d.apply(&small, &Workspace::new(&small), 0.0, &mut small_input),
        Err(DisturbanceError::BodyOutOfRange {
            body: n - 1,
            n_bodies: 1
        })
    );
    assert_eq!(
        input,
        Input::zero(&m),
        "a refused apply leaves the input alone"
    );
    // And a valid one adds.
    d.apply(&m, &ws, 0.0, &mut input).unwrap();
    d.apply(&m, &ws, 0.0, &mut input).unwrap();
    let q = ws.body_pose(n - 1).r;
    let f_body = q.to_local(Quaternion::pure(x * 2.0)).vector();
    assert!((input.body_wrenches[n - 1].r.vector() - f_body).norm() < 1e-15);
}

#[test]
fn apply_does_not_allocate() {
    let m = model("two_arm_spacecraft");
    let state = moving_state(&m);
    let mut ws = Workspace::new(&m);
    forward_kinematics(&m, &mut ws, &state);
    let ds = [
        Disturbance::thesis(&m).unwrap(),
        Disturbance::sinusoid(&m, 5, Vector3::new(0.0, 1.0, 1.0), 1.0, 3.0, 0.5).unwrap(),
        Disturbance::constant(&m, 12, Vector3::x(), Vector3::y()).unwrap(),
    ];
    let mut input = Input::zero(&m);
    assert!(
        allocations_in(|| drop(std::hint::black_box(vec![0u8; 64]))) > 0,
        "the counter counts"
    );
    let n = allocations_in(|| {
        for k in 0..100 {
            let t = k as f64 * 1e-3;
            for d in &ds {
                d.apply(&m, &ws, t, &mut input).unwrap();
            }
            apply_all(&ds, &m, &ws, t, &mut input).unwrap();
        }
    });
    assert_eq!(n, 0, "Disturbance::apply allocated {n} times");
}
