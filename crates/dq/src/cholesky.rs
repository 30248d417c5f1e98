//! Dense Cholesky factorization `A = L Lᵀ` of a small symmetric positive definite matrix on
//! the caller's buffer, and its triangular solves, without allocation: the coupling forces'
//! Gram matrix `J_c M⁻¹ J_cᵀ`, the task manipulability's `J_Tᵀ J_T` (5.4) and the QP's `H`
//! (4.53). Matrices are column-major slices (entry `(i, j)` of an `n × n` matrix at
//! `a[j n + i]`), as nalgebra's.

use crate::math::sqrt;

/// The lower Cholesky factor `L` of the symmetric `n × n` matrix `a`, from and over its lower
/// triangle (the strict upper triangle is neither read nor written). `None` if a pivot is not
/// positive and finite: `a` is not positive definite, up to round-off.
pub fn cholesky_factor(a: &mut [f64], n: usize) -> Option<()> {
    for j in 0..n {
        for i in j..n {
            let mut s = a[j * n + i];
            for p in 0..j {
                s -= a[p * n + i] * a[p * n + j];
            }
            if i == j {
                if !(s > 0.0 && s.is_finite()) {
                    return None;
                }
                a[j * n + j] = sqrt(s);
            } else {
                a[j * n + i] = s / a[j * n + j];
            }
        }
    }
    Some(())
}

/// `b ← L⁻¹ b`, `l` from [`cholesky_factor`] (`b.len()` its order).
pub fn forward_substitute(l: &[f64], b: &mut [f64]) {
    let n = b.len();
    for i in 0..n {
        let s: f64 = (0..i).map(|p| l[p * n + i] * b[p]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// `b ← L⁻ᵀ b`, `l` from [`cholesky_factor`] (`b.len()` its order).
pub fn back_substitute(l: &[f64], b: &mut [f64]) {
    let n = b.len();
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|p| l[i * n + p] * b[p]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// `x · y`, the products summed in order.
#[inline]
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// The lower triangle of the Gram matrix `XᵀX` of the column-major `x` (`rows` rows) into the
/// `n × n` column-major `out`, `n` the columns of `x`: entry `(a, b)`, `a ≥ b`, is
/// `x_a · x_b`, as [`cholesky_factor`] reads it (the strict upper triangle is not written).
pub fn gram_lower(x: &[f64], rows: usize, out: &mut [f64]) {
    let n = x.len() / rows;
    for (b, x_b) in x.chunks_exact(rows).enumerate() {
        for (a, x_a) in x.chunks_exact(rows).enumerate().skip(b) {
            out[b * n + a] = dot(x_a, x_b);
        }
    }
}

/// Solves `L Lᵀ x = b` in place, `l` from [`cholesky_factor`].
pub fn cholesky_solve(l: &[f64], b: &mut [f64]) {
    forward_substitute(l, b);
    back_substitute(l, b);
}

/// `B ← B L⁻ᵀ` for every row of the column-major `B` (`n` columns, any number of rows) at once,
/// `l` from [`cholesky_factor`]: [`forward_substitute`] of each row, as a product-and-subtract
/// over contiguous columns of `B`.
pub fn forward_substitute_rows(l: &[f64], b: &mut [f64], n: usize) {
    let rows = b.len() / n;
    for i in 0..n {
        let (head, tail) = b.split_at_mut(i * rows);
        let x_i = &mut tail[..rows];
        for p in 0..i {
            let l_ip = l[p * n + i];
            for (x, y) in x_i.iter_mut().zip(&head[p * rows..(p + 1) * rows]) {
                *x -= l_ip * y;
            }
        }
        let pivot = l[i * n + i];
        for x in x_i.iter_mut() {
            *x /= pivot;
        }
    }
}

/// `B ← B L⁻¹` for every row of the column-major `B` (`n` columns) at once: [`back_substitute`]
/// of each row, as [`forward_substitute_rows`].
pub fn back_substitute_rows(l: &[f64], b: &mut [f64], n: usize) {
    let rows = b.len() / n;
    for i in (0..n).rev() {
        let (head, tail) = b.split_at_mut((i + 1) * rows);
        let x_i = &mut head[i * rows..];
        for p in i + 1..n {
            let l_pi = l[i * n + p];
            for (x, y) in x_i
                .iter_mut()
                .zip(&tail[(p - i - 1) * rows..(p - i) * rows])
            {
                *x -= l_pi * y;
            }
        }
        let pivot = l[i * n + i];
        for x in x_i.iter_mut() {
            *x /= pivot;
        }
    }
}
