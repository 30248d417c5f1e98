//! Property tests of the algebra: each fails if the operation it names is wrong.

use dq::{DualQuaternion, Matrix8, Quaternion, Vector8, dual_inertia, h_operator};
use nalgebra::{
    Isometry3, Matrix3, Matrix4, Point3, Translation3, UnitDualQuaternion, UnitQuaternion, Vector3,
};
use proptest::prelude::*;

const TOL: f64 = 1e-12;

fn close(a: DualQuaternion, b: DualQuaternion, tol: f64) -> bool {
    (a - b).norm() <= tol * (1.0 + a.norm().max(b.norm()))
}

fn closeq(a: Quaternion, b: Quaternion, tol: f64) -> bool {
    (a - b).norm() <= tol * (1.0 + a.norm().max(b.norm()))
}

fn same_pose(a: DualQuaternion, b: DualQuaternion, tol: f64) -> bool {
    close(a, b, tol) || close(a, -b, tol)
}

fn coord() -> impl Strategy<Value = f64> {
    -2.0..2.0f64
}

fn vector3() -> impl Strategy<Value = Vector3<f64>> {
    (coord(), coord(), coord()).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn quaternion() -> impl Strategy<Value = Quaternion> {
    (coord(), coord(), coord(), coord()).prop_map(|(w, x, y, z)| Quaternion::new(w, x, y, z))
}

fn unit_quaternion() -> impl Strategy<Value = Quaternion> {
    quaternion()
        .prop_filter("away from zero", |q| q.norm() > 0.1)
        .prop_map(|q| q.normalize())
}

fn dual_quaternion() -> impl Strategy<Value = DualQuaternion> {
    (quaternion(), quaternion()).prop_map(|(r, d)| DualQuaternion::new(r, d))
}

fn vector_dq() -> impl Strategy<Value = DualQuaternion> {
    (vector3(), vector3()).prop_map(|(r, d)| DualQuaternion::pure(r, d))
}

/// A pose (2.25) with a random attitude and a translation of up to ±2 m per axis.
fn unit_dq() -> impl Strategy<Value = DualQuaternion> {
    (unit_quaternion(), vector3())
        .prop_map(|(q, r)| DualQuaternion::from_rotation_translation_local(q, r))
}

fn on_unit_set(q: &DualQuaternion, tol: f64) -> bool {
    (q.r.norm_squared() - 1.0).abs() <= tol && q.r.dot(&q.d).abs() <= tol
}

/// `Σ ξⁿ/n!` by repeated products: an exponential independent of the closed form.
fn exp_series(xi: DualQuaternion) -> DualQuaternion {
    let mut term = DualQuaternion::IDENTITY;
    let mut sum = term;
    for n in 1..40 {
        term = term * xi / n as f64;
        sum += term;
    }
    sum
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn product_is_associative(a in dual_quaternion(), b in dual_quaternion(), c in dual_quaternion()) {
        prop_assert!(close((a * b) * c, a * (b * c), TOL));
        prop_assert!(closeq((a.r * b.r) * c.r, a.r * (b.r * c.r), TOL));
    }

    #[test]
    fn conjugate_reverses_products(a in dual_quaternion(), b in dual_quaternion()) {
        prop_assert!(close((a * b).conj(), b.conj() * a.conj(), TOL));
        prop_assert!(closeq((a.r * b.r).conj(), b.r.conj() * a.r.conj(), TOL));
    }

    #[test]
    fn product_identities(a in dual_quaternion()) {
        prop_assert_eq!(a * DualQuaternion::IDENTITY, a);
        prop_assert_eq!(DualQuaternion::IDENTITY * a, a);
        // ε² = 0 and ε commutes: (ε x)(ε y) = 0.
        let e1 = DualQuaternion::new(Quaternion::ZERO, a.r);
        prop_assert_eq!(e1 * e1, DualQuaternion::ZERO);
    }

    #[test]
    fn scalar_multiplication_commutes_and_scales(a in dual_quaternion(), b in dual_quaternion(), l in coord()) {
        prop_assert_eq!(l * a, a * l);
        prop_assert_eq!(l * a.r, a.r * l);
        prop_assert!(((l * a).circle(&b) - l * a.circle(&b)).abs() <= TOL * (1.0 + a.norm() * b.norm()));
        prop_assert!(((l * a.r).dot(&b.r) - l * a.r.dot(&b.r)).abs() <= TOL * (1.0 + a.norm() * b.norm()));
    }

    #[test]
    fn axis_angle_matches_nalgebra_and_fixes_its_axis(n in vector3(), angle in 0.0..6.2f64) {
        prop_assume!(n.norm() > 0.1);
        let n = n.normalize();
        let q = Quaternion::from_axis_angle(n, angle);
        let theirs = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(n), angle);
        prop_assert!(closeq(q, Quaternion::from(theirs), 1e-14));
        prop_assert!((q.to_reference(Quaternion::pure(n)).vector() - n).norm() < 1e-14);
    }

    #[test]
    fn attitude_kinematics_match_finite_difference(q0 in unit_quaternion(), w in vector3()) {
        // (2.15): q(t) = exp(½ ω^X t) q0 turns at ω^X; q(t) = q0 exp(½ ω^Y t) at ω^Y in the body.
        let h = 1e-5;
        let in_x = |t: f64| Quaternion::pure(w * (0.5 * t)).exp() * q0;
        let in_y = |t: f64| q0 * Quaternion::pure(w * (0.5 * t)).exp();
        let fd_x = (in_x(h) - in_x(-h)) / (2.0 * h);
        let fd_y = (in_y(h) - in_y(-h)) / (2.0 * h);
        prop_assert!(closeq(q0.derivative_reference(Quaternion::pure(w)), fd_x, 1e-8));
        prop_assert!(closeq(q0.derivative_local(Quaternion::pure(w)), fd_y, 1e-8));
    }

    #[test]
    fn quaternion_units_obey_hamilton(a in quaternion()) {
        let (i, j, k) = (
            Quaternion::new(0.0, 1.0, 0.0, 0.0),
            Quaternion::new(0.0, 0.0, 1.0, 0.0),
            Quaternion::new(0.0, 0.0, 0.0, 1.0),
        );
        prop_assert_eq!(i * i, -Quaternion::IDENTITY);
        prop_assert_eq!(i * j * k, -Quaternion::IDENTITY);
        prop_assert_eq!(i * j, k);
        prop_assert_eq!(j * k, i);
        prop_assert_eq!(k * i, j);
        prop_assert!(closeq(a * a.conj(), Quaternion::new(a.norm_squared(), 0.0, 0.0, 0.0), TOL));
    }

    #[test]
    fn cross_product_is_frame_invariant(q in unit_dq(), a in dual_quaternion(), b in dual_quaternion()) {
        // (2.21)
        let lhs = q.to_local(a).cross(&q.to_local(b));
        let rhs = q.to_local(a.cross(&b));
        prop_assert!(close(lhs, rhs, TOL));
    }

    #[test]
    fn operators_compose_to_identity(q in unit_dq()) {
        // (2.23)
        let (qc, eye) = (q.conj(), Matrix8::identity());
        let first = q.left_matrix() * qc.right_matrix() * qc.left_matrix() * q.right_matrix();
        let second = qc.left_matrix() * q.right_matrix() * q.left_matrix() * qc.right_matrix();
        prop_assert!((first - eye).norm() < 1e-11);
        prop_assert!((second - eye).norm() < 1e-11);
    }

    #[test]
    fn circle_product_identity(a in dual_quaternion(), b in dual_quaternion(), c in dual_quaternion()) {
        // (3.96): a ∘ (bc) = b^S ∘ (a^S c*) = c^S ∘ (b* a^S)
        let lhs = a.circle(&(b * c));
        let mid = b.swap().circle(&(a.swap() * c.conj()));
        let rhs = c.swap().circle(&(b.conj() * a.swap()));
        let scale = 1.0 + a.norm() * b.norm() * c.norm();
        prop_assert!((lhs - mid).abs() <= TOL * scale);
        prop_assert!((lhs - rhs).abs() <= TOL * scale);
    }

    #[test]
    fn dot_and_cross_match_half_sums(a in dual_quaternion(), b in dual_quaternion()) {
        // Table 2.4
        let half_sum = (a.conj() * b + b.conj() * a) * 0.5;
        let half_diff = (a * b - b.conj() * a.conj()) * 0.5;
        prop_assert!(close(a.dot(&b), half_sum, TOL));
        prop_assert!(close(a.cross(&b), half_diff, TOL));
        // Table 2.2
        let (ar, br) = (a.r, b.r);
        let q_sum = (ar.conj() * br + br.conj() * ar) * 0.5;
        prop_assert!(closeq(Quaternion::new(ar.dot(&br), 0.0, 0.0, 0.0), q_sum, TOL));
        prop_assert!(closeq(ar.cross(&br), (ar * br - br.conj() * ar.conj()) * 0.5, TOL));
        // circle product and norm are the 8-vector inner product and length
        prop_assert!((a.circle(&b) - a.to_vec8().dot(&b.to_vec8())).abs() <= TOL * (1.0 + a.norm() * b.norm()));
        prop_assert!((a.norm() - a.to_vec8().norm()).abs() <= TOL * (1.0 + a.norm()));
    }

    #[test]
    fn matrix_operators_equal_their_products(a in dual_quaternion(), b in dual_quaternion(), s in vector_dq(), v in vector_dq()) {
        // (2.13)–(2.14), (2.19)–(2.20)
        let ab = (a * b).to_vec8();
        prop_assert!((a.left_matrix() * b.to_vec8() - ab).norm() <= TOL * (1.0 + ab.norm()));
        prop_assert!((b.right_matrix() * a.to_vec8() - ab).norm() <= TOL * (1.0 + ab.norm()));
        let (ar, br) = (a.r, b.r);
        let arbr = (ar * br).to_vector4();
        prop_assert!((ar.left_matrix() * br.to_vector4() - arbr).norm() <= TOL * (1.0 + arbr.norm()));
        prop_assert!((br.right_matrix() * ar.to_vector4() - arbr).norm() <= TOL * (1.0 + arbr.norm()));
        // (2.12), (2.18): [s]× is the cross product on vector (dual) quaternions
        let sv = s.cross(&v).to_vec8();
        prop_assert!((s.cross_matrix() * v.to_vec8() - sv).norm() <= TOL * (1.0 + sv.norm()));
        let srv = s.r.cross(&v.r).to_vector4();
        prop_assert!((s.r.cross_matrix() * v.r.to_vector4() - srv).norm() <= TOL * (1.0 + srv.norm()));
        // (2.65): H(M) ⋆ a = M ⋆ a^S
        let m = a.left_matrix() * b.right_matrix();
        let lhs = h_operator(&m) * a.to_vec8();
        prop_assert!((lhs - m * a.swap().to_vec8()).norm() <= TOL * (1.0 + lhs.norm()));
    }

    #[test]
    fn dual_inertia_gives_momentum(m in 0.1..100.0f64, i in vector3(), w in vector3(), v in vector3()) {
        // (2.61) with the body-frame dual velocity ω + ε v: M ⋆ ω^S = m v + ε Ī ω
        let a = Matrix3::from_columns(&[i, i.cross(&Vector3::x()), i.cross(&Vector3::y())]);
        let inertia = a.transpose() * a + Matrix3::identity() * 0.1;
        let mm = dual_inertia(m, &inertia);
        // the unit entries on the scalar rows keep M invertible: det M = m³ det Ī
        let det = mm.determinant();
        prop_assert!((det - m.powi(3) * inertia.determinant()).abs() <= 1e-9 * det.abs());
        let vel = DualQuaternion::pure(w, v);
        let h = DualQuaternion::from_vec8(&(mm * vel.swap().to_vec8()));
        prop_assert!(close(h, DualQuaternion::pure(v * m, inertia * w), TOL));
        // (2.68): H(M) ⋆ ω gives the same without the swap
        let h2 = DualQuaternion::from_vec8(&(h_operator(&mm) * vel.to_vec8()));
        prop_assert!(close(h, h2, TOL));
        // (2.70): kinetic energy ½ ω^S ∘ (M ⋆ ω^S) = ½ m v² + ½ ωᵀ Ī ω
        let ek = 0.5 * vel.swap().circle(&h);
        let expected = 0.5 * m * v.norm_squared() + 0.5 * w.dot(&(inertia * w));
        prop_assert!((ek - expected).abs() <= TOL * (1.0 + expected));
    }

    #[test]
    fn unit_set_is_closed_under_product(a in unit_dq(), b in unit_dq()) {
        prop_assert!(on_unit_set(&a, 1e-13));
        prop_assert!(on_unit_set(&(a * b), 1e-12));
        prop_assert!(close(a * a.conj(), DualQuaternion::IDENTITY, TOL));
        prop_assert!(close(a.dot(&a), DualQuaternion::IDENTITY, TOL));
    }

    #[test]
    fn pose_forms_and_position_recovery(q in unit_quaternion(), r in vector3()) {
        // (2.25) with r^Y and (3.83) with r^X = q r^Y q* are the same pose; (2.46) recovers both.
        let local = DualQuaternion::from_rotation_translation_local(q, r);
        let r_x = q.to_reference(Quaternion::pure(r)).vector();
        let reference = DualQuaternion::from_rotation_translation_reference(q, r_x);
        prop_assert!(close(local, reference, TOL));
        prop_assert!((local.translation_local() - r).norm() <= TOL * (1.0 + r.norm()));
        prop_assert!((local.translation_reference() - r_x).norm() <= TOL * (1.0 + r.norm()));
        // composition (2.26): the position of Z in X is r_{Y/X} + R_{Y/X} r_{Z/Y}
        let q_z_y = DualQuaternion::from_rotation_translation_reference(q.conj(), r * 0.5);
        let q_z_x = reference * q_z_y;
        let expected = r_x + q.to_rotation_matrix() * (r * 0.5);
        prop_assert!((q_z_x.translation_reference() - expected).norm() <= TOL * (1.0 + expected.norm()));
    }

    #[test]
    fn frame_changes_invert(q in unit_dq(), a in dual_quaternion()) {
        // (2.27): to_local and to_reference are inverse maps
        prop_assert!(close(q.to_reference(q.to_local(a)), a, TOL));
        prop_assert!(closeq(q.r.to_reference(q.r.to_local(a.r)), a.r, TOL));
    }

    #[test]
    fn kinematics_match_finite_difference(q0 in unit_quaternion(), r0 in vector3(), w in vector3(), v in vector3()) {
        // (2.28) with ω^X = ω + ε (v + r × ω) and ω^Y = ω^Y + ε v^Y, checked against a central
        // difference of the pose of a frame turning at ω and moving its origin at v.
        let pose = |t: f64| {
            let qt = Quaternion::pure(w * (0.5 * t)).exp() * q0;
            DualQuaternion::from_rotation_translation_reference(qt, r0 + v * t)
        };
        let h = 1e-5;
        let fd = (pose(h) - pose(-h)) / (2.0 * h);
        let q = pose(0.0);
        let w_x = DualQuaternion::pure(w, v + r0.cross(&w));
        prop_assert!(close(q.derivative_reference(w_x), fd, 1e-8));
        let w_y = DualQuaternion::pure(q.r.to_local(Quaternion::pure(w)).vector(), q.r.to_local(Quaternion::pure(v)).vector());
        prop_assert!(close(q.derivative_local(w_y), fd, 1e-8));
        // and (2.27) carries one dual velocity into the other
        prop_assert!(close(q.to_local(w_x), w_y, TOL));
    }

    #[test]
    fn exp_is_inverse_of_log(q in unit_dq()) {
        let xi = q.log();
        prop_assert!(xi.r.w == 0.0 && xi.d.w == 0.0);
        prop_assert!(close(xi.exp(), q, 1e-11));
    }

    #[test]
    fn exp_matches_power_series(r in vector3(), d in vector3()) {
        let xi = DualQuaternion::pure(r * 0.5, d * 0.5);
        prop_assert!(close(xi.exp(), exp_series(xi), 1e-12));
        prop_assert!(close(xi.exp().log(), xi, 1e-10));
    }

    #[test]
    fn quaternion_exp_matches_power_series(r in vector3()) {
        let xi = DualQuaternion::pure(r * 0.5, Vector3::zeros());
        prop_assert!(closeq(xi.r.exp(), exp_series(xi).r, 1e-12));
    }

    #[test]
    fn sclerp_hits_endpoints_and_stays_unit(a in unit_dq(), b in unit_dq(), tau in 0.0..1.0f64) {
        prop_assert!(close(a.sclerp(&b, 0.0), a, 1e-11));
        prop_assert!(same_pose(a.sclerp(&b, 1.0), b, 1e-10));
        let m = a.sclerp(&b, tau);
        prop_assert!(on_unit_set(&m, 1e-12));
        // splitting the motion at τ and finishing it lands on the end pose
        let rest = m.sclerp(&b, 1.0);
        prop_assert!(same_pose(rest, b, 1e-10));
    }

    #[test]
    fn sclerp_matches_nalgebra(a in unit_dq(), b in unit_dq(), tau in 0.0..1.0f64) {
        let (na, nb) = (UnitDualQuaternion::from(a), UnitDualQuaternion::from(b));
        let theirs = DualQuaternion::from(na.sclerp(&nb, tau));
        prop_assert!(same_pose(a.sclerp(&b, tau), theirs, 1e-9));
    }

    #[test]
    fn normalize_projects_onto_unit_set(a in dual_quaternion(), u in unit_dq()) {
        prop_assume!(a.r.norm() > 0.1);
        prop_assert!(on_unit_set(&a.normalize(), 1e-13));
        prop_assert!(close(u.normalize(), u, 1e-14));
        // a scaled pose projects back onto itself
        prop_assert!(close((u * 3.7).normalize(), u, 1e-14));
        prop_assert!(close((u * 0.2).normalize(), u, 1e-14));
        // and the nalgebra unit types normalize what they are given
        let nq = UnitQuaternion::from(a.r);
        prop_assert!(closeq(Quaternion::from(nq), a.r.normalize(), 1e-14));
        let ndq = DualQuaternion::from(UnitDualQuaternion::from(a));
        prop_assert!(close(ndq, a.normalize(), 1e-14));
    }

    #[test]
    fn products_and_points_agree_with_nalgebra(a in unit_dq(), b in unit_dq(), p in vector3()) {
        let (na, nb) = (UnitDualQuaternion::from(a), UnitDualQuaternion::from(b));
        prop_assert!(close(a * b, DualQuaternion::from(na * nb), TOL));
        let theirs = na.transform_point(&Point3::from(p)).coords;
        prop_assert!((a.transform_point(&p) - theirs).norm() <= TOL * (1.0 + theirs.norm()));
        prop_assert!(closeq(a.r * b.r, Quaternion::from(na.rotation() * nb.rotation()), TOL));
    }

    #[test]
    fn conversions_round_trip(a in unit_dq()) {
        let iso = Isometry3::from(a);
        prop_assert!(same_pose(DualQuaternion::from(iso), a, TOL));
        let h = a.to_homogeneous();
        let back = DualQuaternion::try_from(&h).unwrap();
        prop_assert!(same_pose(back, a, 1e-12));
        prop_assert!((h - iso.to_homogeneous()).norm() <= TOL * (1.0 + h.norm()));
        let p = Vector3::new(0.3, -0.4, 1.2);
        let hp = h * p.push(1.0);
        prop_assert!((hp.xyz() - a.transform_point(&p)).norm() <= TOL * (1.0 + hp.norm()));
    }

    #[test]
    fn wrench_transport_matches_moment_formula(f in vector3(), tau in vector3(), p in vector3(), q in vector3()) {
        // (2.30): the wrench (f, τ) at O_p, moved to O_q, has moment τ + (p − q) × f about O_q.
        let w = DualQuaternion::pure(f, tau);
        let moved = w.transport_wrench(&(p - q));
        let expected = DualQuaternion::pure(f, tau + (p - q).cross(&f));
        prop_assert!(close(moved, expected, TOL));
        // and this is the frame change (2.32) into a translated frame whose origin is O_q
        let q_q_p = DualQuaternion::from_rotation_translation_reference(Quaternion::IDENTITY, q - p);
        prop_assert!(close(q_q_p.to_local(w), expected, TOL));
    }

    #[test]
    fn wrench_frame_change_matches_explicit_form(pose in unit_dq(), f in vector3(), tau in vector3()) {
        // (2.32): q_{Y/X}* W^X q_{Y/X} = f^Y + ε (τ^Y + r^Y_{X/Y} × f^Y)
        let w_x = DualQuaternion::pure(f, tau);
        let rot = pose.r.to_rotation_matrix().transpose();
        let (f_y, tau_y) = (rot * f, rot * tau);
        let r_x_y = -pose.translation_local();
        let expected = DualQuaternion::pure(f_y, tau_y + r_x_y.cross(&f_y));
        prop_assert!(close(pose.to_local(w_x), expected, TOL));
    }
}

#[test]
fn quaternion_log_of_minus_one_round_trips() {
    let q = -Quaternion::IDENTITY;
    assert_eq!(q.log().exp().w, -1.0);
    let pure_translation = DualQuaternion::from_rotation_translation_reference(
        Quaternion::IDENTITY,
        Vector3::new(1.0, 2.0, 3.0),
    );
    let xi = pure_translation.log();
    assert!(close(
        xi,
        DualQuaternion::pure(Vector3::zeros(), Vector3::new(0.5, 1.0, 1.5)),
        1e-15
    ));
    assert!(close(xi.exp(), pure_translation, 1e-15));
}

#[test]
fn non_rigid_matrices_are_refused() {
    let mut m = Matrix4::identity();
    m[(0, 0)] = 2.0;
    assert!(matches!(
        DualQuaternion::try_from(&m),
        Err(dq::DqError::NotRigid { .. })
    ));
    let mut reflection = Matrix4::identity();
    reflection[(2, 2)] = -1.0;
    assert!(DualQuaternion::try_from(&reflection).is_err());
    let mut nan = Matrix4::identity();
    nan[(1, 3)] = f64::NAN;
    let err = DualQuaternion::try_from(&nan);
    assert!(
        err.unwrap_err()
            .to_string()
            .contains("not a rigid transform")
    );
    let good = Isometry3::from_parts(
        Translation3::new(0.5, -1.0, 2.0),
        UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0),
    )
    .to_homogeneous();
    for col in 0..4 {
        let mut m = good;
        m[(3, col)] += 1e-6;
        assert!(
            DualQuaternion::try_from(&m).is_err(),
            "bottom row entry {col} not checked"
        );
    }
    let mut inf = good;
    inf[(1, 3)] = f64::INFINITY;
    assert!(DualQuaternion::try_from(&inf).is_err());
    let ok = Isometry3::from_parts(
        Translation3::new(1.0, 2.0, 3.0),
        UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
    );
    assert!(DualQuaternion::try_from(&ok.to_homogeneous()).is_ok());
}

#[test]
fn vec8_and_vec6_layouts() {
    let v = Vector8::from_fn(|i, _| i as f64);
    let q = DualQuaternion::from_vec8(&v);
    assert_eq!(q.r, Quaternion::new(0.0, 1.0, 2.0, 3.0));
    assert_eq!(q.d, Quaternion::new(4.0, 5.0, 6.0, 7.0));
    assert_eq!(q.to_vec8(), v);
    assert_eq!(q.to_vec6().as_slice(), &[1.0, 2.0, 3.0, 5.0, 6.0, 7.0]);
    assert_eq!(DualQuaternion::from_vec6(&q.to_vec6()), q.vector());
}
