//! Reference trajectories (thesis Sec. 5.4, (3.83)–(3.84), (5.7)–(5.11)): unit poses, dual
//! velocities and accelerations against finite differences, the circle's geometry, and the
//! point-to-point move's ends and screw path.

use core::f64::consts::PI;

use dq::{DualQuaternion, Quaternion};
use nalgebra::Vector3;
use smm_control::reference::{
    Circle, ConstantPose, POSE_TOLERANCE, PointToPoint, Reference, ReferenceError, ReferenceSample,
    minimum_jerk,
};

/// Step of the central differences: truncation error ~ h² (≈ 1e-8 here), rounding ~ 1e-16/h.
const H: f64 = 1e-4;

fn pose(axis: [f64; 3], angle: f64, r_i: [f64; 3]) -> DualQuaternion {
    let axis = Vector3::from(axis).normalize();
    DualQuaternion::from_rotation_translation_reference(
        Quaternion::from_axis_angle(axis, angle),
        Vector3::from(r_i),
    )
}

fn tilted_circle() -> Circle {
    Circle::new(
        Vector3::new(-0.3, 0.4, 1.1),
        0.5,
        -1.3,
        Quaternion::from_axis_angle(Vector3::new(1.0, 2.0, 3.0).normalize(), 0.7),
        Quaternion::from_axis_angle(Vector3::new(0.0, 1.0, -1.0).normalize(), 2.0),
    )
    .unwrap()
}

/// Moves exercising the general screw, a pure translation, a pure rotation about an offset
/// axis, the sign flip of the shorter way (a 200° turn), and a null move.
fn moves() -> Vec<(&'static str, PointToPoint)> {
    let q0 = pose([1.0, -1.0, 0.5], 0.4, [0.2, -0.1, 0.3]);
    vec![
        (
            "screw",
            PointToPoint::new(q0, pose([0.3, 1.0, -0.2], 2.5, [1.0, 0.5, -0.7]), 2.0).unwrap(),
        ),
        (
            "translation",
            PointToPoint::new(q0, q0 * pose([1.0, 0.0, 0.0], 0.0, [0.4, -0.3, 0.9]), 1.5).unwrap(),
        ),
        (
            "offset rotation",
            PointToPoint::new(
                pose([0.0, 0.0, 1.0], 0.0, [1.0, 0.0, 0.0]),
                pose([0.0, 0.0, 1.0], 1.2, [1.0_f64.cos(), 1.2_f64.sin(), 0.0]),
                3.0,
            )
            .unwrap(),
        ),
        (
            "200 degrees",
            PointToPoint::new(
                q0,
                q0 * pose([0.0, 1.0, 1.0], 200f64.to_radians(), [0.1, 0.2, 0.3]),
                2.5,
            )
            .unwrap(),
        ),
        ("null", PointToPoint::new(q0, q0, 1.0).unwrap()),
    ]
}

/// Every reference with the time span to test it over.
fn references() -> Vec<(&'static str, Box<dyn Reference>, f64, f64)> {
    let mut refs: Vec<(&'static str, Box<dyn Reference>, f64, f64)> = vec![
        ("thesis circle", Box::new(Circle::thesis()), -5.0, 70.0),
        ("tilted circle", Box::new(tilted_circle()), -5.0, 12.0),
        (
            "constant",
            Box::new(ConstantPose::new(pose([1.0, 2.0, 2.0], 1.0, [0.3, -0.2, 0.8])).unwrap()),
            -1.0,
            5.0,
        ),
    ];
    for (name, m) in moves() {
        let t = m.duration();
        refs.push((name, Box::new(m), -0.3 * t, 1.3 * t));
    }
    refs
}

/// 401 times spread over `[t0, t1]`, skipping those within 10 h of a kink of the minimum-jerk
/// law (`t = 0` or `t = T`, where its third derivative jumps and a central difference of the
/// velocity is only first-order accurate); the ends are checked exactly elsewhere.
fn times(t0: f64, t1: f64, kinks: &[f64]) -> Vec<f64> {
    (0..=400)
        .map(|k| t0 + (t1 - t0) * (k as f64 + 0.37) / 401.0)
        .filter(|t| kinks.iter().all(|k| (t - k).abs() > 10.0 * H))
        .collect()
}

fn max_norm(a: DualQuaternion) -> f64 {
    a.to_vec8().amax()
}

#[test]
fn poses_are_unit() {
    for (name, r, t0, t1) in references() {
        for t in times(t0, t1, &[]) {
            let q = r.sample(t).pose;
            let dev = (q.r.norm() - 1.0).abs().max(q.r.dot(&q.d).abs());
            assert!(dev < 1e-13, "{name} at t = {t}: unit deviation {dev:e}");
        }
    }
}

/// (2.28): `q̇ = ½ ω^I q`, with `ω^I = ω + ε(v + r × ω)` of (3.84), (5.11).
#[test]
fn dual_velocity_matches_finite_difference_of_pose() {
    let mut worst: f64 = 0.0;
    for (name, r, t0, t1) in references() {
        let kinks = [0.0, t1 / 1.3];
        for t in times(t0, t1, &kinks) {
            let s = r.sample(t);
            let fd = (r.sample(t + H).pose - r.sample(t - H).pose) * (0.5 / H);
            let err = max_norm(fd - s.pose.derivative_reference(s.velocity));
            worst = worst.max(err);
            assert!(err < 1e-7, "{name} at t = {t}: |q̇_fd − ½ ω^I q| = {err:e}");
        }
    }
    println!("worst q̇ error {worst:e}");
}

/// `ω̇^I = d/dt ω^I`, the form (3.84) and (5.11) print.
#[test]
fn dual_acceleration_matches_finite_difference_of_velocity() {
    let mut worst: f64 = 0.0;
    for (name, r, t0, t1) in references() {
        let kinks = [0.0, t1 / 1.3];
        for t in times(t0, t1, &kinks) {
            let s = r.sample(t);
            let fd = (r.sample(t + H).velocity - r.sample(t - H).velocity) * (0.5 / H);
            let err = max_norm(fd - s.acceleration);
            worst = worst.max(err);
            assert!(err < 1e-6, "{name} at t = {t}: |ω̇_fd − ω̇^I| = {err:e}");
        }
    }
    println!("worst ω̇ error {worst:e}");
}

/// The accessors undo (3.84): `v` is the derivative of `r`, `v̇` that of `v`, `ω̇` that of `ω`;
/// and `from_motion` round-trips through them.
#[test]
fn linear_quantities_match_finite_differences() {
    for (name, r, t0, t1) in references() {
        let kinks = [0.0, t1 / 1.3];
        for t in times(t0, t1, &kinks) {
            let (s, sp, sm) = (r.sample(t), r.sample(t + H), r.sample(t - H));
            let v_fd = (sp.position() - sm.position()) * (0.5 / H);
            let a_fd = (sp.linear_velocity() - sm.linear_velocity()) * (0.5 / H);
            let dw_fd = (sp.angular_velocity() - sm.angular_velocity()) * (0.5 / H);
            assert!(
                (v_fd - s.linear_velocity()).amax() < 1e-7,
                "{name} v at {t}"
            );
            assert!(
                (a_fd - s.linear_acceleration()).amax() < 1e-6,
                "{name} v̇ at {t}"
            );
            assert!(
                (dw_fd - s.angular_acceleration()).amax() < 1e-6,
                "{name} ω̇ at {t}"
            );
            let back = ReferenceSample::from_motion(
                s.pose.rotation(),
                s.position(),
                s.angular_velocity(),
                s.linear_velocity(),
                s.angular_acceleration(),
                s.linear_acceleration(),
            );
            assert!(max_norm(back.pose - s.pose) < 1e-14, "{name} pose at {t}");
            assert!(
                max_norm(back.velocity - s.velocity) < 1e-13,
                "{name} ω at {t}"
            );
            assert!(
                max_norm(back.acceleration - s.acceleration) < 1e-13,
                "{name} ω̇ at {t}"
            );
        }
    }
}

#[test]
fn circle_stays_on_its_circle_with_its_period() {
    for c in [Circle::thesis(), tilted_circle()] {
        let n = c.normal();
        let period = c.period();
        let q_start = c.sample(0.0).pose;
        for t in times(-5.0, 60.0, &[]) {
            let s = c.sample(t);
            let d = s.position() - c.center();
            assert!((d.norm() - c.radius()).abs() < 1e-13, "radius at {t}");
            assert!(d.dot(&n).abs() < 1e-13, "out of plane at {t}");
            assert!((s.linear_velocity().norm() - c.radius() * c.rate().abs()).abs() < 1e-13);
            assert_eq!(s.angular_velocity(), Vector3::zeros());
            assert_eq!(s.pose.rotation(), c.attitude());
            let later = c.sample(t + period);
            assert!(max_norm(later.pose - s.pose) < 1e-12, "period at {t}");
            let half = c.sample(t + 0.5 * period).position();
            assert!((half - (c.center() * 2.0 - s.position())).amax() < 1e-12);
        }
        // No shorter period: a quarter turn moves the origin by √2 r.
        let quarter = c.sample(0.25 * period).position() - q_start.translation_reference();
        assert!((quarter.norm() - c.radius() * 2f64.sqrt()).abs() < 1e-12);
    }
}

/// Table 5.12 and (5.7)–(5.10), with (5.10)'s sine and cosine put right.
#[test]
fn thesis_circle_has_table_5_12_parameters() {
    let c = Circle::thesis();
    assert_eq!(c.center(), Vector3::new(0.5, 1.0, -0.08));
    assert_eq!((c.radius(), c.rate()), (0.2, 0.2));
    assert!((c.period() - 10.0 * PI).abs() < 1e-12);
    assert_eq!(c.normal(), Vector3::z());
    let s0 = c.sample(0.0);
    assert_eq!(s0.pose.rotation(), Quaternion::IDENTITY);
    assert!((s0.position() - Vector3::new(0.7, 1.0, -0.08)).norm() < 1e-15);
    assert!((s0.linear_velocity() - Vector3::new(0.0, 0.04, 0.0)).norm() < 1e-15);
    let (r, w) = (0.2, 0.2);
    for t in [0.7, 3.0, 11.0, 25.0] {
        let s = c.sample(t);
        let a = Vector3::new(-r * w * w * (w * t).cos(), -r * w * w * (w * t).sin(), 0.0);
        // (5.11) with ω = ω̇ = 0: ω̇^I = ε v̇.
        assert_eq!(s.acceleration.r.vector(), Vector3::zeros());
        assert!((s.acceleration.d.vector() - a).norm() < 1e-15);
        let printed = Vector3::new(-r * w * w * (w * t).sin(), -r * w * w * (w * t).cos(), 0.0);
        assert!((printed - a).norm() > 1e-4, "(5.10) as printed differs");
    }
}

#[test]
fn point_to_point_ends_and_screw_path() {
    for (name, m) in moves() {
        let (q0, q1, t_end) = (m.start(), m.end(), m.duration());
        for t in [-100.0, -1.0, 0.0] {
            let s = m.sample(t);
            assert!(max_norm(s.pose - q0) < 1e-15, "{name}: q0 at {t}");
            assert_eq!(s.velocity, DualQuaternion::ZERO, "{name} at {t}");
            assert_eq!(s.acceleration, DualQuaternion::ZERO, "{name} at {t}");
        }
        let flipped = (q0.conj() * q1).r.w < 0.0;
        assert_eq!(flipped, name == "200 degrees", "{name}: shorter way");
        let target = if flipped { -q1 } else { q1 };
        for t in [t_end, t_end + 1.0, 1e6] {
            let s = m.sample(t);
            assert!(max_norm(s.pose - target) < 1e-14, "{name}: q1 at {t}");
            assert_eq!(s.velocity, DualQuaternion::ZERO, "{name} at {t}");
            assert_eq!(s.acceleration, DualQuaternion::ZERO, "{name} at {t}");
        }
        let mid = m.sample(0.5 * t_end).pose;
        assert!(
            max_norm(mid - q0.sclerp(&q1, 0.5)) < 1e-14,
            "{name}: midpoint"
        );
        for k in 1..20 {
            let t = t_end * k as f64 / 20.0;
            let s = minimum_jerk(t / t_end).0;
            assert!(
                max_norm(m.sample(t).pose - q0.sclerp(&q1, s)) < 1e-14,
                "{name} at {t}"
            );
        }
        // The screw axis is fixed in I: ω^I(t) stays parallel to ω^I(T/2).
        let w_mid = m.sample(0.5 * t_end).velocity.to_vec6();
        for t in times(0.0, t_end, &[]) {
            let w = m.sample(t).velocity.to_vec6();
            let off = w - w_mid * (w.dot(&w_mid) / w_mid.norm_squared().max(1e-300));
            assert!(off.amax() < 1e-14, "{name}: screw axis at {t}");
        }
    }
}

#[test]
fn minimum_jerk_law() {
    assert_eq!(minimum_jerk(-0.5), (0.0, 0.0, 0.0));
    assert_eq!(minimum_jerk(0.0), (0.0, 0.0, 0.0));
    assert_eq!(minimum_jerk(1.0), (1.0, 0.0, 0.0));
    assert_eq!(minimum_jerk(2.0), (1.0, 0.0, 0.0));
    assert!((minimum_jerk(0.5).0 - 0.5).abs() < 1e-15);
    assert!((minimum_jerk(0.5).1 - 1.875).abs() < 1e-15);
    let h = 1e-6;
    for k in 1..100 {
        let tau = k as f64 / 100.0;
        let (s, ds, dds) = minimum_jerk(tau);
        let poly = |x: f64| 10.0 * x.powi(3) - 15.0 * x.powi(4) + 6.0 * x.powi(5);
        assert!((s - poly(tau)).abs() < 1e-14);
        assert!((ds - (poly(tau + h) - poly(tau - h)) / (2.0 * h)).abs() < 1e-8);
        let (_, dp, _) = minimum_jerk(tau + h);
        let (_, dm, _) = minimum_jerk(tau - h);
        assert!((dds - (dp - dm) / (2.0 * h)).abs() < 1e-7);
        assert!((0.0..=1.0).contains(&s));
    }
}

#[test]
fn refused_parameters() {
    let q = Quaternion::IDENTITY;
    let c = Vector3::zeros();
    assert_eq!(
        Circle::new(c, -0.1, 1.0, q, q),
        Err(ReferenceError::NegativeRadius(-0.1))
    );
    assert!(matches!(
        Circle::new(Vector3::new(f64::NAN, 0.0, 0.0), 0.1, 1.0, q, q),
        Err(ReferenceError::NonFinite(_))
    ));
    assert!(matches!(
        Circle::new(c, 0.1, f64::INFINITY, q, q),
        Err(ReferenceError::NonFinite(_))
    ));
    assert!(matches!(
        Circle::new(c, 0.1, 1.0, q * 1.1, q),
        Err(ReferenceError::NotUnit { .. })
    ));
    let p = DualQuaternion::IDENTITY;
    assert_eq!(
        PointToPoint::new(p, p, 0.0),
        Err(ReferenceError::NonPositiveDuration(0.0))
    );
    assert!(matches!(
        PointToPoint::new(p, p, f64::NAN),
        Err(ReferenceError::NonFinite(_))
    ));
    let not_rigid = DualQuaternion::new(Quaternion::IDENTITY, Quaternion::new(0.1, 0.0, 0.0, 0.0));
    assert!(matches!(
        PointToPoint::new(p, not_rigid, 1.0),
        Err(ReferenceError::NotUnit { .. })
    ));
    assert!(matches!(
        ConstantPose::new(p * 0.0),
        Err(ReferenceError::NotUnit { .. })
    ));
    // Within the tolerance, inputs are projected onto the unit set.
    let nearly = q * (1.0 + 0.5 * POSE_TOLERANCE);
    let circle = Circle::new(c, 0.1, 1.0, nearly, nearly).unwrap();
    assert!((circle.attitude().norm() - 1.0).abs() < 1e-15);
}
