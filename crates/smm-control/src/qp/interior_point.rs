//! The real-time solver of (4.53): one Clarabel interior-point solver, set up once for a dense
//! pattern and updated in place whenever it runs, after the active-set method from the previous
//! active set.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus,
};

use super::enumeration::{Enumeration, Outcome};
use super::{DenseQp, QpError, QpSolution, QpSource, QpStatus};

/// The QP (4.53) solved by Clarabel 0.11 in its conic form `min ½ uᵀPu + qᵀu  s.t.
/// A u + s = b, s ≥ 0` with P = H (upper triangle), q = F and the rows (4.51)–(4.52) as one
/// nonnegative cone.
///
/// Built once for (n, rows): P is stored as a dense upper triangle and A as a dense matrix,
/// both in compressed-column form with explicit zeros, so the sparsity pattern never changes;
/// each [`solve`](Self::solve) that does not reuse the previous active set copies the new
/// values in and calls Clarabel's `update_P`, `update_q`, `update_A`, `update_b` and `solve`.
/// Settings (measured on this QP): static regularization 1e-12, maximum step fraction 0.95, at
/// most 50 iterations, no presolve (it would forbid updates), no time limit (it misbehaves
/// after updates), silent. The setup data
/// are all zero, so Clarabel's equilibration is the identity and stays valid for any update.
pub struct ClarabelSolver {
    n: usize,
    rows: usize,
    solver: DefaultSolver<f64>,
    /// Values of P's upper triangle, column by column (n(n+1)/2).
    p: Vec<f64>,
    q: Vec<f64>,
    /// Values of A, column by column (rows · n).
    a: Vec<f64>,
    b: Vec<f64>,
    exact: Enumeration,
    polish: bool,
    /// Whether [`solve`](Self::solve) first tries the previous active set.
    reuse: bool,
    /// The active set (bit r for row r) of the last exact answer, if the last solve gave one.
    previous: Option<u32>,
    solution: QpSolution,
}

impl std::fmt::Debug for ClarabelSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClarabelSolver")
            .field("n", &self.n)
            .field("rows", &self.rows)
            .field("solution", &self.solution)
            .finish_non_exhaustive()
    }
}

/// The most row exchanges the active-set method makes from the previous active set before
/// Clarabel runs: enough for the changes of a control step (one or two rows entering or
/// leaving), few enough to cost less than Clarabel when it fails.
const EXCHANGES: usize = 4;

/// Up to this many rows, a polishing that fails is followed by the exact enumeration
/// (at most 2^6 = 64 small solves, a few microseconds); above, Clarabel's iterate stays.
const ENUMERATED_AFTER_POLISH: usize = 6;

/// Clarabel settings for the real-time QP: with them none of the ill-conditioned instances of
/// `tests/qp.rs` (`clarabel_agrees_with_the_exact_solution_on_thesis_shaped_instances`) fails
/// (the static regularization 1e-12 instead of the default 1e-8, a shorter step fraction).
fn settings() -> Result<DefaultSettings<f64>, QpError> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .static_regularization_constant(1e-12)
        .max_step_fraction(0.95)
        .max_iter(50)
        .build()
        .map_err(|e| QpError::Clarabel(e.to_string()))
}

impl ClarabelSolver {
    /// A Clarabel solver of (4.53) for `n` variables and `rows` rows
    /// (1 ≤ rows ≤ [`MAX_ROWS`](super::MAX_ROWS), the bound of the exact fallback).
    pub fn new(n: usize, rows: usize) -> Result<Self, QpError> {
        let exact = Enumeration::new(n, rows)?;
        let nnz_p = n * (n + 1) / 2;
        let p_colptr = (0..=n).map(|j| j * (j + 1) / 2).collect();
        let p_rowval = (0..n).flat_map(|j| 0..=j).collect();
        let p = CscMatrix::new(n, n, p_colptr, p_rowval, vec![0.0; nnz_p]);
        let a_colptr = (0..=n).map(|j| j * rows).collect();
        let a_rowval = (0..n).flat_map(|_| 0..rows).collect();
        let a = CscMatrix::new(rows, n, a_colptr, a_rowval, vec![0.0; rows * n]);
        let q = vec![0.0; n];
        let b = vec![0.0; rows];
        let cones = [NonnegativeConeT(rows)];
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings()?)
            .map_err(|e| QpError::Clarabel(e.to_string()))?;
        if !solver.is_data_update_allowed() {
            return Err(QpError::Clarabel("data updates are not allowed".into()));
        }
        Ok(Self {
            n,
            rows,
            solver,
            p: p.nzval,
            q,
            a: a.nzval,
            b,
            exact,
            polish: true,
            reuse: true,
            previous: None,
            solution: QpSolution::new(n, rows),
        })
    }

    /// The same solver with the reuse of the previous active set on (default) or off; off,
    /// every [`solve`](Self::solve) calls Clarabel.
    pub fn with_active_set_reuse(mut self, reuse: bool) -> Self {
        self.reuse = reuse;
        self.previous = None;
        self
    }

    /// Whether [`solve`](Self::solve) tries the previous active set first.
    pub fn reuses_active_set(&self) -> bool {
        self.reuse
    }

    /// The same solver with polishing of Clarabel's answers on (default) or off; off, a
    /// `Solved` status returns Clarabel's iterate as it stopped ([`QpSource::Clarabel`]).
    pub fn with_polish(mut self, polish: bool) -> Self {
        self.polish = polish;
        self
    }

    /// Solves (4.53) for new data with the same (n, rows).
    ///
    /// Data of the wrong shape, or with a NaN or ±∞ in an entry that is read, are refused with
    /// an error before Clarabel sees them. Then, with active-set reuse on (the default), the
    /// KKT system is solved exactly on the active set of the previous solve's exact answer (the
    /// empty set if there is none); if the solution satisfies the KKT conditions of this
    /// problem to the exact solver's tolerance it is the optimum (H positive definite) and is
    /// returned at once, status `Solved`, 0 iterations ([`QpSource::Reused`]): one small solve
    /// instead of an interior-point run, and the same answer as the polished one below
    /// whenever Clarabel finds the same active set. At a control rate the active set rarely
    /// changes from one step to the next; when it does, the active-set method goes on from
    /// there, one row leaving (the most negative multiplier) or entering (the most violated
    /// row) per exchange, each new set checked the same way, at most 4 exchanges
    /// ([`QpSource::Exchanged`], also `Solved` with 0 iterations). Only if that fails does
    /// Clarabel run; the result carries its status and iteration
    /// count, and u is chosen as follows ([`QpSolution::source`] says which):
    ///
    /// 1. `Solved`: Clarabel's answer, polished: the KKT system of (4.53) solved exactly on
    ///    the rows Clarabel found active (ranked by multiplier over slack; usually one
    ///    (n + active rows)-square solve), kept if it satisfies the KKT conditions to the
    ///    exact solver's tolerance ([`QpSource::Polished`]). Polishing removes the error that
    ///    Clarabel's 1e-8 tolerances leave along the flat directions of an ill-conditioned H
    ///    (E loses rank near a singularity), up to 1e-2 in u on random thesis-shaped data. If
    ///    it fails (a nearly degenerate active set), problems of at most 6 rows get the exact
    ///    enumeration ([`QpSource::ActiveSet`]); otherwise, or if H is not positive definite,
    ///    Clarabel's iterate stays ([`QpSource::Clarabel`]). With
    ///    [`with_polish(false)`](Self::with_polish) the iterate is always returned.
    /// 2. Any other status: the exact [`ActiveSetSolver`](super::ActiveSetSolver) enumeration,
    ///    which needs H positive definite:
    ///    - (4.53) feasible: its exact optimum ([`QpSource::ActiveSet`]);
    ///    - `AlmostSolved` but infeasible to the exact solver's tolerance: Clarabel's
    ///      reduced-accuracy iterate ([`QpSource::Clarabel`]);
    ///    - infeasible: the optimum keeping the longest feasible block of leading rows
    ///      ([`QpSource::LeadingRows`]; rows are dropped from the last one up, and `kept = 0`
    ///      is the unconstrained minimizer −H⁻¹F).
    /// 3. H not positive definite: `AlmostSolved` keeps Clarabel's iterate; any other status is
    ///    the error [`QpError::Unsolved`].
    pub fn solve(&mut self, qp: &DenseQp) -> Result<&QpSolution, QpError> {
        let (n, rows) = (self.n, self.rows);
        // Kept again only if this solve ends with an exact answer.
        let previous = self.previous.take();
        qp.validate(n, rows)?;
        if self.reuse {
            let out = &mut self.solution;
            let guess = previous.unwrap_or(0);
            if let Some(made) = self.exact.exchange(qp, guess, EXCHANGES, out) {
                out.status = QpStatus::Solved;
                out.iterations = 0;
                out.source = match (previous, made) {
                    (Some(_), 0) => QpSource::Reused,
                    _ => QpSource::Exchanged,
                };
                self.previous = Some(self.exact.active_set());
                return Ok(&self.solution);
            }
        }
        let mut k = 0;
        for j in 0..n {
            for i in 0..=j {
                self.p[k] = qp.h[(i, j)];
                k += 1;
            }
        }
        self.q.copy_from_slice(qp.f.as_slice());
        self.a.copy_from_slice(qp.a.as_slice()); // nalgebra is column-major, as CSC
        self.b.copy_from_slice(qp.b.as_slice());
        let clarabel = |e: clarabel::solver::DataUpdateError| QpError::Clarabel(e.to_string());
        self.solver.update_P(&self.p).map_err(clarabel)?;
        self.solver.update_q(&self.q).map_err(clarabel)?;
        self.solver.update_A(&self.a).map_err(clarabel)?;
        self.solver.update_b(&self.b).map_err(clarabel)?;
        self.solver.solve();

        let result = &self.solver.solution;
        let status = map_status(result.status);
        let iterations = result.iterations;
        let finite = result.x.iter().chain(&result.z).all(|v| v.is_finite());
        let out = &mut self.solution;
        if status == QpStatus::Solved && finite {
            out.u.as_mut_slice().copy_from_slice(&result.x);
            out.multipliers.as_mut_slice().copy_from_slice(&result.z);
            out.source = QpSource::Clarabel;
            let (z, s) = (&result.z, &result.s);
            if self.polish {
                if self.exact.polish(qp, z, s, out) {
                    out.source = QpSource::Polished;
                } else if rows <= ENUMERATED_AFTER_POLISH {
                    match self.exact.solve_into(qp, out) {
                        Ok(Outcome::Solved) => {}
                        Ok(Outcome::Infeasible) => {
                            out.u.as_mut_slice().copy_from_slice(&result.x);
                            out.multipliers.as_mut_slice().copy_from_slice(&result.z);
                            out.source = QpSource::Clarabel;
                        }
                        Err(_) => {} // H not positive definite: Clarabel's iterate stays
                    }
                }
            }
        } else {
            let almost = status == QpStatus::AlmostSolved && finite;
            match self.exact.solve_into(qp, out) {
                Ok(Outcome::Solved) => {}
                Ok(Outcome::Infeasible) | Err(QpError::NotPositiveDefinite) if almost => {
                    out.u.as_mut_slice().copy_from_slice(&result.x);
                    out.multipliers.as_mut_slice().copy_from_slice(&result.z);
                    out.source = QpSource::Clarabel;
                }
                Ok(Outcome::Infeasible) => {} // solve_into set the source
                Err(QpError::NotPositiveDefinite) => return Err(QpError::Unsolved { status }),
                Err(e) => return Err(e),
            }
        }
        out.status = status;
        out.iterations = iterations;
        self.previous = match out.source {
            QpSource::Polished | QpSource::ActiveSet => Some(self.exact.active_set()),
            _ => None,
        };
        Ok(&self.solution)
    }
}

/// Clarabel's status as ours, one to one.
fn map_status(status: SolverStatus) -> QpStatus {
    match status {
        SolverStatus::Unsolved => QpStatus::Unsolved,
        SolverStatus::Solved => QpStatus::Solved,
        SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
        SolverStatus::PrimalInfeasible => QpStatus::PrimalInfeasible,
        SolverStatus::DualInfeasible => QpStatus::DualInfeasible,
        SolverStatus::AlmostPrimalInfeasible => QpStatus::AlmostPrimalInfeasible,
        SolverStatus::AlmostDualInfeasible => QpStatus::AlmostDualInfeasible,
        SolverStatus::MaxIterations => QpStatus::MaxIterations,
        SolverStatus::MaxTime => QpStatus::MaxTime,
        SolverStatus::NumericalError => QpStatus::NumericalError,
        SolverStatus::InsufficientProgress => QpStatus::InsufficientProgress,
        SolverStatus::CallbackTerminated => QpStatus::CallbackTerminated,
    }
}
