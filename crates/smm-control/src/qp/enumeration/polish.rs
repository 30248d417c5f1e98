//! Polishing of an interior-point answer by one exact KKT solve on its active set.

use super::Enumeration;
use crate::qp::{DenseQp, QpSolution};

impl Enumeration {
    /// Polishing of an interior-point answer with multipliers `z` and slacks `s`: the rows
    /// ranked by z/s, the KKT system is solved on the leading `k` of them, k first the number
    /// of rows with z > s, then the neighbouring counts outwards (a constraint active with a
    /// small multiplier can stop with z < s). The first solution that satisfies the KKT
    /// conditions of the full problem to the tolerance is written into `out` (u and
    /// multipliers); false if none does. At most min(rows, n) + 1 solves.
    pub(in crate::qp) fn polish(
        &mut self,
        qp: &DenseQp,
        z: &[f64],
        s: &[f64],
        out: &mut QpSolution,
    ) -> bool {
        self.load(qp);
        if self.factor().is_err() {
            return false;
        }
        let (rows, most) = (self.rows, self.rows.min(self.n));
        for (r, ratio) in self.ratio.iter_mut().enumerate() {
            *ratio = z[r] / s[r].max(f64::MIN_POSITIVE);
            self.order[r] = r;
        }
        let ratio = &self.ratio;
        self.order
            .sort_unstable_by(|&i, &j| ratio[j].total_cmp(&ratio[i]));
        let first = (0..rows).filter(|&r| z[r] > s[r]).count().min(most);
        for step in 0..=2 * most {
            // first, first + 1, first − 1, first + 2, …
            let offset = step.div_ceil(2);
            let k = if step % 2 == 1 {
                first + offset
            } else {
                match first.checked_sub(offset) {
                    Some(k) => k,
                    None => continue,
                }
            };
            if k > most {
                continue;
            }
            self.set[..k].copy_from_slice(&self.order[..k]);
            self.set[..k].sort_unstable();
            if self.accept_set(k, out) {
                return true;
            }
        }
        false
    }
}
