//! `dq::cholesky` against nalgebra's own Cholesky factor and products: each check fails if the
//! factor, a substitution or its all-rows form is wrong.

use dq::cholesky::{
    back_substitute, back_substitute_rows, cholesky_factor, cholesky_solve, forward_substitute,
    forward_substitute_rows,
};
use nalgebra::DMatrix;
use proptest::prelude::*;

/// An `n × n` symmetric positive definite `MᵀM + I/2` and a `rows × n` right-hand side.
fn spd_and_rhs() -> impl Strategy<Value = (DMatrix<f64>, DMatrix<f64>)> {
    (1usize..8, 1usize..13).prop_flat_map(|(n, rows)| {
        (
            proptest::collection::vec(-2.0..2.0f64, n * n),
            proptest::collection::vec(-2.0..2.0f64, rows * n),
        )
            .prop_map(move |(m, b)| {
                let m = DMatrix::from_vec(n, n, m);
                let a = m.transpose() * &m + DMatrix::identity(n, n) * 0.5;
                (a, DMatrix::from_vec(rows, n, b))
            })
    })
}

fn lower(a: &DMatrix<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(
        a.nrows(),
        a.ncols(),
        |i, j| if i >= j { a[(i, j)] } else { 0.0 },
    )
}

fn gap(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max() / (1.0 + a.abs().max())
}

proptest! {
    #[test]
    fn factor_is_nalgebras_and_solves_invert((a, b) in spd_and_rhs()) {
        let n = a.nrows();
        // The strict upper triangle is neither read (NaN there would spread) nor written.
        let mut f = DMatrix::from_fn(n, n, |i, j| if i >= j { a[(i, j)] } else { f64::NAN });
        prop_assert!(cholesky_factor(f.as_mut_slice(), n).is_some());
        prop_assert!((0..n).all(|j| (0..j).all(|i| f[(i, j)].is_nan())));
        let l = lower(&f);
        let reference = a.clone().cholesky().unwrap().l();
        prop_assert!(gap(&l, &reference) < 1e-12, "{}", gap(&l, &reference));
        // L Lᵀ x = b for each row of b, and L⁻¹ / L⁻ᵀ one at a time.
        for r in 0..b.nrows() {
            let row: Vec<f64> = b.row(r).iter().copied().collect();
            let mut x = row.clone();
            cholesky_solve(f.as_slice(), &mut x);
            let x = DMatrix::from_vec(n, 1, x);
            let b_r = DMatrix::from_vec(n, 1, row.clone());
            prop_assert!(gap(&(&a * &x), &b_r) < 1e-10);
            let (mut y, mut z) = (row.clone(), row);
            forward_substitute(f.as_slice(), &mut y);
            back_substitute(f.as_slice(), &mut z);
            prop_assert!(gap(&(&l * DMatrix::from_vec(n, 1, y)), &b_r) < 1e-10);
            prop_assert!(gap(&(l.transpose() * DMatrix::from_vec(n, 1, z)), &b_r) < 1e-10);
        }
        // Every row at once: (B L⁻ᵀ) Lᵀ = B and (B L⁻¹) L = B.
        let (mut forward, mut back) = (b.clone(), b.clone());
        forward_substitute_rows(f.as_slice(), forward.as_mut_slice(), n);
        back_substitute_rows(f.as_slice(), back.as_mut_slice(), n);
        prop_assert!(gap(&(&forward * l.transpose()), &b) < 1e-10);
        prop_assert!(gap(&(&back * &l), &b) < 1e-10);
    }

    #[test]
    fn refuses_an_indefinite_matrix((a, _) in spd_and_rhs(), k in 0usize..8) {
        let n = a.nrows();
        let k = k % n;
        // Subtracting more than the largest eigenvalue along e_k leaves a negative one.
        let mut f = a.clone();
        f[(k, k)] -= 2.0 * a.norm() + 1.0;
        prop_assert!(cholesky_factor(f.as_mut_slice(), n).is_none());
    }
}
