//! The active-set method from a guessed active set: rows exchanged one at a time, each
//! candidate certified by the KKT check of the enumeration.

use super::Enumeration;
use crate::qp::{DenseQp, QpSolution};

/// A violation of the KKT conditions worth an exchange: where (a position in the active set,
/// or a row) and its measure.
type Violation = Option<(usize, f64)>;

impl Enumeration {
    /// The active-set method of (4.53) started from `guess` (bit r for row r; the previous
    /// solve's active set, or 0): the KKT system solved exactly on the set, its solution
    /// written into `out` (u and multipliers) if it satisfies the KKT conditions of the full
    /// problem to the tolerance — then it is the optimum, H being positive definite; otherwise
    /// one row exchanged and the new set tried, at most `exchanges` times. The exchange is the
    /// worse of the two sign violations, each measured as in the score (the step in u it
    /// causes, see [`ActiveSetSolver::with_tolerance`](crate::qp::ActiveSetSolver::with_tolerance)):
    /// the most negative multiplier's row leaves the set, or the most violated inactive row
    /// enters it. Returns the number of exchanges made (0: the guess itself passed), or `None`
    /// if no set passed, a KKT system was singular, the set would exceed n rows, or H is not
    /// positive definite. At most `exchanges + 1` solves of at most (2n)-square systems.
    pub(in crate::qp) fn exchange(
        &mut self,
        qp: &DenseQp,
        guess: u32,
        exchanges: usize,
        out: &mut QpSolution,
    ) -> Option<usize> {
        self.load(qp);
        self.factor().ok()?;
        let (n, rows) = (self.n, self.rows);
        let mut k = 0;
        for r in (0..rows).filter(|r| guess & (1 << r) != 0) {
            if k == n {
                return None;
            }
            self.set[k] = r;
            k += 1;
        }
        for made in 0..=exchanges {
            if !self.solve_kkt(k) {
                return None;
            }
            if self.accept_solved(k, out) {
                return Some(made);
            }
            let (leave, enter) = self.worst_violations(k);
            match (leave, enter) {
                (Some((p, drop)), enter) if enter.is_none_or(|(_, add)| drop >= add) => {
                    self.set.copy_within(p + 1..k, p);
                    k -= 1;
                }
                (_, Some((r, _))) if k < n => {
                    let p = self.set[..k].partition_point(|&s| s < r);
                    self.set.copy_within(p..k, p + 1);
                    self.set[p] = r;
                    k += 1;
                }
                _ => return None,
            }
        }
        None
    }

    /// For the candidate in `x` (active set of size `k`): the position in `set` of the most
    /// negative multiplier and the inactive row most violated, each with its measure (the
    /// step in u it causes relative to 1 + ‖u‖∞), if it exceeds the tolerance.
    fn worst_violations(&mut self, k: usize) -> (Violation, Violation) {
        let n = self.n;
        let (u, lambda) = self.x[..n + k].split_at(n);
        let u_scale = 1.0 + u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let tolerance = self.tolerance;
        let above = |worst: Violation, i: usize, v: f64| match worst {
            Some((_, w)) if w >= v => worst,
            _ if v > tolerance => Some((i, v)),
            _ => worst,
        };
        let mut leave = None;
        for (p, &r) in self.set[..k].iter().enumerate() {
            // A nonnegative multiplier is no violation: no solve is needed.
            if lambda[p] < 0.0 {
                let (reach, _) = self.steps.of(&self.chol, &self.a[r * n..(r + 1) * n], r);
                leave = above(leave, p, -lambda[p] * reach / u_scale);
            }
        }
        let mut enter = None;
        let mut p = 0;
        for r in 0..self.rows {
            if p < k && self.set[p] == r {
                p += 1;
                continue;
            }
            let (mut s, mut scale) = (-self.b[r], 1.0 + self.b[r].abs());
            for (a, uj) in self.a[r * n..(r + 1) * n].iter().zip(u) {
                let t = a * uj;
                s += t;
                scale += t.abs();
            }
            if s > 0.0 {
                let (reach, curvature) = self.steps.of(&self.chol, &self.a[r * n..(r + 1) * n], r);
                let step = if curvature > 0.0 {
                    s * reach / curvature / u_scale
                } else {
                    s / scale
                };
                enter = above(enter, r, step.max(s / scale));
            }
        }
        (leave, enter)
    }
}
