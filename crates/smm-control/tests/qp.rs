//! The CLF-CBF-QP (4.53): Clarabel against the exact active-set enumeration on random
//! thesis-shaped instances, both checked against the KKT conditions; the fallbacks on
//! infeasible data; refusal of non-finite data; allocations per solve. Clarabel runs with the
//! reuse of the previous active set off, so that every solve is Clarabel's (`qp_reuse.rs`
//! tests the reuse).

mod qp_common;

use nalgebra::{DMatrix, DVector};
use qp_common::{M, Rng, thesis_instance};
use smm_control::{
    ActiveSetSolver, ClarabelSolver, DenseQp, QpError, QpSolution, QpSource, QpStatus,
};
use smm_testkit::allocations_in;

#[global_allocator]
static GLOBAL: smm_testkit::Counting = smm_testkit::Counting;

/// The worst scaled violation of the KKT conditions of (4.53) by (u, λ): stationarity
/// H u + F + Aᵀ λ = 0, primal feasibility A u ≤ b, λ ≥ 0, complementarity λᵢ (A u − b)ᵢ = 0;
/// each residual divided by 1 plus the magnitudes of its terms.
fn kkt_violation(qp: &DenseQp, u: &DVector<f64>, lambda: &DVector<f64>) -> f64 {
    let upper = qp.h.upper_triangle();
    let h = &upper + upper.transpose() - DMatrix::from_diagonal(&upper.diagonal());
    let (n, rows) = (qp.n(), qp.rows());
    let mut worst = 0.0_f64;
    for i in 0..n {
        let terms = (0..n)
            .map(|j| h[(i, j)] * u[j])
            .chain((0..rows).map(|r| qp.a[(r, i)] * lambda[r]))
            .chain([qp.f[i]]);
        let (sum, scale) = terms.fold((0.0, 1.0), |(s, m), t| (s + t, m + t.abs()));
        worst = worst.max(sum.abs() / scale);
    }
    let lambda_scale = 1.0 + lambda.amax();
    for r in 0..rows {
        let terms = (0..n).map(|j| qp.a[(r, j)] * u[j]).chain([-qp.b[r]]);
        let (residual, scale) = terms.fold((0.0, 1.0), |(s, m), t| (s + t, m + t.abs()));
        worst = worst
            .max(residual / scale)
            .max(-lambda[r] / lambda_scale)
            .max((lambda[r] * residual).abs() / (lambda_scale * scale));
    }
    worst
}

fn objective(qp: &DenseQp, u: &DVector<f64>) -> f64 {
    let upper = qp.h.upper_triangle();
    let h = &upper + upper.transpose() - DMatrix::from_diagonal(&upper.diagonal());
    0.5 * u.dot(&(&h * u)) + qp.f.dot(u)
}

fn relative_difference(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / (b.amax() + 1.0)
}

#[test]
fn clarabel_agrees_with_the_exact_solution_on_thesis_shaped_instances() {
    const INSTANCES: usize = 5000;
    let mut rng = Rng::new(20_240_453);
    let mut clarabel = ClarabelSolver::new(M + 1, 3)
        .unwrap()
        .with_active_set_reuse(false);
    let mut raw = ClarabelSolver::new(M + 1, 3)
        .unwrap()
        .with_active_set_reuse(false)
        .with_polish(false);
    let mut exact = ActiveSetSolver::new(M + 1, 3).unwrap();
    let (mut not_solved, mut not_polished, mut max_iterations) = (0, 0, 0);
    let (mut worst_diff, mut worst_kkt_c, mut worst_kkt_e) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut raw_within, mut raw_worst_diff, mut raw_worst_kkt, mut raw_worst_obj) =
        (0, 0.0_f64, 0.0_f64, 0.0_f64);
    let (mut active_rows, mut delta_used) = ([0usize; 3], 0);
    for k in 0..INSTANCES {
        let qp = thesis_instance(&mut rng);
        let e: QpSolution = exact.solve(&qp).unwrap().clone();
        assert_eq!(
            e.status,
            QpStatus::Solved,
            "instance {k} is feasible thanks to δ"
        );
        assert_eq!(e.source, QpSource::ActiveSet);
        let kkt_e = kkt_violation(&qp, &e.u, &e.multipliers);
        assert!(
            kkt_e < 1e-7,
            "instance {k}: the exact KKT violation {kkt_e:e}"
        );
        worst_kkt_e = worst_kkt_e.max(kkt_e);

        let c = clarabel.solve(&qp).unwrap();
        max_iterations = max_iterations.max(c.iterations);
        match (c.status, c.source) {
            (QpStatus::Solved, QpSource::Polished) => {}
            (QpStatus::Solved, QpSource::ActiveSet) => not_polished += 1,
            (QpStatus::Solved, source) => panic!("instance {k}: Solved, but u from {source:?}"),
            (status, source) => {
                // The fallback: the exact solution of the (feasible) problem.
                assert_eq!(source, QpSource::ActiveSet);
                not_solved += 1;
                println!("instance {k}: Clarabel {status:?}, u from {source:?}");
            }
        }
        let diff = relative_difference(&c.u, &e.u);
        assert!(
            diff < 1e-6,
            "instance {k}: |u_clarabel − u_exact| = {diff:e}, {:?}, λ {} vs {}, KKT {:e} vs {:e}",
            c.source,
            c.multipliers,
            e.multipliers,
            kkt_violation(&qp, &c.u, &c.multipliers),
            kkt_e
        );
        worst_diff = worst_diff.max(diff);
        let kkt_c = kkt_violation(&qp, &c.u, &c.multipliers);
        assert!(
            kkt_c < 1e-7,
            "instance {k}: Clarabel's KKT violation {kkt_c:e}"
        );
        worst_kkt_c = worst_kkt_c.max(kkt_c);

        // Clarabel's iterate as it stopped: KKT to its tolerances, u less accurately.
        let r = raw.solve(&qp).unwrap();
        assert_eq!((r.status, r.source), (QpStatus::Solved, QpSource::Clarabel));
        let raw_diff = relative_difference(&r.u, &e.u);
        raw_within += usize::from(raw_diff < 1e-6);
        raw_worst_diff = raw_worst_diff.max(raw_diff);
        let raw_kkt = kkt_violation(&qp, &r.u, &r.multipliers);
        assert!(
            raw_kkt < 1e-6,
            "instance {k}: raw Clarabel's KKT violation {raw_kkt:e}"
        );
        raw_worst_kkt = raw_worst_kkt.max(raw_kkt);
        let (obj_r, obj_e) = (objective(&qp, &r.u), objective(&qp, &e.u));
        raw_worst_obj = raw_worst_obj.max((obj_r - obj_e).abs() / (1.0 + obj_e.abs()));

        for (row, count) in active_rows.iter_mut().enumerate() {
            *count += usize::from(e.multipliers[row] > 0.0);
        }
        delta_used += usize::from(e.u[M] > 1e-9);
    }
    println!(
        "{INSTANCES} instances: {not_solved} not Solved by Clarabel (≤ {max_iterations} \
         iterations), {not_polished} Solved but not polished (enumerated instead); polished vs exact: max \
         |Δu|/(|u|+1) = {worst_diff:.1e}, max KKT violation {worst_kkt_c:.1e} (exact \
         {worst_kkt_e:.1e}); raw Clarabel: {raw_within} within 1e-6, max |Δu|/(|u|+1) = \
         {raw_worst_diff:.1e}, max KKT violation {raw_worst_kkt:.1e}, max relative objective \
         excess {raw_worst_obj:.1e}; rows active (exact) {active_rows:?}; δ > 0 in {delta_used}"
    );
    assert_eq!(not_solved, 0, "none may fail with these settings");
    // The generator does exercise every row, active and inactive, and the relaxation.
    for count in active_rows {
        assert!(count > INSTANCES / 10 && count < INSTANCES * 9 / 10);
    }
    assert!(delta_used > INSTANCES / 10);
}

/// The thesis's shape with rows 1 and 2 contradicting each other: L_g B ũ ≤ −1 and
/// −L_g B ũ ≤ −1 (δ cannot help them).
fn contradictory_instance() -> DenseQp {
    let mut rng = Rng::new(7);
    let mut qp = thesis_instance(&mut rng);
    for k in 0..M {
        qp.a[(2, k)] = -qp.a[(1, k)];
    }
    qp.b[1] = -1.0;
    qp.b[2] = -1.0;
    qp
}

#[test]
fn infeasible_rows_fall_back_to_the_leading_feasible_rows() {
    let qp = contradictory_instance();
    // The reference: the exact solution of the first two rows alone.
    let mut two = DenseQp::zeros(M + 1, 2);
    two.h.copy_from(&qp.h);
    two.f.copy_from(&qp.f);
    two.a.copy_from(&qp.a.rows(0, 2));
    two.b.copy_from(&qp.b.rows(0, 2));
    let reference = ActiveSetSolver::new(M + 1, 2)
        .unwrap()
        .solve(&two)
        .unwrap()
        .clone();
    assert_eq!(reference.status, QpStatus::Solved);

    let mut clarabel = ClarabelSolver::new(M + 1, 3)
        .unwrap()
        .with_active_set_reuse(false);
    let c = clarabel.solve(&qp).unwrap().clone();
    println!(
        "contradictory rows: Clarabel {:?} after {} iterations",
        c.status, c.iterations
    );
    assert_ne!(c.status, QpStatus::Solved);
    assert_eq!(c.source, QpSource::LeadingRows { kept: 2 });
    assert!(relative_difference(&c.u, &reference.u) < 1e-12);
    assert_eq!(c.multipliers[2], 0.0);

    let e = ActiveSetSolver::new(M + 1, 3)
        .unwrap()
        .solve(&qp)
        .unwrap()
        .clone();
    assert_eq!(e.status, QpStatus::PrimalInfeasible);
    assert_eq!(e.source, QpSource::LeadingRows { kept: 2 });
    assert!(relative_difference(&e.u, &reference.u) < 1e-12);

    // An infeasible first row leaves only the unconstrained minimizer −H⁻¹F.
    let mut qp0 = qp.clone();
    qp0.a.row_mut(0).fill(0.0);
    qp0.b[0] = -1.0;
    let c0 = clarabel.solve(&qp0).unwrap().clone();
    assert_ne!(c0.status, QpStatus::Solved);
    assert_eq!(c0.source, QpSource::LeadingRows { kept: 0 });
    let minimizer = -qp.h.clone().cholesky().unwrap().solve(&qp.f);
    assert!(relative_difference(&c0.u, &minimizer) < 1e-8);
    assert_eq!(c0.multipliers, DVector::zeros(3));

    // The solver recovers: the next feasible instance is Solved by Clarabel itself.
    let good = thesis_instance(&mut Rng::new(8));
    let c1 = clarabel.solve(&good).unwrap();
    assert_eq!(
        (c1.status, c1.source),
        (QpStatus::Solved, QpSource::Polished)
    );
}

#[test]
fn no_fallback_without_a_positive_definite_h() {
    let mut qp = contradictory_instance();
    qp.h.fill(0.0);
    let mut clarabel = ClarabelSolver::new(M + 1, 3)
        .unwrap()
        .with_active_set_reuse(false);
    match clarabel.solve(&qp) {
        Err(QpError::Unsolved { status }) => assert_ne!(status, QpStatus::Solved),
        other => panic!("expected Unsolved, got {other:?}"),
    }
    let mut exact = ActiveSetSolver::new(M + 1, 3).unwrap();
    assert_eq!(exact.solve(&qp).unwrap_err(), QpError::NotPositiveDefinite);

    // A singular H (E loses rank at a singularity) with a bounded problem: Clarabel solves it.
    let mut qp = thesis_instance(&mut Rng::new(9));
    qp.h.view_mut((0, 0), (M, M)).fill(0.0);
    qp.f.fill(0.0);
    qp.h[(0, 0)] = 1.0;
    let c = clarabel.solve(&qp).unwrap();
    assert_eq!((c.status, c.source), (QpStatus::Solved, QpSource::Clarabel));
    assert!(kkt_violation(&qp, &c.u, &c.multipliers) < 1e-6);
}

#[test]
fn non_finite_or_misshapen_data_are_refused() {
    let good = thesis_instance(&mut Rng::new(11));
    let mut clarabel = ClarabelSolver::new(M + 1, 3)
        .unwrap()
        .with_active_set_reuse(false);
    let mut exact = ActiveSetSolver::new(M + 1, 3).unwrap();
    let cases = [
        ("H", 2, 5, f64::NAN),
        ("F", 3, 0, f64::NAN),
        ("A", 1, 6, f64::NEG_INFINITY),
        ("b", 2, 0, f64::INFINITY),
        ("b", 0, 0, f64::NAN),
    ];
    for (field, row, col, value) in cases {
        let mut qp = good.clone();
        match field {
            "H" => qp.h[(row, col)] = value,
            "F" => qp.f[row] = value,
            "A" => qp.a[(row, col)] = value,
            _ => qp.b[row] = value,
        }
        let expected = QpError::NonFinite { field, row, col };
        assert_eq!(clarabel.solve(&qp).unwrap_err(), expected);
        assert_eq!(exact.solve(&qp).unwrap_err(), expected);
    }
    // Only H's upper triangle is read.
    let mut qp = good.clone();
    qp.h[(5, 2)] = f64::NAN;
    assert_eq!(clarabel.solve(&qp).unwrap().status, QpStatus::Solved);
    assert_eq!(exact.solve(&qp).unwrap().status, QpStatus::Solved);

    let wrong = DenseQp::zeros(M + 1, 4);
    assert!(matches!(
        clarabel.solve(&wrong),
        Err(QpError::Shape { field: "A", .. })
    ));
    assert!(matches!(
        ClarabelSolver::new(0, 3),
        Err(QpError::Size { .. })
    ));
    assert!(matches!(
        ActiveSetSolver::new(8, 21),
        Err(QpError::Size { .. })
    ));

    // After refusals the solver still works.
    assert_eq!(clarabel.solve(&good).unwrap().status, QpStatus::Solved);
}

#[test]
fn rows_can_be_added_torque_bounds() {
    // The thesis's three rows plus |ũⱼ| ≤ τ for the seven inputs: 17 rows.
    let mut rng = Rng::new(13);
    let (mut clarabel, mut exact) = (
        ClarabelSolver::new(M + 1, 17)
            .unwrap()
            .with_active_set_reuse(false),
        ActiveSetSolver::new(M + 1, 17).unwrap(),
    );
    let (mut worst, mut compared, mut bounds_active) = (0.0_f64, 0, 0);
    for _ in 0..20 {
        let base = thesis_instance(&mut rng);
        let mut qp = DenseQp::zeros(M + 1, 17);
        qp.h.copy_from(&base.h);
        qp.f.copy_from(&base.f);
        qp.a.rows_mut(0, 3).copy_from(&base.a);
        qp.b.rows_mut(0, 3).copy_from(&base.b);
        let e0 = ActiveSetSolver::new(M + 1, 3)
            .unwrap()
            .solve(&base)
            .unwrap()
            .clone();
        let tau = 0.7 * e0.u.rows(0, M).amax() + 1e-3;
        for j in 0..M {
            qp.a[(3 + 2 * j, j)] = 1.0;
            qp.a[(4 + 2 * j, j)] = -1.0;
            qp.b[3 + 2 * j] = tau;
            qp.b[4 + 2 * j] = tau;
        }
        let e = exact.solve(&qp).unwrap().clone();
        let c = clarabel.solve(&qp).unwrap();
        if e.status == QpStatus::Solved {
            assert_eq!(c.status, QpStatus::Solved);
            worst = worst.max(relative_difference(&c.u, &e.u));
            assert!(kkt_violation(&qp, &e.u, &e.multipliers) < 1e-7);
            compared += 1;
            bounds_active += usize::from(e.multipliers.rows(3, 14).amax() > 0.0);
        } else {
            assert_ne!(c.status, QpStatus::Solved);
            assert_eq!(c.u, e.u, "the same leading-rows fallback");
        }
    }
    println!(
        "17 rows: {compared} of 20 feasible, {bounds_active} with a bound active; max |Δu|/(|u|+1) = {worst:.1e}"
    );
    assert!(compared >= 10 && bounds_active >= 5);
    assert!(worst < 1e-6, "{worst:e}");
}

#[test]
fn allocations_per_solve() {
    let feasible = thesis_instance(&mut Rng::new(17));
    let infeasible = contradictory_instance();
    let mut clarabel = ClarabelSolver::new(M + 1, 3)
        .unwrap()
        .with_active_set_reuse(false);
    let mut exact = ActiveSetSolver::new(M + 1, 3).unwrap();
    assert!(allocations_in(|| drop(vec![1.0_f64; 16])) > 0);
    // One solve of each kind first, then count.
    clarabel.solve(&feasible).unwrap();
    clarabel.solve(&infeasible).unwrap();
    exact.solve(&feasible).unwrap();
    let clarabel_solved = allocations_in(|| {
        assert_eq!(clarabel.solve(&feasible).unwrap().status, QpStatus::Solved);
    });
    let clarabel_fallback = allocations_in(|| {
        assert!(clarabel.solve(&infeasible).unwrap().source != QpSource::Polished);
    });
    let exact_feasible = allocations_in(|| {
        exact.solve(&feasible).unwrap();
    });
    let exact_infeasible = allocations_in(|| {
        exact.solve(&infeasible).unwrap();
    });
    println!(
        "allocations per update+solve: Clarabel {clarabel_solved} (Solved), {clarabel_fallback} \
         (infeasible, with the fallback); exact {exact_feasible} / {exact_infeasible}"
    );
    assert_eq!(exact_feasible, 0);
    assert_eq!(exact_infeasible, 0);
    // Clarabel's own timers allocate once per solve; our wrapper adds nothing.
    assert!(clarabel_solved <= 1 && clarabel_fallback <= 1);
}
