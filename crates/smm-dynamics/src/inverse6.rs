//! Inverse of the 6×6 blocks of the tree solver by Gauss–Jordan elimination with partial
//! pivoting, on the stack and fully unrolled by the compiler (nalgebra's generic LU inverse
//! took a third of a dynamics evaluation).

use crate::workspace::Matrix6;

/// `m⁻¹`, or `None` when a pivot vanishes (or is not finite).
pub(crate) fn invert6(m: &Matrix6) -> Option<Matrix6> {
    // Row-major copies of [m | I].
    let mut a = [[0.0_f64; 6]; 6];
    let mut inv = [[0.0_f64; 6]; 6];
    for r in 0..6 {
        for c in 0..6 {
            a[r][c] = m[(r, c)];
        }
        inv[r][r] = 1.0;
    }
    for k in 0..6 {
        let mut p = k;
        for r in k + 1..6 {
            if a[r][k].abs() > a[p][k].abs() {
                p = r;
            }
        }
        let pivot = a[p][k];
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        a.swap(k, p);
        inv.swap(k, p);
        let scale = 1.0 / pivot;
        for c in 0..6 {
            a[k][c] *= scale;
            inv[k][c] *= scale;
        }
        for r in 0..6 {
            if r != k {
                let f = a[r][k];
                if f != 0.0 {
                    for c in 0..6 {
                        a[r][c] -= f * a[k][c];
                        inv[r][c] -= f * inv[k][c];
                    }
                }
            }
        }
    }
    Some(Matrix6::from_fn(|r, c| inv[r][c]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverts_a_matrix_that_needs_pivoting() {
        // H(M) of (2.67) in tilde form has zero diagonal blocks: pivoting is required.
        let mut m = Matrix6::zeros();
        for k in 0..3 {
            m[(k, k + 3)] = 2.0 + k as f64;
            m[(k + 3, k)] = 0.5 + k as f64;
        }
        m[(3, 1)] = 0.1;
        m[(0, 5)] = -0.3;
        let inv = invert6(&m).expect("invertible");
        assert!((inv * m - Matrix6::identity()).norm() < 1e-14);
        assert!(invert6(&Matrix6::zeros()).is_none());
    }

    #[test]
    fn agrees_with_nalgebra_on_matrices_that_need_row_interchanges() {
        // Pseudo-random entries with a large entry below the diagonal of most columns, so
        // that most steps interchange rows.
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..200 {
            let mut m = Matrix6::from_fn(|_, _| next());
            for c in 0..5 {
                m[(5 - c % 3, c)] += 4.0;
            }
            let inv = invert6(&m).expect("invertible");
            let reference = m.try_inverse().expect("invertible");
            assert!((inv - reference).norm() < 1e-12 * reference.norm());
            assert!((inv * m - Matrix6::identity()).norm() < 1e-12);
        }
    }
}
