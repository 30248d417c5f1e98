//! Dense LU factorization with partial pivoting on preallocated buffers, without allocation:
//! the dense solves of the dynamics' reference solver (2.95) and of the controllers' square
//! systems (3.82). Needs the `std` feature (the matrices are nalgebra's heap-backed `DMatrix`).

use nalgebra::{DMatrix, DVector};

/// In-place LU factorization with partial pivoting, `P A = L U` (unit lower L below the
/// diagonal, U on and above it); `pivots[k]` is the row swapped with row k (length `n`).
/// `None` if a pivot vanishes or is not finite. Allocates nothing.
pub fn lu_factor(a: &mut DMatrix<f64>, pivots: &mut [usize]) -> Option<()> {
    let n = a.nrows();
    for k in 0..n {
        let (mut p, mut best) = (k, a[(k, k)].abs());
        for i in k + 1..n {
            if a[(i, k)].abs() > best {
                (p, best) = (i, a[(i, k)].abs());
            }
        }
        if best == 0.0 || !best.is_finite() {
            return None;
        }
        pivots[k] = p;
        a.swap_rows(k, p);
        let pivot = a[(k, k)];
        for i in k + 1..n {
            let l = a[(i, k)] / pivot;
            a[(i, k)] = l;
            for c in k + 1..n {
                a[(i, c)] -= l * a[(k, c)];
            }
        }
    }
    Some(())
}

/// Solves `A x = b` in place from the factors of [`lu_factor`]. Allocates nothing.
pub fn lu_solve(lu: &DMatrix<f64>, pivots: &[usize], b: &mut DVector<f64>) {
    let n = lu.nrows();
    // Column-major: entry (i, c) is lu[c n + i]. Slices instead of indexing by (i, c) spare
    // the bounds checks of this small hot loop (the barrier gradients solve with it per row).
    let (lu, b) = (&lu.as_slice()[..n * n], &mut b.as_mut_slice()[..n]);
    for (k, &p) in pivots.iter().enumerate() {
        b.swap(k, p);
    }
    for i in 0..n {
        let s: f64 = (0..i).map(|c| lu[c * n + i] * b[c]).sum();
        b[i] -= s;
    }
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|c| lu[c * n + i] * b[c]).sum();
        b[i] = (b[i] - s) / lu[i * n + i];
    }
}

/// Solves `A x = b_rᵀ` in place for every row `b_r` of `b` (any number of rows, `n` columns),
/// from the factors of [`lu_factor`]: [`lu_solve`] of each row, done for all rows at once so
/// that every step is a product-and-subtract over a contiguous column of `b` (column-major)
/// rather than a short loop per row. Allocates nothing.
pub fn lu_solve_rows(lu: &DMatrix<f64>, pivots: &[usize], b: &mut DMatrix<f64>) {
    let (n, rows) = (lu.nrows(), b.nrows());
    let lu = &lu.as_slice()[..n * n];
    let b = &mut b.as_mut_slice()[..rows * n];
    // Column c of b (entry c of every row's x) is b[c rows .. (c + 1) rows].
    for (k, &p) in pivots.iter().enumerate() {
        if p != k {
            let (head, tail) = b.split_at_mut(p * rows);
            head[k * rows..(k + 1) * rows].swap_with_slice(&mut tail[..rows]);
        }
    }
    // x_i −= L_ic x_c (c < i), then x_i = (x_i − Σ_{c > i} U_ic x_c) / U_ii.
    for i in 0..n {
        let (head, tail) = b.split_at_mut(i * rows);
        let x_i = &mut tail[..rows];
        for c in 0..i {
            let l = lu[c * n + i];
            for (x, y) in x_i.iter_mut().zip(&head[c * rows..(c + 1) * rows]) {
                *x -= l * y;
            }
        }
    }
    for i in (0..n).rev() {
        let (head, tail) = b.split_at_mut((i + 1) * rows);
        let x_i = &mut head[i * rows..];
        for c in i + 1..n {
            let u = lu[c * n + i];
            let x_c = &tail[(c - i - 1) * rows..(c - i) * rows];
            for (x, y) in x_i.iter_mut().zip(x_c) {
                *x -= u * y;
            }
        }
        let pivot = lu[i * n + i];
        for x in x_i.iter_mut() {
            *x /= pivot;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 7 × 7 matrix whose zero leading entry forces a row swap, entries spread over orders
    /// of magnitude.
    fn needs_pivoting() -> DMatrix<f64> {
        DMatrix::from_fn(7, 7, |i, j| {
            if i == 0 && j == 0 {
                0.0
            } else {
                ((3 * i + 5 * j) % 11) as f64 - 5.0 + if i == j { 20.0 } else { 0.0 }
            }
        })
    }

    #[test]
    fn the_factors_solve_a_system_that_needs_pivoting() {
        let a = needs_pivoting();
        let n = a.nrows();
        let x = DVector::from_fn(n, |i, _| (i as f64 - 3.0) * 0.7 + 0.1);
        let b = &a * &x;
        let (mut lu, mut pivots, mut solved) = (a.clone(), vec![0; n], b.clone());
        lu_factor(&mut lu, &mut pivots).expect("regular");
        assert!(pivots.iter().enumerate().any(|(k, &p)| k != p), "no swap");
        lu_solve(&lu, &pivots, &mut solved);
        assert!((&solved - &x).amax() < 1e-13, "{}", (&solved - &x).amax());
    }

    #[test]
    fn rows_solved_together_are_each_row_solved_alone() {
        // 12 right-hand sides (the rows of `b`) at once, against one lu_solve each and against
        // the exact solutions.
        let a = needs_pivoting();
        let n = a.nrows();
        let x = DMatrix::from_fn(12, n, |r, c| ((r * 7 + c * 3) % 13) as f64 * 0.3 - 1.7);
        let b = &x * a.transpose();
        let (mut lu, mut pivots) = (a.clone(), vec![0; n]);
        lu_factor(&mut lu, &mut pivots).expect("regular");
        assert!(pivots.iter().enumerate().any(|(k, &p)| k != p), "no swap");
        let mut together = b.clone();
        lu_solve_rows(&lu, &pivots, &mut together);
        for r in 0..12 {
            let mut alone = b.row(r).transpose();
            lu_solve(&lu, &pivots, &mut alone);
            let gap = (&alone - together.row(r).transpose()).amax();
            assert!(gap < 1e-14, "row {r}: {gap}");
        }
        assert!(
            (&together - &x).amax() < 1e-13,
            "{}",
            (&together - &x).amax()
        );
    }
}
