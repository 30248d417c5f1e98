//! Joint-space stabilization (Sec. 3.4.1): with the output `y = Γ_c` (the controlled joint
//! coordinates) the linearized system is `Γ̈_c = μ` (3.73)–(3.74); the Lyapunov function (3.75)
//! `V = ½ (Γ − Γ_d)ᵀ K_p (Γ − Γ_d) + ½ Γ̇ᵀ K_v Γ̇` decreases as `V̇ = −Γ̇ᵀ K_s Γ̇` (3.78) with
//! `μ = K_v⁻¹ (−K_s Γ̇ − K_p (Γ − Γ_d))` (3.81), and `ũ = E(x)⁻¹ (μ − D(x))` (3.82).

use dq::DualQuaternion;
use dq::lu::{lu_factor, lu_solve};
use nalgebra::{DMatrix, DVector};
use smm_dynamics::{Input, Model, State};

use crate::error::ControlError;
use crate::linearization::{Actuator, Linearization};
use crate::settings::StabilizerSettings;

/// Diagonal gains of (3.75)–(3.81); Table 5.17 uses 5 for each.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilizationGains {
    /// `K_p`, on the position error.
    pub kp: DVector<f64>,
    /// `K_v`, on the kinetic term of (3.75).
    pub kv: DVector<f64>,
    /// `K_s`, the damping of (3.78).
    pub ks: DVector<f64>,
}

impl StabilizationGains {
    /// Every gain `k` times the identity, for `m` controlled coordinates.
    pub fn uniform(m: usize, kp: f64, kv: f64, ks: f64) -> Self {
        Self {
            kp: DVector::from_element(m, kp),
            kv: DVector::from_element(m, kv),
            ks: DVector::from_element(m, ks),
        }
    }
}

/// The joint-space stabilizing controller (3.82), with every buffer it needs.
#[derive(Clone, Debug)]
pub struct JointStabilizer {
    lin: Linearization,
    controlled: Vec<usize>,
    /// `Γ_d` of the controlled coordinates.
    pub target: DVector<f64>,
    gains: StabilizationGains,
    e: DMatrix<f64>,
    pivots: Vec<usize>,
    command: DVector<f64>,
    exogenous: Vec<DualQuaternion>,
}

impl JointStabilizer {
    /// Controls the coordinates `controlled` (indices into `Γ`) towards `target` with as many
    /// `actuators`; the gains must be positive.
    pub(crate) fn new(
        model: &Model,
        actuators: &[Actuator],
        controlled: &[usize],
        target: DVector<f64>,
        gains: StabilizationGains,
    ) -> Result<Self, ControlError> {
        let m = controlled.len();
        if actuators.len() != m || target.len() != m {
            return Err(ControlError::Settings(format!(
                "joint stabilization needs as many actuators and targets as controlled coordinates ({m}); got {} and {}",
                actuators.len(),
                target.len()
            )));
        }
        if let Some(&k) = controlled.iter().find(|&&k| k >= model.dof()) {
            return Err(ControlError::Settings(format!(
                "controlled coordinate {k} does not exist (D = {})",
                model.dof()
            )));
        }
        let positive =
            |v: &DVector<f64>| v.len() == m && v.iter().all(|&x| x > 0.0 && x.is_finite());
        if !(positive(&gains.kp) && positive(&gains.kv) && positive(&gains.ks)) {
            return Err(ControlError::Settings(format!(
                "joint stabilization gains must be {m} positive numbers each"
            )));
        }
        Ok(Self {
            lin: Linearization::new(model, actuators)?,
            controlled: controlled.to_vec(),
            target,
            gains,
            e: DMatrix::zeros(m, m),
            pivots: vec![0; m],
            command: DVector::zeros(m),
            exogenous: vec![DualQuaternion::ZERO; model.n_bodies()],
        })
    }

    /// The stabilizer of `settings` on `model`: each controlled coordinate actuated by its own
    /// joint, with uniform gains; checked here, once.
    pub fn from_settings(
        model: &Model,
        settings: &StabilizerSettings,
    ) -> Result<Self, ControlError> {
        let actuators: Vec<_> = settings
            .actuated
            .iter()
            .map(|&k| Actuator::Joint(k))
            .collect();
        let gains = StabilizationGains::uniform(
            settings.actuated.len(),
            settings.kp,
            settings.kv,
            settings.ks,
        );
        let target = DVector::from_column_slice(&settings.target);
        Self::new(model, &actuators, &settings.actuated, target, gains)
    }

    /// The command `ũ` of (3.82) at `state` (one entry per actuator). No allocation.
    pub fn step(&mut self, model: &Model, state: &State) -> Result<&DVector<f64>, ControlError> {
        self.lin.update(model, state, &self.exogenous)?;
        let gamma = state.gamma();
        let rates = self.lin.joint_rates();
        let (h, delta) = (self.lin.joint_input_map(), self.lin.joint_drift());
        for (r, &k) in self.controlled.iter().enumerate() {
            // (3.81), then μ − D(x)
            let mu = (-self.gains.ks[r] * rates[k]
                - self.gains.kp[r] * (gamma[k] - self.target[r]))
                / self.gains.kv[r];
            self.command[r] = mu - delta[k];
            for c in 0..self.controlled.len() {
                self.e[(r, c)] = h[(k, c)];
            }
        }
        lu_factor(&mut self.e, &mut self.pivots).ok_or(ControlError::Singular)?;
        lu_solve(&self.e, &self.pivots, &mut self.command);
        Ok(&self.command)
    }

    /// Writes the last command into the actuation of `input` (other entries untouched).
    pub fn apply(&self, input: &mut Input) {
        crate::linearization::write_command(self.lin.actuators(), &self.command, input);
    }

    /// The linearization of the last [`Self::step`].
    pub fn linearization(&self) -> &Linearization {
        &self.lin
    }

    /// The linearization of the last [`Self::step`], factorized at its state (see
    /// [`PoseTracker::linearization_mut`](crate::PoseTracker::linearization_mut)).
    pub fn linearization_mut(&mut self) -> &mut Linearization {
        &mut self.lin
    }

    /// The Lyapunov function (3.75) at the last [`Self::step`]'s state.
    pub fn lyapunov(&self, state: &State) -> f64 {
        let (gamma, rates) = (state.gamma(), self.lin.joint_rates());
        self.controlled
            .iter()
            .enumerate()
            .map(|(r, &k)| {
                let e = gamma[k] - self.target[r];
                0.5 * (self.gains.kp[r] * e * e + self.gains.kv[r] * rates[k] * rates[k])
            })
            .sum()
    }
}
