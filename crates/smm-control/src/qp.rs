//! The real-time quadratic program of the CLF-CBF controller, (4.53):
//!
//! ```text
//! u* = argmin ½ uᵀ H u + Fᵀ u   subject to   A u ≤ b,
//! ```
//!
//! with, in the thesis, u = [ũ; δ] ∈ ℝ^{m+1} (m = 7 joint inputs and the relaxation δ of the CLF
//! row), H and F from the cost (4.49)–(4.50) and the three rows of A and b from the CLF and the
//! two barriers (4.51)–(4.52). Here the number of variables n and of rows are chosen once, at
//! construction, so a controller can append rows of its own (torque bounds, more barriers).
//!
//! Two solvers share one problem type, [`DenseQp`], and one result type, [`QpSolution`]:
//!
//! - [`ClarabelSolver`], the real-time path: one Clarabel interior-point solver set up once for
//!   a fixed dense sparsity pattern, then updated with new values and re-solved whenever it
//!   runs, its answer polished by one exact KKT solve on the active set it found; any status
//!   other than `Solved` goes through the documented fallback of [`ClarabelSolver::solve`].
//!   Before calling Clarabel it tries the previous solve's active set, kept if it passes the
//!   KKT conditions of the new data, and then a few exchanges of one row from it (the
//!   active-set method), each set checked the same way: at a control rate Clarabel then runs
//!   only when the active set changes by more than those exchanges reach.
//! - [`ActiveSetSolver`], exact: it enumerates the active sets (at most 2^rows of them) and
//!   keeps the one satisfying the KKT conditions. It is the cross-check of the tests and
//!   Clarabel's fallback.
//!
//! Neither allocates in `solve` (Clarabel itself allocates a few bytes for its timers).

mod active_set;
mod enumeration;
mod interior_point;

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

pub use active_set::ActiveSetSolver;
pub use interior_point::ClarabelSolver;

/// The most rows of A u ≤ b (4.51) either solver accepts: the exact solver and the fallback
/// enumerate up to 2^`MAX_ROWS` active sets (those of at most n rows).
pub const MAX_ROWS: usize = 20;

/// The data of the quadratic program (4.53), `min ½ uᵀ H u + Fᵀ u  s.t.  A u ≤ b`, with H and F
/// as in (4.49)–(4.50) and A, b as in (4.51)–(4.52) for the thesis's controller.
///
/// Both solvers read H from its upper triangle only (the lower one is ignored), as Clarabel
/// does. Every entry must be finite: a bound that should not bind is a large finite number,
/// never `f64::INFINITY`.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseQp {
    /// Cost Hessian H (n × n), symmetric positive semidefinite; (4.50).
    pub h: DMatrix<f64>,
    /// Linear cost F (n); (4.50).
    pub f: DVector<f64>,
    /// Constraint matrix A (rows × n); (4.52).
    pub a: DMatrix<f64>,
    /// Right-hand side b (rows); (4.52).
    pub b: DVector<f64>,
}

impl DenseQp {
    /// All-zero data of the QP (4.53) with `n` variables and `rows` constraint rows.
    pub fn zeros(n: usize, rows: usize) -> Self {
        Self {
            h: DMatrix::zeros(n, n),
            f: DVector::zeros(n),
            a: DMatrix::zeros(rows, n),
            b: DVector::zeros(rows),
        }
    }

    /// The number of variables n of u in (4.53) (8 in the thesis: ũ and δ).
    pub fn n(&self) -> usize {
        self.f.len()
    }

    /// The number of rows of A u ≤ b in (4.51) (3 in the thesis).
    pub fn rows(&self) -> usize {
        self.b.len()
    }

    /// Checks the shapes against a solver's (n, rows) and that every entry read is finite.
    fn validate(&self, n: usize, rows: usize) -> Result<(), QpError> {
        let shapes = [
            ("H", self.h.shape(), (n, n)),
            ("F", self.f.shape(), (n, 1)),
            ("A", self.a.shape(), (rows, n)),
            ("b", self.b.shape(), (rows, 1)),
        ];
        for (field, found, expected) in shapes {
            if found != expected {
                return Err(QpError::Shape {
                    field,
                    expected,
                    found,
                });
            }
        }
        for j in 0..n {
            for i in 0..=j {
                if !self.h[(i, j)].is_finite() {
                    return Err(QpError::NonFinite {
                        field: "H",
                        row: i,
                        col: j,
                    });
                }
            }
        }
        // Column-major storage: entry k is (k mod rows, k div rows).
        let others = [
            ("F", self.f.as_slice(), n),
            ("A", self.a.as_slice(), rows),
            ("b", self.b.as_slice(), rows),
        ];
        for (field, values, nrows) in others {
            if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                return Err(QpError::NonFinite {
                    field,
                    row: k % nrows,
                    col: k / nrows,
                });
            }
        }
        Ok(())
    }
}

/// The outcome reported for the QP (4.53). [`ClarabelSolver`] reports Clarabel's own status
/// (mapped one to one); [`ActiveSetSolver`] reports `Solved` or `PrimalInfeasible`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum QpStatus {
    /// The solver has not run yet.
    Unsolved,
    /// Solved to the solver's full accuracy.
    Solved,
    /// Solved to Clarabel's reduced accuracy.
    AlmostSolved,
    /// No u satisfies A u ≤ b.
    PrimalInfeasible,
    /// The cost is unbounded below on the feasible set (H singular).
    DualInfeasible,
    /// `PrimalInfeasible` at reduced accuracy.
    AlmostPrimalInfeasible,
    /// `DualInfeasible` at reduced accuracy.
    AlmostDualInfeasible,
    /// Clarabel hit its iteration limit (50).
    MaxIterations,
    /// Clarabel hit a time limit (never set by [`ClarabelSolver`]).
    MaxTime,
    /// Clarabel stopped on a numerical error.
    NumericalError,
    /// Clarabel stopped for lack of progress.
    InsufficientProgress,
    /// Clarabel was stopped by a user callback (never set by [`ClarabelSolver`]).
    CallbackTerminated,
}

/// Where a [`QpSolution`]'s u, the minimizer of (4.53), comes from. From [`ClarabelSolver`],
/// `LeadingRows`, and `ActiveSet` or `Clarabel` with a status other than `Solved`, are
/// fallbacks (see [`ClarabelSolver::solve`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum QpSource {
    /// Clarabel's interior-point iterate as it stopped (accurate to its tolerances, 1e-8;
    /// along flat directions of an ill-conditioned H that can leave u off by far more).
    Clarabel,
    /// Clarabel's answer polished: the exact solution of the KKT system on the active set
    /// Clarabel identified (the rows whose multiplier exceeds their slack), kept because it
    /// satisfies the KKT conditions of (4.53) to the exact solver's tolerance.
    Polished,
    /// The active set of the previous solve's exact answer, kept because the exact solution
    /// of the KKT system on it satisfies the KKT conditions of this problem to the exact
    /// solver's tolerance: the optimum, found without calling Clarabel (see
    /// [`ClarabelSolver::solve`]).
    Reused,
    /// The active-set method run from the previous solve's active set (from the empty set
    /// when there is none): rows exchanged one at a time until the exact solution of the KKT
    /// system on the set satisfies the KKT conditions of this problem to the exact solver's
    /// tolerance — the optimum, found without calling Clarabel (see [`ClarabelSolver::solve`]).
    Exchanged,
    /// The exact active-set enumeration of the full problem (4.53): the answer of
    /// [`ActiveSetSolver`]; from [`ClarabelSolver`], the fallback when Clarabel did not report
    /// `Solved` but the problem is feasible, or when polishing failed on a problem of few rows.
    ActiveSet,
    /// (4.53) is infeasible: u is the exact solution of the problem keeping only the first
    /// `kept` rows of A u ≤ b, the largest such leading block that is feasible. Rows are thus
    /// dropped from the last one up: list rows in decreasing priority. `kept = 0` means the
    /// unconstrained minimizer u = −H⁻¹F.
    LeadingRows {
        /// How many leading rows the returned u satisfies.
        kept: usize,
    },
}

/// The answer to the QP (4.53): u = [ũ; δ] in the thesis, with the multipliers of A u ≤ b.
#[derive(Clone, Debug, PartialEq)]
pub struct QpSolution {
    /// The returned minimizer u (n).
    pub u: DVector<f64>,
    /// Multipliers λ ≥ 0 of the rows (rows), so that H u + F + Aᵀ λ = 0 at the optimum; zero
    /// for the rows a fallback dropped.
    pub multipliers: DVector<f64>,
    /// The primary solver's status.
    pub status: QpStatus,
    /// Clarabel's interior-point iterations (0 from [`ActiveSetSolver`], and for
    /// [`QpSource::Reused`], when Clarabel did not run).
    pub iterations: u32,
    /// What produced u.
    pub source: QpSource,
}

impl QpSolution {
    fn new(n: usize, rows: usize) -> Self {
        Self {
            u: DVector::zeros(n),
            multipliers: DVector::zeros(rows),
            status: QpStatus::Unsolved,
            iterations: 0,
            source: QpSource::ActiveSet,
        }
    }
}

/// Why a solver of (4.53) refused its data or could not produce any u.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum QpError {
    /// A solver needs at least one variable and one row, and at most [`MAX_ROWS`] rows.
    #[error("a QP needs 1 or more variables and 1 to {MAX_ROWS} rows (got n = {n}, rows = {rows})")]
    Size {
        /// Variables asked for.
        n: usize,
        /// Rows asked for.
        rows: usize,
    },
    /// The data do not have the shape the solver was built for.
    #[error("{field} is {found:?}, the solver was built for {expected:?}")]
    Shape {
        /// "H", "F", "A" or "b".
        field: &'static str,
        /// (rows, columns) the solver expects.
        expected: (usize, usize),
        /// (rows, columns) found.
        found: (usize, usize),
    },
    /// An entry is NaN or ±∞ (the data never reach a solver).
    #[error("{field}[({row}, {col})] is not finite")]
    NonFinite {
        /// "H", "F", "A" or "b".
        field: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry (0 for vectors).
        col: usize,
    },
    /// The exact solver needs H positive definite (its Cholesky factorization failed).
    #[error("H is not positive definite")]
    NotPositiveDefinite,
    /// Clarabel did not solve (4.53) and no fallback applies: H is not positive definite.
    #[error("Clarabel reported {status:?} and H is not positive definite, so no fallback applies")]
    Unsolved {
        /// Clarabel's status.
        status: QpStatus,
    },
    /// The exact enumeration found no candidate passing its KKT check, not even the
    /// unconstrained minimizer: data so extreme that round-off defeats the check.
    #[error("no active set of (4.53) passed the exact solver's KKT check, not even the empty one")]
    NoCandidate,
    /// Clarabel refused its setup or a data update (not expected with this crate's settings).
    #[error("Clarabel: {0}")]
    Clarabel(String),
}
