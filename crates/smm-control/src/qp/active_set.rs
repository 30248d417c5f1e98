//! The exact solver of (4.53) by enumeration of active sets.
//!
//! For every subset S of the rows with at most n members, the equality-constrained problem
//! on S has the KKT system
//!
//! ```text
//! ┌ H    A_Sᵀ ┐ ┌ u   ┐   ┌ −F  ┐
//! └ A_S  0    ┘ └ λ_S ┘ = └ b_S ┘ ,
//! ```
//!
//! solved by Gaussian elimination with partial pivoting in a preallocated buffer (a singular
//! system, from dependent rows, is skipped). Each solution is scored by its KKT residual for
//! (4.53) — stationarity H u + F + Aᵀλ = 0, primal feasibility A u ≤ b, λ ≥ 0 — as described
//! at [`ActiveSetSolver::with_tolerance`]. A candidate scoring below the tolerance is a KKT
//! point and, H being positive definite, the unique optimum; the enumeration keeps the
//! best-scoring one. (Solving the full KKT system, rather than the range-space system
//! A_S H⁻¹ A_Sᵀ λ_S = A_S u₀ − b_S, keeps the accuracy when H is ill-conditioned: the
//! range-space matrix squares its condition number. On 5000 random thesis-shaped instances
//! with cond(H) up to ~1e8 the optimum scored at most 2e-12.)

use super::enumeration::Enumeration;
use super::{DenseQp, QpError, QpSolution};

/// The exact solver of the QP (4.53) for H positive definite: enumeration of the active sets
/// of A u ≤ b (4.51), keeping the KKT point. Sized once for (n, rows); `solve` allocates
/// nothing. It costs one (n + |S|)-square elimination per subset S of at most n rows: 8 for
/// the thesis's three rows (about a microsecond), about 10⁵ for 17 rows (tens of ms).
///
/// When (4.53) is infeasible the result has status `PrimalInfeasible` and u from the fallback
/// [`QpSource::LeadingRows`](super::QpSource::LeadingRows): the exact solution with the most leading rows that are feasible.
#[derive(Clone, Debug)]
pub struct ActiveSetSolver {
    core: Enumeration,
    solution: QpSolution,
}

impl ActiveSetSolver {
    /// An exact solver of (4.53) for `n` variables and `rows` rows (1 ≤ rows ≤ [`MAX_ROWS`](super::MAX_ROWS)).
    pub fn new(n: usize, rows: usize) -> Result<Self, QpError> {
        Ok(Self {
            core: Enumeration::new(n, rows)?,
            solution: QpSolution::new(n, rows),
        })
    }

    /// The same solver with another tolerance on the KKT residual of a candidate (default
    /// 1e-9). The residual is the largest of: each equation (stationarity H u + F + Aᵀλ = 0,
    /// equality on the active rows) relative to 1 plus the magnitudes of its terms; each
    /// violated inactive row rᵢ = (A u − b)ᵢ > 0 relative to the same, and as the step that
    /// would restore it, rᵢ ‖H⁻¹aᵢ‖∞ / (aᵢᵀH⁻¹aᵢ) / (1 + ‖u‖∞); each negative multiplier as
    /// the step it causes, |λᵢ| ‖H⁻¹aᵢ‖∞ / (1 + ‖u‖∞). The last two see a wrong active set
    /// whose residuals are tiny but whose u is far off, as happens with an ill-conditioned H.
    /// A non-positive or non-finite value is ignored.
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        if tolerance.is_finite() && tolerance > 0.0 {
            self.core.set_tolerance(tolerance);
        }
        self
    }

    /// Solves (4.53) exactly. Errors: data of the wrong shape or not finite, or H not positive
    /// definite. An infeasible problem is not an error: see [`QpSource::LeadingRows`](super::QpSource::LeadingRows).
    pub fn solve(&mut self, qp: &DenseQp) -> Result<&QpSolution, QpError> {
        qp.validate(self.core.n(), self.core.rows())?;
        self.core.solve_into(qp, &mut self.solution)?;
        Ok(&self.solution)
    }
}
