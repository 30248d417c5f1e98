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
}
