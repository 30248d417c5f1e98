//! The CLF-CBF-QP (4.48)–(4.53): the input `ũ` of pose tracking chosen to stay as close as
//! possible to the linearizing one, `min ½ |E ũ − b|² + ½ p_δ δ²` (4.49)–(4.50), subject to the
//! CLF row relaxed by `δ` and to hard barrier rows (4.52):
//!
//! - CLF: `ψ₀ + ψ₁ᵀ ũ ≤ δ` (4.47). From the CLF (3.92), `V̇ = Σ_X ω̃_eᵀ K̃ (E_X ũ + Ξ_X) +
//!   p_X ω̃_eᵀ vec~((q_e* (q_e − 1)^S)^S)` over the tracked bodies X, and the condition is
//!   `V̇ ≤ −W` with `W = Σ_X k_X |ω̃_{e,X}|²` positive: the sign FACTS.md records — (4.45) prints
//!   `W` negative, which with (4.46) would let V grow. So `ψ₁ᵀ = Σ ω̃_eᵀ K̃ E_X` and
//!   `ψ₀ = Σ ω̃_eᵀ (K̃ Ξ_X + p_X pull_X) + k_X |ω̃_e|²`. With `δ = 0` and `E ũ = b` this is
//!   (3.98) itself.
//! - Barriers: one row per [`Barrier`], `a ũ ≤ b` (4.44), in the order given (the QP's
//!   infeasibility fallback drops rows from the last one).

use nalgebra::{DMatrix, DMatrixView, DVector};

use crate::barrier::Barrier;
use crate::error::ControlError;
use crate::qp::{ClarabelSolver, DenseQp, QpSource, QpStatus};

/// What the last QP solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QpReport {
    /// The CLF relaxation `δ`.
    pub delta: f64,
    /// Clarabel's status.
    pub status: QpStatus,
    /// What produced the answer (Clarabel, polished, or a fallback).
    pub source: QpSource,
    /// Interior-point iterations.
    pub iterations: u32,
    /// `ψ₀ + ψ₁ᵀ ũ`: the CLF row's left-hand side, `V̇ + W` at the command.
    pub clf_margin: f64,
}

/// The QP, its barriers and its solver, sized once for `m` inputs.
pub struct ClfCbfQp {
    /// `p_δ` of (4.50), the price of relaxing the CLF row.
    pub p_delta: f64,
    barriers: Vec<Box<dyn Barrier + Send>>,
    qp: DenseQp,
    solver: ClarabelSolver,
    psi1: DVector<f64>,
    report: Option<QpReport>,
}

impl std::fmt::Debug for ClfCbfQp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClfCbfQp")
            .field("p_delta", &self.p_delta)
            .field("barriers", &self.barriers.len())
            .field("report", &self.report)
            .finish()
    }
}

impl ClfCbfQp {
    /// A QP for `m` inputs with `p_δ` and the `barriers` (possibly none).
    pub fn new(
        m: usize,
        p_delta: f64,
        barriers: Vec<Box<dyn Barrier + Send>>,
    ) -> Result<Self, ControlError> {
        if !(p_delta > 0.0 && p_delta.is_finite()) {
            return Err(ControlError::Settings(format!(
                "p_delta must be positive and finite, got {p_delta}"
            )));
        }
        let rows = 1 + barriers.len();
        let solver = ClarabelSolver::new(m + 1, rows)?;
        Ok(Self {
            p_delta,
            barriers,
            qp: DenseQp::zeros(m + 1, rows),
            solver,
            psi1: DVector::zeros(m),
            report: None,
        })
    }

    /// The barriers, in row order.
    pub fn barriers(&self) -> &[Box<dyn Barrier + Send>] {
        &self.barriers
    }

    /// The last solve's report.
    pub fn report(&self) -> Option<QpReport> {
        self.report
    }

    /// Solves (4.53) for `ũ` given the tracking system `E ũ = b`, the CLF terms `ψ₀` and
    /// `clf_weights = [K̃_B ω̃_{e,B}; K̃_8 ω̃_{e,8}]` (so `ψ₁ = Eᵀ clf_weights`), and the joint
    /// state and maps the barriers need; writes `ũ` into `u`. No allocation in our code
    /// (Clarabel's own timer makes one small allocation per solve).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve(
        &mut self,
        e: &DMatrix<f64>,
        b: &DVector<f64>,
        clf_weights: &DVector<f64>,
        psi0: f64,
        gamma: &[f64],
        gamma_dot: &[f64],
        drift: &[f64],
        input_map: DMatrixView<'_, f64>,
        u: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        let m = u.len();
        // (4.49)–(4.50): H = blockdiag(EᵀE, p_δ), F = [−Eᵀ b; 0].
        self.qp.h.fill(0.0);
        self.qp.h.view_mut((0, 0), (m, m)).gemm_tr(1.0, e, e, 0.0);
        self.qp.h[(m, m)] = self.p_delta;
        self.qp.f.rows_mut(0, m).gemv_tr(-1.0, e, b, 0.0);
        self.qp.f[m] = 0.0;
        // (4.52), CLF row: ψ₁ᵀ ũ − δ ≤ −ψ₀.
        self.psi1.gemv_tr(1.0, e, clf_weights, 0.0);
        for c in 0..m {
            self.qp.a[(0, c)] = self.psi1[c];
        }
        self.qp.a[(0, m)] = -1.0;
        self.qp.b[0] = -psi0;
        for (k, barrier) in self.barriers.iter().enumerate() {
            let mut a_row = self.qp.a.row_mut(k + 1);
            let row = a_row.columns_mut(0, m);
            let bound = barrier.write_row(gamma, gamma_dot, drift, input_map, row)?;
            self.qp.a[(k + 1, m)] = 0.0;
            self.qp.b[k + 1] = bound;
        }
        let solution = self.solver.solve(&self.qp)?;
        u.copy_from(&solution.u.rows(0, m));
        self.report = Some(QpReport {
            delta: solution.u[m],
            status: solution.status,
            source: solution.source,
            iterations: solution.iterations,
            clf_margin: psi0 + self.psi1.dot(u),
        });
        Ok(())
    }
}
