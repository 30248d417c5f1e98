//! The CLF-CBF-QP (4.53) on one thesis-shaped instance (8 variables, 3 rows), in one run:
//! Clarabel's update + solve (as `ClarabelSolver` does it at every control step with the reuse
//! of the previous active set off, polished and not), the reuse itself (the previous active
//! set certified on the same data: what a control step costs while the set does not change),
//! and the exact active-set enumeration.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use smm_control::{ActiveSetSolver, ClarabelSolver, QpSource, QpStatus};

#[allow(dead_code)]
#[path = "../tests/qp_common/mod.rs"]
mod qp_common;

use qp_common::{M, Rng, thesis_instance};

fn qp(c: &mut Criterion) {
    // An instance with an active barrier row and the CLF row relaxed by δ.
    let mut rng = Rng::new(1);
    let mut exact = ActiveSetSolver::new(M + 1, 3).unwrap();
    let qp = loop {
        let qp = thesis_instance(&mut rng);
        let e = exact.solve(&qp).unwrap();
        if e.multipliers[0] > 0.0 && e.multipliers[1] > 0.0 && e.u[M] > 0.0 {
            break qp;
        }
    };
    let mut clarabel = ClarabelSolver::new(M + 1, 3)
        .unwrap()
        .with_active_set_reuse(false);
    let mut raw = ClarabelSolver::new(M + 1, 3)
        .unwrap()
        .with_active_set_reuse(false)
        .with_polish(false);
    let solved = clarabel.solve(&qp).unwrap();
    assert_eq!(
        (solved.status, solved.source),
        (QpStatus::Solved, QpSource::Polished)
    );
    let mut reusing = ClarabelSolver::new(M + 1, 3).unwrap();
    reusing.solve(&qp).unwrap();
    assert_eq!(reusing.solve(&qp).unwrap().source, QpSource::Reused);

    let mut group = c.benchmark_group("clf_cbf_qp");
    group.bench_function("clarabel_update_solve_polish", |b| {
        b.iter(|| clarabel.solve(black_box(&qp)).unwrap().u[0])
    });
    group.bench_function("clarabel_update_solve_raw", |b| {
        b.iter(|| raw.solve(black_box(&qp)).unwrap().u[0])
    });
    group.bench_function("reused_active_set", |b| {
        b.iter(|| reusing.solve(black_box(&qp)).unwrap().u[0])
    });
    group.bench_function("active_set_exact", |b| {
        b.iter(|| exact.solve(black_box(&qp)).unwrap().u[0])
    });
    group.finish();
}

criterion_group!(benches, qp);
criterion_main!(benches);
