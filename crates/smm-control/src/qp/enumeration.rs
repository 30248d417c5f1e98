//! The active-set enumeration behind [`ActiveSetSolver`](super::ActiveSetSolver) and the
//! fallback and polishing of [`ClarabelSolver`](super::ClarabelSolver); its method is
//! described in `active_set.rs`.

mod exchange;
mod polish;

use dq::cholesky::{cholesky_factor, cholesky_solve};

use super::{DenseQp, MAX_ROWS, QpError, QpSolution, QpSource, QpStatus};

/// Default tolerance of [`ActiveSetSolver`](super::ActiveSetSolver) on the scaled KKT residual.
const DEFAULT_TOLERANCE: f64 = 1e-9;

/// A pivot below this fraction of the largest entry of the KKT matrix means a singular system.
const PIVOT_TOLERANCE: f64 = 1e-14;

/// The enumeration and its preallocated buffers. Matrices are row-major in flat vectors.
#[derive(Clone, Debug)]
pub(super) struct Enumeration {
    n: usize,
    rows: usize,
    tolerance: f64,
    /// H, symmetric, from the upper triangle of the data (n × n).
    h: Vec<f64>,
    f: Vec<f64>,
    /// A (rows × n).
    a: Vec<f64>,
    b: Vec<f64>,
    /// Cholesky factor of H (n × n, [`dq::cholesky`]'s layout).
    chol: Vec<f64>,
    /// Per row, from one solve with `chol` when first asked for.
    steps: RowSteps,
    /// The KKT system [K | rhs] of one active set, (n + |S|) × (n + |S| + 1) at most.
    kkt: Vec<f64>,
    /// Its solution [u; λ_S].
    x: Vec<f64>,
    /// The current active set, in increasing order.
    set: Vec<usize>,
    /// Polishing: the rows by decreasing multiplier-to-slack ratio, and the ratios.
    order: Vec<usize>,
    ratio: Vec<f64>,
    /// The best candidate so far: u, all multipliers (zero off the set), its active set (bit r
    /// for row r) and its score.
    best_u: Vec<f64>,
    best_lambda: Vec<f64>,
    best_set: u32,
    best_score: f64,
}

/// What the enumeration found.
pub(super) enum Outcome {
    /// The optimum of the full problem.
    Solved,
    /// The full problem is infeasible: the optimum of a leading block of rows.
    Infeasible,
}

impl Enumeration {
    pub(super) fn new(n: usize, rows: usize) -> Result<Self, QpError> {
        if n == 0 || rows == 0 || rows > MAX_ROWS {
            return Err(QpError::Size { n, rows });
        }
        let size = n + rows.min(n);
        Ok(Self {
            n,
            rows,
            tolerance: DEFAULT_TOLERANCE,
            h: vec![0.0; n * n],
            f: vec![0.0; n],
            a: vec![0.0; rows * n],
            b: vec![0.0; rows],
            chol: vec![0.0; n * n],
            steps: RowSteps {
                w: vec![0.0; n],
                reach: vec![0.0; rows],
                curvature: vec![0.0; rows],
                solved: 0,
            },
            kkt: vec![0.0; size * (size + 1)],
            x: vec![0.0; size],
            set: vec![0; rows],
            order: vec![0; rows],
            ratio: vec![0.0; rows],
            best_u: vec![0.0; n],
            best_lambda: vec![0.0; rows],
            best_set: 0,
            best_score: f64::INFINITY,
        })
    }

    pub(super) fn n(&self) -> usize {
        self.n
    }

    pub(super) fn rows(&self) -> usize {
        self.rows
    }

    pub(super) fn set_tolerance(&mut self, tolerance: f64) {
        self.tolerance = tolerance;
    }

    /// The active set (bit r for row r) of the last answer written into a [`QpSolution`].
    pub(super) fn active_set(&self) -> u32 {
        self.best_set
    }

    /// Solves validated data: the full problem if it is feasible, else the longest feasible
    /// leading block of rows (always found: no rows at all is the unconstrained minimizer).
    /// Writes u, the multipliers, `status` (`Solved` / `PrimalInfeasible`), `iterations = 0`
    /// and `source`.
    pub(super) fn solve_into(
        &mut self,
        qp: &DenseQp,
        out: &mut QpSolution,
    ) -> Result<Outcome, QpError> {
        self.load(qp);
        self.factor()?;
        let mut kept = self.rows;
        while !self.search(kept) {
            // search(0) succeeds for positive-definite H and finite data; if round-off or
            // extreme data defeat even that, report it rather than wrap `kept` around.
            if kept == 0 {
                return Err(QpError::NoCandidate);
            }
            kept -= 1;
        }
        out.u.as_mut_slice().copy_from_slice(&self.best_u);
        out.multipliers
            .as_mut_slice()
            .copy_from_slice(&self.best_lambda);
        out.iterations = 0;
        let outcome = if kept == self.rows {
            out.status = QpStatus::Solved;
            out.source = QpSource::ActiveSet;
            Outcome::Solved
        } else {
            out.status = QpStatus::PrimalInfeasible;
            out.source = QpSource::LeadingRows { kept };
            Outcome::Infeasible
        };
        Ok(outcome)
    }

    /// Copies the data, H symmetrized from its upper triangle.
    fn load(&mut self, qp: &DenseQp) {
        let n = self.n;
        for j in 0..n {
            for i in 0..=j {
                self.h[i * n + j] = qp.h[(i, j)];
                self.h[j * n + i] = qp.h[(i, j)];
            }
            self.f[j] = qp.f[j];
        }
        for r in 0..self.rows {
            for k in 0..n {
                self.a[r * n + k] = qp.a[(r, k)];
            }
            self.b[r] = qp.b[r];
        }
    }

    /// Checks by a Cholesky factorization that H is positive definite, and forgets the rows'
    /// [`RowSteps`] of the last factor.
    fn factor(&mut self) -> Result<(), QpError> {
        let n = self.n;
        let max_diag = (0..n).map(|j| self.h[j * n + j].abs()).fold(0.0, f64::max);
        // H is symmetric, so its row-major entries are its column-major ones.
        let l = &mut self.chol;
        l.copy_from_slice(&self.h);
        let definite = cholesky_factor(l, n).is_some()
            && (0..n).all(|j| l[j * n + j] * l[j * n + j] > 1e-14 * max_diag);
        if !definite {
            return Err(QpError::NotPositiveDefinite);
        }
        self.steps.solved = 0;
        Ok(())
    }

    /// Tries every active set of at most n rows among the first `limit`, checking only those
    /// rows; true if a KKT point was found (kept in `best_*`).
    fn search(&mut self, limit: usize) -> bool {
        self.best_score = f64::INFINITY;
        for mask in 0u32..(1 << limit) {
            if mask.count_ones() as usize > self.n {
                continue;
            }
            let mut k = 0;
            for r in 0..limit {
                if mask & (1 << r) != 0 {
                    self.set[k] = r;
                    k += 1;
                }
            }
            if self.solve_kkt(k) {
                self.score(k, limit);
            }
        }
        self.best_score <= self.tolerance
    }

    /// Solves the KKT system of the first `k` entries of `set` into `x`; false if singular.
    fn solve_kkt(&mut self, k: usize) -> bool {
        let n = self.n;
        let size = n + k;
        let w = size + 1; // row stride of [K | rhs]
        let m = &mut self.kkt[..size * w];
        m.fill(0.0);
        for i in 0..n {
            m[i * w..i * w + n].copy_from_slice(&self.h[i * n..(i + 1) * n]);
            m[i * w + size] = -self.f[i];
        }
        for (p, &r) in self.set[..k].iter().enumerate() {
            let row = &self.a[r * n..(r + 1) * n];
            m[(n + p) * w..(n + p) * w + n].copy_from_slice(row);
            for (i, &v) in row.iter().enumerate() {
                m[i * w + n + p] = v;
            }
            m[(n + p) * w + size] = self.b[r];
        }
        let scale = m.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
        for c in 0..size {
            let mut p = c;
            for r in c + 1..size {
                if m[r * w + c].abs() > m[p * w + c].abs() {
                    p = r;
                }
            }
            let pivot = m[p * w + c];
            if !pivot.is_finite() || pivot.abs() <= PIVOT_TOLERANCE * scale {
                return false;
            }
            if p != c {
                for j in c..w {
                    m.swap(c * w + j, p * w + j);
                }
            }
            for r in c + 1..size {
                let (upper, lower) = m.split_at_mut(r * w);
                let (pivot_row, row) = (&upper[c * w..(c + 1) * w], &mut lower[..w]);
                let factor = row[c] / pivot;
                if factor != 0.0 {
                    for (x, y) in row[c + 1..].iter_mut().zip(&pivot_row[c + 1..]) {
                        *x -= factor * y;
                    }
                }
            }
        }
        for c in (0..size).rev() {
            let mut s = m[c * w + size];
            for j in c + 1..size {
                s -= m[c * w + j] * self.x[j];
            }
            self.x[c] = s / m[c * w + c];
        }
        true
    }

    /// Scores the candidate in `x` (active set of size `k`) by its KKT residual over the
    /// first `limit` rows (see [`ActiveSetSolver::with_tolerance`](super::ActiveSetSolver::with_tolerance)) and keeps it if it is the
    /// best so far.
    fn score(&mut self, k: usize, limit: usize) {
        let n = self.n;
        let (u, lambda) = self.x[..n + k].split_at(n);
        let u_scale = 1.0 + u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let mut score = 0.0_f64;
        for (p, &r) in self.set[..k].iter().enumerate() {
            // A nonnegative multiplier scores 0 or less here: no solve is needed.
            if lambda[p] < 0.0 {
                let (reach, _) = self.steps.of(&self.chol, &self.a[r * n..(r + 1) * n], r);
                score = score.max(-lambda[p] * reach / u_scale);
            }
        }
        let mut p = 0;
        for r in 0..limit {
            let (mut s, mut scale) = (-self.b[r], 1.0 + self.b[r].abs());
            for (a, uj) in self.a[r * n..(r + 1) * n].iter().zip(u) {
                let t = a * uj;
                s += t;
                scale += t.abs();
            }
            let active = p < k && self.set[p] == r;
            p += usize::from(active);
            if active {
                score = score.max(s.abs() / scale);
            } else if s > 0.0 {
                score = score.max(s / scale);
                let (reach, curvature) = self.steps.of(&self.chol, &self.a[r * n..(r + 1) * n], r);
                if curvature > 0.0 {
                    score = score.max(s * reach / curvature / u_scale);
                }
            }
        }
        if score >= self.best_score {
            return; // the sign conditions already rule it out
        }
        for i in 0..n {
            let (mut s, mut scale) = (self.f[i], 1.0 + self.f[i].abs());
            for (h, uj) in self.h[i * n..(i + 1) * n].iter().zip(u) {
                let t = h * uj;
                s += t;
                scale += t.abs();
            }
            for (p, &r) in self.set[..k].iter().enumerate() {
                let t = self.a[r * n + i] * lambda[p];
                s += t;
                scale += t.abs();
            }
            score = score.max(s.abs() / scale);
        }
        if score < self.best_score {
            self.best_score = score;
            self.best_u.copy_from_slice(u);
            self.best_lambda.fill(0.0);
            self.best_set = 0;
            for (p, &r) in self.set[..k].iter().enumerate() {
                self.best_lambda[r] = lambda[p];
                self.best_set |= 1 << r;
            }
        }
    }

    /// Solves the KKT system on the first `k` entries of `set` and, if its solution satisfies
    /// the KKT conditions of the full problem to the tolerance, writes it into `out` (u and
    /// multipliers) and returns true. Needs [`load`](Self::load) and [`factor`](Self::factor).
    fn accept_set(&mut self, k: usize, out: &mut QpSolution) -> bool {
        self.solve_kkt(k) && self.accept_solved(k, out)
    }

    /// The same for a KKT system already solved into `x` by [`solve_kkt`](Self::solve_kkt).
    fn accept_solved(&mut self, k: usize, out: &mut QpSolution) -> bool {
        self.best_score = f64::INFINITY;
        self.score(k, self.rows);
        if self.best_score > self.tolerance {
            return false;
        }
        out.u.as_mut_slice().copy_from_slice(&self.best_u);
        out.multipliers
            .as_mut_slice()
            .copy_from_slice(&self.best_lambda);
        true
    }
}

/// For each row i of A, how far u moves per unit of its multiplier (‖H⁻¹aᵢ‖∞) and
/// aᵢᵀH⁻¹aᵢ: one solve with the Cholesky factor of H, made when a score first asks for the
/// row after a factorization. The usual candidate (every multiplier nonnegative, no row
/// violated) asks for none.
#[derive(Clone, Debug)]
struct RowSteps {
    /// Scratch of the solve (n).
    w: Vec<f64>,
    reach: Vec<f64>,
    curvature: Vec<f64>,
    /// Bit r set: row r's values are those of the current factor.
    solved: u32,
}

impl RowSteps {
    /// Row `r`'s (‖H⁻¹a‖∞, aᵀH⁻¹a), `a` the row and `l` the factor of H.
    fn of(&mut self, l: &[f64], a: &[f64], r: usize) -> (f64, f64) {
        if self.solved & (1 << r) == 0 {
            let w = &mut self.w;
            w.copy_from_slice(a);
            cholesky_solve(l, w);
            self.reach[r] = w.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            self.curvature[r] = a.iter().zip(w.iter()).map(|(a, w)| a * w).sum();
            self.solved |= 1 << r;
        }
        (self.reach[r], self.curvature[r])
    }
}
