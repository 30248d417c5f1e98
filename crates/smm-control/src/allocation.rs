//! Allocation — recovering the input `ũ` from the linearized system `E ũ = b` (3.65), (3.106)
//! — by the singular values of `E`: the pseudoinverse (Sec. 5.5.1) and Singular Direction
//! Avoidance (4.27)–(4.30), the two [`SvdMethod`]s of [`SvdSolver`]. Both work on buffers sized
//! once and allocate nothing. (The third allocation, the CLF-CBF-QP, is [`crate::clf_cbf`];
//! [`crate::settings::AllocationSettings`] chooses among the three.)
//!
//! With the eigen-decomposition `EᵀE = V S² Vᵀ` (the singular values `S` and right singular
//! vectors `V` of `E = U S Vᵀ`, (4.27)), `E⁺ b = Σ_i v_i (v_iᵀ Eᵀ b) / s_i²`, and SDA's (4.28)–
//! (4.29) replaces the smallest `1/s` by `s/(s² + α)`, `α = α₀ e^{−k_σ σ²}` (4.30) with `σ` the
//! smallest singular value: `Σ_i v_i (v_iᵀ Eᵀ b) / (s_i² + α_i)`, `α_i = α` for the smallest only.

use nalgebra::{DMatrix, DVector};

use crate::error::ControlError;

/// Which singular-value method [`SvdSolver`] uses to recover `ũ` from `E ũ = b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SvdMethod {
    /// `ũ = E⁺ b`, the least-squares solution (Sec. 5.5.1).
    Pseudoinverse,
    /// Singular Direction Avoidance (4.27)–(4.30) with `α₀` and `k_σ` (Table 5.14).
    Sda {
        /// `α₀` of (4.30).
        alpha0: f64,
        /// `k_σ` of (4.30).
        k_sigma: f64,
    },
}

impl SvdMethod {
    /// Refuses SDA settings off their domain: `α₀ > 0` and `k_σ ≥ 0`, both finite (4.30).
    pub fn check(&self) -> Result<(), ControlError> {
        match *self {
            SvdMethod::Sda { alpha0, k_sigma }
                if !(alpha0 > 0.0
                    && alpha0.is_finite()
                    && k_sigma >= 0.0
                    && k_sigma.is_finite()) =>
            {
                Err(ControlError::Settings(format!(
                    "SDA needs alpha0 > 0 and k_sigma ≥ 0, both finite; got alpha0 = {alpha0}, \
                     k_sigma = {k_sigma}"
                )))
            }
            _ => Ok(()),
        }
    }
}

/// The pseudoinverse and SDA solver of `E ũ = b`, with its buffers for `E` of shape `rows × m`.
#[derive(Clone, Debug)]
pub struct SvdSolver {
    gram: DMatrix<f64>,
    vectors: DMatrix<f64>,
    etb: DVector<f64>,
    u: DVector<f64>,
    smallest: f64,
}

impl SvdSolver {
    /// Buffers for `m` inputs.
    pub fn new(m: usize) -> Self {
        Self {
            gram: DMatrix::zeros(m, m),
            vectors: DMatrix::zeros(m, m),
            etb: DVector::zeros(m),
            u: DVector::zeros(m),
            smallest: 0.0,
        }
    }

    /// Solves `E ũ = b` by `allocator`; returns `ũ`. Refuses a rank-deficient `E` for the
    /// pseudoinverse (a zero singular value), never for SDA with `α₀ > 0`.
    pub fn solve(
        &mut self,
        allocator: SvdMethod,
        e: &DMatrix<f64>,
        b: &DVector<f64>,
    ) -> Result<&DVector<f64>, ControlError> {
        self.gram.gemm_tr(1.0, e, e, 0.0);
        self.etb.gemv_tr(1.0, e, b, 0.0);
        symmetric_eigen(&mut self.gram, &mut self.vectors);
        let m = self.u.len();
        let (mut k_min, mut s2_min) = (0, f64::INFINITY);
        for k in 0..m {
            if self.gram[(k, k)] < s2_min {
                (k_min, s2_min) = (k, self.gram[(k, k)]);
            }
        }
        self.smallest = s2_min.max(0.0).sqrt();
        let scale = 1e-14 * (0..m).map(|k| self.gram[(k, k)]).fold(0.0, f64::max);
        self.u.fill(0.0);
        for k in 0..m {
            let mut s2 = self.gram[(k, k)].max(0.0);
            if k == k_min
                && let SvdMethod::Sda { alpha0, k_sigma } = allocator
            {
                s2 += alpha0 * (-k_sigma * s2_min.max(0.0)).exp();
            }
            if s2 <= scale {
                return Err(ControlError::Singular);
            }
            let v = self.vectors.column(k);
            let coefficient = v.dot(&self.etb) / s2;
            self.u.axpy(coefficient, &v, 1.0);
        }
        Ok(&self.u)
    }

    /// The smallest singular value of the last `E` solved, `σ` of (4.30).
    pub fn smallest_singular_value(&self) -> f64 {
        self.smallest
    }
}

/// Cyclic Jacobi eigen-decomposition of the symmetric `a` in place: on return its diagonal
/// holds the eigenvalues and `vectors` the eigenvectors as columns. Allocates nothing.
fn symmetric_eigen(a: &mut DMatrix<f64>, vectors: &mut DMatrix<f64>) {
    let n = a.nrows();
    vectors.fill_with_identity();
    for _sweep in 0..30 {
        let off: f64 = (0..n)
            .flat_map(|r| (0..n).map(move |c| (r, c)))
            .filter(|(r, c)| r != c)
            .map(|(r, c)| a[(r, c)].powi(2))
            .sum();
        let diag: f64 = (0..n).map(|k| a[(k, k)].powi(2)).sum();
        if off <= 1e-30 * diag {
            return;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (vectors[(k, p)], vectors[(k, q)]);
                    vectors[(k, p)] = c * vkp - s * vkq;
                    vectors[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
}
