//! Reuse of the previous active set by `ClarabelSolver` (its default): along slowly varying
//! sequences of thesis-shaped QPs (4.53), as at a control rate, every answer must be the exact
//! optimum — the enumeration's — whether it was reused, reached by the active-set method from
//! the previous set or came from Clarabel, a stale set must never be reused (`Reused` only
//! while the set does not change), the reused answers must be the ones Clarabel itself gives
//! with reuse off, and the active-set method must answer most changes of the set without
//! Clarabel, also with the 17 rows of the torque bounds.

mod qp_common;

use nalgebra::{DMatrix, DVector};
use qp_common::{M, Rng, thesis_instance};
use smm_control::{ActiveSetSolver, ClarabelSolver, DenseQp, QpSource, QpStatus};

/// `(1 − s) a + s b`, entrywise: H stays positive definite (a convex combination of
/// positive-definite matrices), the rest moves continuously.
fn blend(a: &DenseQp, b: &DenseQp, s: f64) -> DenseQp {
    DenseQp {
        h: &a.h * (1.0 - s) + &b.h * s,
        f: &a.f * (1.0 - s) + &b.f * s,
        a: &a.a * (1.0 - s) + &b.a * s,
        b: &a.b * (1.0 - s) + &b.b * s,
    }
}

/// The rows with a positive multiplier, as a bit set.
fn active(multipliers: &DVector<f64>) -> u32 {
    (0..multipliers.len())
        .filter(|&r| multipliers[r] > 0.0)
        .fold(0, |set, r| set | 1 << r)
}

#[test]
fn reused_active_sets_give_the_exact_optimum_and_stale_ones_are_refused() {
    const PATHS: usize = 40;
    const STEPS: usize = 500;
    let mut rng = Rng::new(4_530_001);
    let mut reusing = ClarabelSolver::new(M + 1, 3).unwrap();
    let mut always = ClarabelSolver::new(M + 1, 3)
        .unwrap()
        .with_active_set_reuse(false);
    let mut exact = ActiveSetSolver::new(M + 1, 3).unwrap();
    let (mut reused, mut changes, mut clarabel_at_changes, mut solves) = (0, 0, 0, 0);
    let (mut worst_exact, mut worst_clarabel) = (0.0_f64, 0.0_f64);
    for _ in 0..PATHS {
        // Two instances with different exact active sets, and the path between them.
        let (start, end) = loop {
            let (a, b) = (thesis_instance(&mut rng), thesis_instance(&mut rng));
            let set_a = active(&exact.solve(&a).unwrap().multipliers);
            let set_b = active(&exact.solve(&b).unwrap().multipliers);
            if set_a != set_b {
                break (a, b);
            }
        };
        let mut previous_set = None;
        for k in 0..=STEPS {
            let qp = blend(&start, &end, k as f64 / STEPS as f64);
            let e = exact.solve(&qp).unwrap().clone();
            if e.status != QpStatus::Solved {
                previous_set = None;
                continue;
            }
            let r = reusing.solve(&qp).unwrap().clone();
            let c = always.solve(&qp).unwrap().clone();
            assert_eq!(r.status, QpStatus::Solved);
            assert_ne!(c.source, QpSource::Reused, "reuse off, yet reused");
            solves += 1;
            let scale = e.u.amax() + 1.0;
            worst_exact = worst_exact.max((&r.u - &e.u).amax() / scale);
            if c.source == QpSource::Polished {
                worst_clarabel = worst_clarabel.max((&r.u - &c.u).amax() / scale);
            }
            let set = active(&e.multipliers);
            if r.source == QpSource::Reused {
                reused += 1;
                assert_eq!(r.iterations, 0);
            }
            if previous_set.is_some_and(|p| p != set) {
                changes += 1;
                if r.source != QpSource::Reused {
                    clarabel_at_changes += 1;
                }
            }
            previous_set = Some(set);
        }
    }
    println!(
        "{solves} solves on {PATHS} paths: {reused} reused, {changes} active-set changes \
         ({clarabel_at_changes} not reused); max |u − u_exact| / (|u_exact| + 1) = \
         {worst_exact:.1e}, against Clarabel without reuse {worst_clarabel:.1e}"
    );
    assert!(worst_exact < 1e-9, "{worst_exact:e}");
    assert!(worst_clarabel < 1e-9, "{worst_clarabel:e}");
    // Every path changes its active set at least once; the change is never a reuse (a reused
    // set is the previous one, which no longer satisfies the KKT conditions).
    assert!(changes >= PATHS, "{changes} changes");
    assert_eq!(clarabel_at_changes, changes);
    // At 500 steps per path the set changes rarely: nearly every solve is a reuse.
    assert!(reused as f64 > 0.9 * solves as f64, "{reused} of {solves}");
}

#[test]
fn reuse_starts_after_an_exact_answer_and_can_be_turned_off() {
    let mut rng = Rng::new(4_530_002);
    let qp = thesis_instance(&mut rng);
    let mut solver = ClarabelSolver::new(M + 1, 3).unwrap();
    let first = solver.solve(&qp).unwrap().clone();
    assert_ne!(first.source, QpSource::Reused, "nothing to reuse yet");
    let second = solver.solve(&qp).unwrap().clone();
    assert_eq!(second.source, QpSource::Reused);
    assert_eq!(second.u, first.u, "the same data, the same exact KKT solve");
    // An infeasible problem (u₀ ≤ −1 and u₀ ≥ 1) ends with a fallback, not an exact answer of
    // the full problem: the next solve has nothing to reuse and goes to Clarabel.
    let mut infeasible = qp.clone();
    for (r, sign) in [(1, 1.0), (2, -1.0)] {
        infeasible.a.row_mut(r).fill(0.0);
        infeasible.a[(r, 0)] = sign;
        infeasible.b[r] = -1.0;
    }
    let fallback = solver.solve(&infeasible).unwrap().clone();
    assert_eq!(fallback.status, QpStatus::PrimalInfeasible);
    assert!(
        matches!(fallback.source, QpSource::LeadingRows { kept: 2 }),
        "{:?}",
        fallback.source
    );
    let after = solver.solve(&qp).unwrap().clone();
    assert_ne!(
        after.source,
        QpSource::Reused,
        "nothing to reuse after a fallback"
    );
    assert_eq!(after.u, first.u);
    assert_eq!(solver.solve(&qp).unwrap().source, QpSource::Reused);
    let mut off = ClarabelSolver::new(M + 1, 3)
        .unwrap()
        .with_active_set_reuse(false);
    for _ in 0..3 {
        let s = off.solve(&qp).unwrap();
        assert_ne!(s.source, QpSource::Reused);
        assert!(s.iterations > 0);
    }
}

/// `(1 − s) a + s b` for the thesis's three rows, followed by `|ũⱼ| ≤ τ` for the seven inputs
/// (17 rows, as `ClfCbfQp::with_torque_bounds`).
fn with_torque_bounds(qp: &DenseQp, tau: f64) -> DenseQp {
    let mut bounded = DenseQp::zeros(M + 1, 17);
    bounded.h.copy_from(&qp.h);
    bounded.f.copy_from(&qp.f);
    bounded.a.rows_mut(0, 3).copy_from(&qp.a);
    bounded.b.rows_mut(0, 3).copy_from(&qp.b);
    for j in 0..M {
        bounded.a[(3 + 2 * j, j)] = 1.0;
        bounded.a[(4 + 2 * j, j)] = -1.0;
        bounded.b[3 + 2 * j] = tau;
        bounded.b[4 + 2 * j] = tau;
    }
    bounded
}

/// The largest violation of the KKT conditions of (4.53) by (u, λ), each relative to the
/// magnitude of its terms: stationarity H u + F + Aᵀλ = 0, A u ≤ b, λ ≥ 0, λᵢ (A u − b)ᵢ = 0.
fn kkt_violation(qp: &DenseQp, u: &DVector<f64>, lambda: &DVector<f64>) -> f64 {
    let h = DMatrix::from_fn(qp.n(), qp.n(), |i, j| qp.h[(i.min(j), i.max(j))]);
    let stationarity = &h * u + &qp.f + qp.a.transpose() * lambda;
    let scale = 1.0 + (&h * u).amax() + qp.f.amax() + (qp.a.transpose() * lambda).amax();
    let slack = &qp.a * u - &qp.b;
    let row_scale = 1.0 + qp.b.amax() + (&qp.a * u).amax();
    let mut worst = stationarity.amax() / scale;
    for r in 0..qp.rows() {
        worst = worst.max(slack[r] / row_scale).max(-lambda[r]);
        worst = worst.max((lambda[r] * slack[r]).abs() / (scale * row_scale));
    }
    worst
}

#[test]
fn changes_of_the_active_set_are_mostly_found_without_clarabel() {
    const PATHS: usize = 40;
    const STEPS: usize = 500;
    let mut rng = Rng::new(4_530_003);
    let mut exact = ActiveSetSolver::new(M + 1, 3).unwrap();
    for bounded in [false, true] {
        let rows = if bounded { 17 } else { 3 };
        let mut reusing = ClarabelSolver::new(M + 1, rows).unwrap();
        let mut always = ClarabelSolver::new(M + 1, rows)
            .unwrap()
            .with_active_set_reuse(false);
        let (mut changes, mut without_clarabel, mut compared, mut unsolved) = (0, 0, 0, 0);
        let (mut worst_kkt, mut worst_difference) = (0.0_f64, 0.0_f64);
        for _ in 0..PATHS {
            let (start, end) = loop {
                let (a, b) = (thesis_instance(&mut rng), thesis_instance(&mut rng));
                let set_a = active(&exact.solve(&a).unwrap().multipliers);
                let set_b = active(&exact.solve(&b).unwrap().multipliers);
                if set_a != set_b {
                    break (a, b);
                }
            };
            // Bounds that bind on part of the path; loose enough that the problem stays
            // feasible (an infeasible one sends Clarabel's fallback to the enumeration of
            // 2^17 sets).
            let mut largest = |qp: &DenseQp| exact.solve(qp).unwrap().u.rows(0, M).amax();
            let tau = 0.9 * largest(&start).max(largest(&end)) + 1e-3;
            let mut previous_set = None;
            for k in 0..=STEPS {
                let mut qp = blend(&start, &end, k as f64 / STEPS as f64);
                if bounded {
                    qp = with_torque_bounds(&qp, tau);
                }
                let c = always.solve(&qp).unwrap().clone();
                if c.status != QpStatus::Solved {
                    previous_set = None;
                    unsolved += 1;
                    continue;
                }
                let r = reusing.solve(&qp).unwrap().clone();
                assert_eq!(r.status, QpStatus::Solved);
                if c.source == QpSource::Polished {
                    compared += 1;
                    let scale = c.u.amax() + 1.0;
                    worst_difference = worst_difference.max((&r.u - &c.u).amax() / scale);
                }
                worst_kkt = worst_kkt.max(kkt_violation(&qp, &r.u, &r.multipliers));
                let set = active(&r.multipliers);
                if previous_set.is_some_and(|p| p != set) {
                    changes += 1;
                    assert_ne!(r.source, QpSource::Reused, "a stale set reused");
                    if r.source == QpSource::Exchanged {
                        assert_eq!(r.iterations, 0);
                        without_clarabel += 1;
                    }
                }
                previous_set = Some(set);
            }
        }
        println!(
            "{rows} rows: {changes} active-set changes, {without_clarabel} found by the \
             active-set method; max KKT violation {worst_kkt:.1e}, max |u − u_Clarabel| / \
             (|u| + 1) = {worst_difference:.1e} on {compared} polished answers; {unsolved} \
             problems infeasible"
        );
        assert!(changes >= PATHS, "{changes} changes");
        assert!(compared > PATHS * STEPS / 2, "{compared} compared");
        assert!(worst_kkt < 1e-7, "{worst_kkt:e}");
        assert!(worst_difference < 1e-9, "{worst_difference:e}");
        assert!(
            without_clarabel as f64 > 0.9 * changes as f64,
            "{without_clarabel} of {changes} changes without Clarabel"
        );
    }
}
