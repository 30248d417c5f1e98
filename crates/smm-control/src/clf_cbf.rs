//! The CLF-CBF-QP (4.48)–(4.53): the input `ũ` of pose tracking chosen to stay as close as
//! possible to the linearizing one, `min ½ |E ũ − b|² + ½ p_δ δ²` (4.49)–(4.50), subject to the
//! CLF row relaxed by `δ` and to hard barrier rows (4.52):
//!
//! - CLF: `ψ₀ + ψ₁ᵀ ũ ≤ δ` (4.47). From the CLF (3.92), `V̇ = Σ_X ω̃_eᵀ K̃ (E_X ũ + Ξ_X) +
//!   p_X ω̃_eᵀ vec~((q_e* (q_e − 1)^S)^S)` over the tracked bodies X, and the condition is
//!   `V̇ ≤ −W` with `W = Σ_X k_X |ω̃_{e,X}|²` positive, the sign `docs/thesis-errata.md` explains — (4.45) prints
//!   `W` negative, which with (4.46) would let V grow. So `ψ₁ᵀ = Σ ω̃_eᵀ K̃ E_X` and
//!   `ψ₀ = Σ ω̃_eᵀ (K̃ Ξ_X + p_X pull_X) + k_X |ω̃_e|²`. With `δ = 0` and `E ũ = b` this is
//!   (3.98) itself.
//! - Barriers: one row per [`Barrier`], `a ũ ≤ b` (4.44), in the order given.
//! - Torque bounds (optional, [`ClfCbfQp::with_torque_bounds`]; the thesis names actuator
//!   limits as future work): `|ũ_j| ≤ τ_j` as the two rows `ũ_j ≤ τ_j`, `−ũ_j ≤ τ_j` per
//!   input j, after the barrier rows.
//!
//! Row order is priority order: when (4.53) is infeasible, the QP's fallback
//! ([`QpSource::LeadingRows`]) keeps the longest feasible block of leading rows, i.e. drops rows
//! from the last one up. The CLF row, relaxed by `δ`, is never the cause. The torque bounds
//! alone are always feasible (`ũ = 0` satisfies them), so an infeasible problem is barriers
//! against barriers or barriers against bounds, and the torque bounds are dropped first:
//! a dropped torque bound asks for more than the actuator gives, which saturates the command
//! (a tracking error the CLF then corrects), whereas a dropped barrier lets the arm run into
//! the singularity, where the feedback linearization itself breaks down and no torque would
//! save it. Within the bounds block the rows are `[+ũ₀, −ũ₀, +ũ₁, −ũ₁, …]`, so the bounds
//! of the last inputs go first.

use nalgebra::{DMatrix, DMatrixView, DVector};

use crate::barrier::Barrier;
use crate::error::ControlError;
use crate::qp::{ClarabelSolver, DenseQp, MAX_ROWS, QpError, QpSource, QpStatus};

/// What the last QP solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QpReport {
    /// The CLF relaxation `δ`.
    pub delta: f64,
    /// The QP's status: Clarabel's when it ran, `Solved` for a reused active set.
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
    /// `τ_j` of the torque bounds `|ũ_j| ≤ τ_j`; empty without them.
    torque_bounds: Vec<f64>,
    report: Option<QpReport>,
}

impl std::fmt::Debug for ClfCbfQp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClfCbfQp")
            .field("p_delta", &self.p_delta)
            .field("barriers", &self.barriers.len())
            .field("torque_bounds", &self.torque_bounds)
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
            torque_bounds: Vec::new(),
            report: None,
        })
    }

    /// The same QP with the reuse of the previous step's active set on (the default) or off
    /// (Clarabel at every step): see [`ClarabelSolver::solve`]. Either way the answer is the
    /// optimum of (4.53) to the exact solver's tolerance; off, it costs an interior-point run
    /// per step.
    pub fn with_active_set_reuse(self, reuse: bool) -> Self {
        Self {
            solver: self.solver.with_active_set_reuse(reuse),
            report: None,
            ..self
        }
    }

    /// The same QP with the torque bounds `|ũ_j| ≤ τ_j`, `bounds[j] = τ_j` for each of the m
    /// inputs: 2m rows `ũ_j ≤ τ_j`, `−ũ_j ≤ τ_j` after the barrier rows, so that the
    /// infeasibility fallback drops them before any barrier (see the module docs for why).
    /// The rows are rewritten at every solve, without allocation.
    ///
    /// Refused ([`ControlError::Settings`]) if `bounds` does not have m entries or one is not
    /// positive and finite (an input without a limit takes a large finite bound), and
    /// ([`ControlError::Qp`] with [`QpError::Size`]) if the rows would exceed [`MAX_ROWS`]:
    /// `1 + barriers + 2m ≤ 20`, i.e. m ≤ 8 with the thesis's two barriers. Calling it again
    /// replaces the bounds. With many rows the exact fallback is slow: 17 rows enumerate
    /// about 10⁵ active sets (tens of ms) when Clarabel does not report `Solved`.
    pub fn with_torque_bounds(mut self, bounds: &[f64]) -> Result<Self, ControlError> {
        let m = self.psi1.len();
        if bounds.len() != m {
            return Err(ControlError::Settings(format!(
                "{} torque bounds for {m} inputs",
                bounds.len()
            )));
        }
        if let Some((j, tau)) = bounds
            .iter()
            .enumerate()
            .find(|(_, t)| !(**t > 0.0 && t.is_finite()))
        {
            return Err(ControlError::Settings(format!(
                "torque bound {j} must be positive and finite, got {tau}"
            )));
        }
        let rows = 1 + self.barriers.len() + 2 * m;
        if rows > MAX_ROWS {
            return Err(QpError::Size { n: m + 1, rows }.into());
        }
        let reuse = self.solver.reuses_active_set();
        self.solver = ClarabelSolver::new(m + 1, rows)?.with_active_set_reuse(reuse);
        self.qp = DenseQp::zeros(m + 1, rows);
        self.torque_bounds = bounds.to_vec();
        self.report = None;
        Ok(self)
    }

    /// The torque bounds `τ_j` (empty without them).
    pub fn torque_bounds(&self) -> &[f64] {
        &self.torque_bounds
    }

    /// Index of the first torque-bound row in A ũ ≤ b (`1 + barriers`); rows
    /// `first + 2j` and `first + 2j + 1` bound `+ũ_j` and `−ũ_j`.
    pub fn first_torque_bound_row(&self) -> usize {
        1 + self.barriers.len()
    }

    /// The data of the last QP (4.53) solved (all zero before the first solve): rows as in the
    /// module docs. For inspection and for benchmarking the solver alone.
    pub fn problem(&self) -> &DenseQp {
        &self.qp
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
    /// (Clarabel's own timer makes one small allocation whenever it runs).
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
        // (4.49)–(4.50): H = blockdiag(EᵀE, p_δ), F = [−Eᵀ b; 0], by dot products of the
        // columns of E (the numbers of nalgebra's products EᵀE, Eᵀb), each entry of the
        // symmetric EᵀE computed once; the CLF row's ψ₁ = Eᵀ clf_weights.
        let h = &mut self.qp.h;
        for j in 0..m {
            let e_j = e.column(j);
            for i in 0..j {
                let v = e.column(i).dot(&e_j);
                h[(i, j)] = v;
                h[(j, i)] = v;
            }
            h[(j, j)] = e_j.dot(&e_j);
            h[(m, j)] = 0.0;
            h[(j, m)] = 0.0;
            self.qp.f[j] = -e_j.dot(b);
            self.psi1[j] = e_j.dot(clf_weights);
        }
        h[(m, m)] = self.p_delta;
        self.qp.f[m] = 0.0;
        // (4.52), CLF row: ψ₁ᵀ ũ − δ ≤ −ψ₀.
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
        let first = self.first_torque_bound_row();
        for (j, &tau) in self.torque_bounds.iter().enumerate() {
            for (r, sign) in [(first + 2 * j, 1.0), (first + 2 * j + 1, -1.0)] {
                self.qp.a.row_mut(r).fill(0.0);
                self.qp.a[(r, j)] = sign;
                self.qp.b[r] = tau;
            }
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
