//! [`Sampled`]: the exponential CBF of [`Exponential`] with a discrete-time condition over the
//! control period added, so that the margin holds at every control instant of a zero-order
//! hold, not only in continuous time.

use nalgebra::DMatrixView;

use super::{
    Barrier, BarrierError, Configuration, Exponential, JointFunction, RowMut, finite_row, jet,
    parameter,
};

/// The exponential CBF `ḧ + k₁ ḣ + k₀ (h − h_min) ≥ 0` sampled with period `T`, with the
/// discrete-time exponential CBF condition (Agrawal & Sreenath 2017, "Discrete control
/// barrier functions", their (12) for `e = h − h_min − δ`)
///
/// ```text
/// ê_{k+1} − e_k ≥ −γ e_k,   γ = 1 − exp(−λ₁ T),   e = h − h_min − δ,
/// ê_{k+1} = e_k + T ḣ_k + ½ T² ḧ_k(ũ)          (second-order Taylor step under the hold)
/// ```
///
/// added, `λ₁` the continuous condition's certified rate ([`Exponential::certified_rate`]):
/// the discrete condition lets `e` decay at most as the continuous one's invariant set does
/// (`ė ≥ −λ₁ e`), one period at a time. Divided by `½ T²` it is
/// `ḧ + (2/T) ḣ + (2γ/T²) e ≥ 0`: the row of [`Exponential`] with other gains, the same `a`.
/// Both conditions hold when `b` is the smaller of the two right-hand sides, so the row is
/// `a = −∇hᵀ H V_map`, `b = ∇h · Δ + Γ̇ᵀ ∇²h Γ̇ + min(k₁ ḣ + k₀ (h − h_min),
/// (2/T) ḣ + (2γ/T²) e)`.
///
/// Why `δ`. The Taylor step is exact when `ḧ` stays at its sampled value over the period;
/// under the hold it drifts with the state, and by Taylor's theorem with the Lagrange
/// remainder `h(t_k + T) = h_k + T ḣ_k + ½ T² ḧ_k + T³/6 h⃛(ξ)`. The discrete condition then
/// gives `e_{k+1} ≥ (1 − γ) e_k − T³/6 |h⃛|`, whose fixed point is `−T³ |h⃛| / (6γ)` ≈
/// `−T² |h⃛| / (6 λ₁)`: a dip of order T², what the continuous condition shows sampled
/// (`tests/sampled_margin.rs`: w_T of `tracking_cbf` reaches h_min − 1.4e-8 at 1 kHz,
/// − 1.4e-7 at 100 Hz). The margin is tightened by `δ = T² k₀ |h_min| / λ₁`, which covers that
/// fixed point whenever `|h⃛| ≤ 6 k₀ |h_min| (1 − λ₁ T / 2)` near the margin. That bound is an
/// assumption on the closed loop, not something the row enforces: the guarantee
/// `h ≥ h_min` at every control instant holds under it (on `tracking_cbf` at 100 Hz, 250 Hz
/// and 1 kHz the sampled runs stay at or above `h_min + δ`). `δ / |h_min| = T² k₀ / λ₁`:
/// 2e-6 at 1 kHz and 2e-4 at 100 Hz with λ = 2, vanishing as `T → 0`.
///
/// A model error. The step predicts `ḧ` with the controller's model; a plant whose dynamics
/// differ moves `h` otherwise. For a relative error up to `ε` on the model-dependent terms of
/// `ḧ` — the input's `∇h · H V_map ũ` and the drift's `∇h · Δ` — ([`Self::with_model_error`])
/// the row is made to hold for every such plant: with `g ũ = ∇hᵀ H V_map ũ` and the rest of the
/// condition `c = ∇h · Δ − ε |∇h · Δ| + Γ̇ᵀ ∇²h Γ̇ + min(…)`, the worst plant turns
/// `g ũ + c ≥ 0` into `g ũ − ε |g ũ| + c ≥ 0`, which is the single row `g ũ ≥ −c/(1 + ε)` for
/// `c ≥ 0` and `g ũ ≥ −c/(1 − ε)` for `c < 0`. With `ε = 0` (the default) the row is the one
/// above, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampled<C = JointFunction> {
    exponential: Exponential<C>,
    period: f64,
    gamma: f64,
    delta: f64,
    model_error: f64,
}

impl<C: Configuration> Sampled<C> {
    /// `exponential` sampled every `period` \[s\]. Refuses a period that is not finite and
    /// positive, and gains with `k₁² < 4 k₀` (no certified rate λ₁).
    pub fn new(exponential: Exponential<C>, period: f64) -> Result<Self, BarrierError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(parameter("period", period, "must be finite and positive"));
        }
        let (k1, k0) = exponential.gains();
        let Some(lambda) = exponential.certified_rate() else {
            return Err(parameter(
                "k1",
                k1,
                "a sampled exponential barrier needs k1² ≥ 4 k0 (real roots)",
            ));
        };
        Ok(Self {
            gamma: -(-lambda * period).exp_m1(),
            delta: period * period * k0 * exponential.h_min().abs() / lambda,
            exponential,
            period,
            model_error: 0.0,
        })
    }

    /// The same condition made to hold for a plant whose model-dependent terms of `ḧ` differ
    /// from the controller's by a relative `model_error` `ε` at most (see the type's docs).
    /// Refuses `ε` outside `[0, 1)`.
    pub fn with_model_error(self, model_error: f64) -> Result<Self, BarrierError> {
        if !(0.0..1.0).contains(&model_error) {
            return Err(parameter("model_error", model_error, "must be in [0, 1)"));
        }
        Ok(Self {
            model_error,
            ..self
        })
    }

    /// The relative model error `ε` the row is made robust to (0 by default).
    pub fn model_error(&self) -> f64 {
        self.model_error
    }

    /// The continuous condition under the discrete one.
    pub fn exponential(&self) -> &Exponential<C> {
        &self.exponential
    }

    /// The control period `T` \[s\].
    pub fn period(&self) -> f64 {
        self.period
    }

    /// `γ = 1 − exp(−λ₁ T)` of the discrete condition.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The tightening `δ = T² k₀ |h_min| / λ₁` of the margin.
    pub fn delta(&self) -> f64 {
        self.delta
    }
}

impl<C: Configuration> Barrier for Sampled<C> {
    fn h(&self, gamma: &[f64]) -> f64 {
        self.exponential.h(gamma)
    }

    fn h_dot(&self, gamma: &[f64], gamma_dot: &[f64]) -> f64 {
        self.exponential.h_dot(gamma, gamma_dot)
    }

    fn value(&self, gamma: &[f64], gamma_dot: &[f64]) -> f64 {
        self.exponential.value(gamma, gamma_dot)
    }

    /// `a = −∇hᵀ H V_map`, `b = ∇h · Δ + Γ̇ᵀ ∇²h Γ̇ + min(k₁ ḣ + k₀ (h − h_min),
    /// (2/T) ḣ + (2γ/T²) (h − h_min − δ))`; with a model error `ε`, `b = c/(1 ± ε)` of the
    /// type's docs.
    fn write_row(
        &self,
        gamma: &[f64],
        gamma_dot: &[f64],
        drift: &[f64],
        input_map: DMatrixView<'_, f64>,
        mut a: RowMut<'_>,
    ) -> Result<f64, BarrierError> {
        let e = &self.exponential;
        let j = jet(&e.config, gamma, gamma_dot, drift, &input_map, &mut a)?;
        a.neg_mut();
        let t = self.period;
        let continuous = e.k1 * j.h_dot + e.k0 * (j.h - e.h_min);
        let discrete =
            2.0 / t * j.h_dot + 2.0 * self.gamma / (t * t) * (j.h - e.h_min - self.delta);
        let eps = self.model_error;
        if eps == 0.0 {
            return finite_row(&a, j.h_ddot_drift + continuous.min(discrete));
        }
        let c = j.h_ddot_drift - eps * j.grad_drift.abs() + continuous.min(discrete);
        finite_row(
            &a,
            if c >= 0.0 {
                c / (1.0 + eps)
            } else {
                c / (1.0 - eps)
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use super::*;

    /// On one coordinate with `θ̈ = ũ`: where the row is active, the second-order step
    /// `ĥ_{k+1} = h + T ḣ + ½ T² ḧ` lands on the discrete condition's boundary when it is the
    /// tighter one, and `ḧ` on the continuous condition's boundary otherwise.
    #[test]
    fn the_active_row_is_the_tighter_of_the_two_conditions() {
        let (h_min, lambda, t) = (0.01, 2.0, 0.01);
        let exponential =
            Exponential::critically_damped(JointFunction::wrist(0), h_min, lambda).unwrap();
        let sampled = Sampled::new(exponential, t).unwrap();
        let (k1, k0) = exponential.gains();
        let input_map = DMatrix::from_element(1, 1, 1.0);
        for (theta, theta_dot) in [(0.2, -3.0), (0.2, -0.01), (0.15, 0.5)] {
            let mut a = DMatrix::zeros(1, 1);
            let b = sampled
                .write_row(
                    &[theta],
                    &[theta_dot],
                    &[0.0],
                    input_map.as_view(),
                    a.row_mut(0).columns_mut(0, 1),
                )
                .unwrap();
            let u = b / a[(0, 0)];
            let [h, dh, ddh] = crate::barrier::Shape::SinSquared.eval(theta);
            let (h_dot, h_ddot) = (dh * theta_dot, dh * u + ddh * theta_dot * theta_dot);
            let e = h - h_min - sampled.delta();
            let stepped = h + t * h_dot + 0.5 * t * t * h_ddot - h_min - sampled.delta();
            let discrete = stepped - (1.0 - sampled.gamma()) * e;
            let continuous = h_ddot + k1 * h_dot + k0 * (h - h_min);
            assert!(
                discrete >= -1e-12 && continuous >= -1e-12,
                "{discrete}, {continuous}"
            );
            assert!(
                discrete.abs() < 1e-12 || continuous.abs() < 1e-12,
                "θ̇ = {theta_dot}: {discrete}, {continuous}"
            );
        }
        assert!(
            Sampled::new(
                Exponential::new(JointFunction::wrist(0), h_min, 1.0, 1.0).unwrap(),
                t
            )
            .is_err()
        );
        assert!(Sampled::new(exponential, 0.0).is_err());
        assert!(sampled.with_model_error(1.0).is_err());
        assert!(sampled.with_model_error(-0.1).is_err());
    }

    /// A double integrator `θ̈ = Δ + (1 + ε') ũ`, pushed toward the boundary by a drift
    /// `Δ = −2` that the input must hold off there, whose input gain is `1 + ε'` where the
    /// controller assumes 1; the barrier h = θ ≥ 0.1 (the distance from the singular angle 0)
    /// filters a nominal control aiming beyond it, under a zero-order hold at 100 Hz,
    /// integrated exactly. The smallest h − h_min over the control instants.
    const DRIFT: f64 = -2.0;

    fn weak_plant_minimum(model_error: f64, gain_error: f64) -> f64 {
        let (h_min, t) = (0.1, 0.01);
        let exponential =
            Exponential::critically_damped(JointFunction::singular_distance(0), h_min, 2.0)
                .unwrap();
        let sampled = Sampled::new(exponential, t)
            .unwrap()
            .with_model_error(model_error)
            .unwrap();
        let input_map = DMatrix::from_element(1, 1, 1.0);
        let (mut theta, mut theta_dot, mut lowest) = (1.0_f64, -1.0_f64, f64::INFINITY);
        for _ in 0..2000 {
            lowest = lowest.min(theta);
            let mut a = DMatrix::zeros(1, 1);
            let b = sampled
                .write_row(
                    &[theta],
                    &[theta_dot],
                    &[DRIFT],
                    input_map.as_view(),
                    a.row_mut(0).columns_mut(0, 1),
                )
                .unwrap();
            // min ½ (u − u_nom)² s.t. a u ≤ b, a = −1 here: u ≥ −b.
            let nominal = -4.0 * (theta + 0.5) - 3.0 * theta_dot;
            let u = nominal.max(b / a[(0, 0)]);
            let accel = DRIFT + (1.0 + gain_error) * u;
            theta += t * theta_dot + 0.5 * t * t * accel;
            theta_dot += t * accel;
        }
        lowest - h_min
    }

    /// With the plant's input 10 % weaker than the model's the margin is lost; with
    /// `model_error = 0.1` the row holds it for that plant, a stronger one and the exact one.
    #[test]
    fn a_model_error_keeps_the_margin_for_every_plant_within_it() {
        assert!(weak_plant_minimum(0.0, 0.0) >= 0.0);
        let unprotected = weak_plant_minimum(0.0, -0.1);
        assert!(unprotected < -1e-6, "{unprotected}");
        for gain_error in [-0.1, -0.05, 0.0, 0.1] {
            let protected = weak_plant_minimum(0.1, gain_error);
            assert!(protected >= 0.0, "ε' = {gain_error}: {protected}");
        }
    }
}
