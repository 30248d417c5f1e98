//! Random instances of the CLF-CBF-QP (4.53) shaped like the thesis's, shared by the QP tests
//! and the QP benchmark (`#[path]`-included there).

use nalgebra::{DMatrix, DVector};
use smm_control::DenseQp;
use smm_testkit::SplitMix64;

/// The shared seeded generator, with Box–Muller normals.
pub struct Rng(SplitMix64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(SplitMix64::new(seed))
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0.unit()
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// 10^x with x uniform in [lo, hi).
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(self.range(lo, hi))
    }

    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// Normal entries times one scale 10^x, x uniform in [-1, 1).
    pub fn scaled_normal_vector(&mut self, len: usize) -> DVector<f64> {
        let scale = self.log_uniform(-1.0, 1.0);
        DVector::from_fn(len, |_, _| scale * self.normal())
    }
}

/// Joint inputs of the thesis's controller (m = 7), so n = m + 1 with δ.
pub const M: usize = 7;

/// A random QP shaped like (4.48)–(4.53): H = blockdiag(EᵀE + ridge·I, p_δ) with E a random
/// 6 × 7 matrix, F = [−Eᵀ b_e; 0], rows [ψ₁ᵀ, −1], [L_g B_e, 0], [L_g B_w, 0]. Each right-hand
/// side is placed relative to the unconstrained minimizer so that rows are active or inactive
/// about half the time each; one instance in five makes the CLF row contradict the elbow row
/// for δ = 0 (ψ₁ = −c L_g B_e), which only δ can resolve.
pub fn thesis_instance(rng: &mut Rng) -> DenseQp {
    let n = M + 1;
    let scale_e = rng.log_uniform(-1.0, 1.0);
    let e = DMatrix::from_fn(6, M, |_, _| scale_e * rng.normal());
    let ridge = rng.log_uniform(-6.0, -2.0) * scale_e * scale_e;
    let h1 = e.transpose() * &e + DMatrix::identity(M, M) * ridge;
    let b_e = rng.scaled_normal_vector(6);
    let f1 = -(e.transpose() * b_e);
    let p_delta = rng.log_uniform(-1.0, 3.0);

    let mut qp = DenseQp::zeros(n, 3);
    qp.h.view_mut((0, 0), (M, M)).copy_from(&h1);
    qp.h[(M, M)] = p_delta;
    qp.f.rows_mut(0, M).copy_from(&f1);

    // Unconstrained ũ₀ = H₁⁻¹(Eᵀ b_e), δ₀ = 0.
    let u0 = h1
        .clone()
        .cholesky()
        .expect("H1 is positive definite")
        .solve(&(-&f1));
    let lgb_e = rng.scaled_normal_vector(M);
    let lgb_w = rng.scaled_normal_vector(M);
    let conflict = rng.uniform() < 0.2;
    let psi1 = if conflict {
        -&lgb_e * rng.log_uniform(-1.0, 1.0)
    } else {
        rng.scaled_normal_vector(M)
    };
    for (row, g) in [&psi1, &lgb_e, &lgb_w].into_iter().enumerate() {
        for k in 0..M {
            qp.a[(row, k)] = g[k];
        }
        let at_u0 = g.dot(&u0);
        qp.b[row] = at_u0 + (1.0 + at_u0.abs()) * rng.normal();
    }
    qp.a[(0, M)] = -1.0;
    if conflict {
        // ψ₁ = −c L_g B_e: with δ = 0 the rows ask ψ₁ᵀũ ≤ b₀ and ψ₁ᵀũ ≥ −c b₁; set b₀ below.
        let c = psi1.norm() / lgb_e.norm();
        qp.b[0] = -c * qp.b[1] - 1.0 - rng.uniform() * (1.0 + qp.b[1].abs());
    }
    qp
}
