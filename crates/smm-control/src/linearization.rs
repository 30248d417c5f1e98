//! Feedback-linearization terms (Sec. 3.3): the drift `Φ(x)` and input map `Ψ(x)` of the body
//! accelerations, `𝒴̇ = Φ(x) + Ψ(x) u` (3.38)–(3.40), and of the joint accelerations,
//! `Γ̈ = Δ(x) + H(x) u` (3.49), restricted to the actuated inputs `u = V_map ũ` (3.44)–(3.46),
//! (3.72), (3.107).
//!
//! Computed from the dynamics' own factorization: one [`smm_dynamics::factorize`], one
//! [`smm_dynamics::solve`] for the drift and the input columns' passes at once
//! ([`smm_dynamics::solve_units_into`]) — never a 64×64 inverse.

use dq::DualQuaternion;
use nalgebra::{DMatrix, DVector};
use smm_dynamics::{
    Input, Model, State, Terms, UnitInput, Workspace, factorize, solve, solve_units_into,
    state_derivative_factorized,
};

use crate::error::ControlError;

/// One actuated input: a column of `V_map` (3.45).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Actuator {
    /// A reduced joint actuation (Table 2.11), by its index in `Γ` (and in
    /// `Input::joint_actuation`).
    Joint(usize),
    /// Component `k` of the base's actuation wrench, in the base's tilde layout
    /// `[f_x, f_y, f_z, τ_x, τ_y, τ_z]` (`V_act,base = E15ᵀ`, (3.46)).
    Base(usize),
}

/// `Φ, Ψ V_map, Δ, H V_map` at one state, with the buffers to compute them.
#[derive(Clone, Debug)]
pub struct Linearization {
    actuators: Vec<Actuator>,
    /// Each actuator's unit input, in the same order.
    units: Vec<UnitInput>,
    ws: Workspace,
    input: Input,
    /// Body dual accelerations with no actuation, `Φ(x)` (3.39), one per body (tilde layout
    /// columns of a 6 × N matrix).
    phi: DMatrix<f64>,
    /// Joint accelerations with no actuation, `Δ(x)` (3.49).
    delta: DVector<f64>,
    /// `Ψ(x) V_map`: body `i`'s tilde dual acceleration per unit input, rows `6i..6i+6`.
    psi: DMatrix<f64>,
    /// `H(x) V_map`: `Γ̈` per unit input (D × m).
    h: DMatrix<f64>,
    /// The state of the last successful update, if any.
    at: DVector<f64>,
    updated: bool,
}

impl Linearization {
    /// Buffers for `model` and the inputs `actuators` (in the order of `ũ`). Refuses an
    /// actuator that the model does not have, one given twice (two equal columns of `V_map`,
    /// so a rank-deficient input map), and both joints of a coupling (their columns of `Ψ` are
    /// proportional, [`smm_dynamics::coupling`]).
    pub fn new(model: &Model, actuators: &[Actuator]) -> Result<Self, ControlError> {
        let joints = model.joints();
        for c in model.couplings() {
            let (f, l) = (
                joints[c.follower].gamma_offset,
                joints[c.leader].gamma_offset,
            );
            if actuators.contains(&Actuator::Joint(f)) && actuators.contains(&Actuator::Joint(l)) {
                return Err(ControlError::Settings(format!(
                    "joints `{}` and `{}` are both actuated, but the first follows the second \
                     (a coupling): one input moves both, so actuate one of them",
                    joints[c.follower].name, joints[c.leader].name
                )));
            }
        }
        for (i, a) in actuators.iter().enumerate() {
            if actuators[..i].contains(a) {
                return Err(ControlError::Settings(format!(
                    "actuator {a:?} is given twice"
                )));
            }
            let ok = match *a {
                Actuator::Joint(k) => k < model.dof(),
                Actuator::Base(k) => k < 6,
            };
            if !ok {
                return Err(ControlError::Settings(format!(
                    "actuator {a:?} does not exist: the model has {} joint coordinates and 6 base wrench components",
                    model.dof()
                )));
            }
        }
        let (n, d, m) = (model.n_bodies(), model.dof(), actuators.len());
        let units = actuators
            .iter()
            .map(|a| match *a {
                Actuator::Joint(k) => UnitInput::Actuation(k),
                Actuator::Base(k) => UnitInput::BaseWrench(k),
            })
            .collect();
        Ok(Self {
            actuators: actuators.to_vec(),
            units,
            ws: Workspace::new(model),
            input: Input::zero(model),
            phi: DMatrix::zeros(6, n),
            delta: DVector::zeros(d),
            psi: DMatrix::zeros(6 * n, m),
            h: DMatrix::zeros(d, m),
            at: DVector::zeros(model.state_len()),
            updated: false,
        })
    }

    /// The actuated inputs, in the order of `ũ`.
    pub fn actuators(&self) -> &[Actuator] {
        &self.actuators
    }

    /// Recomputes every term at `state`, with the exogenous body wrenches `w` (2.99) in the
    /// drift (`Φ` includes `ℬ₁,non-act`, (3.39)). One factorization, `1 + m` solves; no
    /// allocation.
    pub fn update(
        &mut self,
        model: &Model,
        state: &State,
        exogenous: &[DualQuaternion],
    ) -> Result<(), ControlError> {
        self.updated = false;
        factorize(model, &mut self.ws, state)?;
        if exogenous.len() != self.input.body_wrenches.len() {
            return Err(ControlError::Settings(format!(
                "{} exogenous wrenches given, the model has {} bodies",
                exogenous.len(),
                self.input.body_wrenches.len()
            )));
        }
        self.input.body_wrenches.copy_from_slice(exogenous);
        solve(
            model,
            &mut self.ws,
            state,
            &self.input,
            Terms::DriftAndInput,
        )?;
        for i in 0..model.n_bodies() {
            self.phi.set_column(i, &self.ws.y_dot(i).to_vec6());
        }
        self.delta.copy_from(self.ws.gamma_ddot());
        solve_units_into(
            model,
            &mut self.ws,
            state,
            &self.units,
            &mut self.h,
            &mut self.psi,
        )?;
        self.at.copy_from(&state.x);
        self.updated = true;
        Ok(())
    }

    /// The state equation (2.96) for any `input` at the state of the last [`Self::update`],
    /// from the factorization that update made: one solve, no factorization
    /// ([`smm_dynamics::state_derivative_factorized`]) — the first stage of an RK4 step taken
    /// at a control instant, with the command just computed and any disturbance. Equal to
    /// [`smm_dynamics::state_derivative`] bit for bit. `Ok(false)`, nothing written, if `state`
    /// is not that state (or no update succeeded).
    pub fn state_derivative(
        &mut self,
        model: &Model,
        state: &State,
        input: &Input,
        x_dot: &mut DVector<f64>,
    ) -> Result<bool, smm_dynamics::DynamicsError> {
        if !self.updated || self.at != state.x {
            return Ok(false);
        }
        state_derivative_factorized(model, &mut self.ws, state, input, x_dot)?;
        Ok(true)
    }

    /// The workspace of the last [`Self::update`]: the kinematics of its state and, after
    /// [`Self::state_derivative`], that solve's results (`Γ̇`, `𝒴̇`, reactions).
    pub fn workspace(&self) -> &Workspace {
        &self.ws
    }

    /// `q_{o_i/I}`, body `i`'s pose at the last [`Self::update`]'s state.
    pub fn body_pose(&self, body: usize) -> DualQuaternion {
        self.ws.body_pose(body)
    }

    /// `Γ̇` (2.58) at the last [`Self::update`]'s state.
    pub fn joint_rates(&self) -> &DVector<f64> {
        self.ws.gamma_dot()
    }

    /// `(Φ̃(x))_i`: body `i`'s tilde dual acceleration with no actuation.
    pub fn body_drift(&self, body: usize) -> dq::Vector6 {
        self.phi.fixed_view::<6, 1>(0, body).into_owned()
    }

    /// `(Ψ̃(x))_i V_map`: body `i`'s tilde dual acceleration per unit input (6 × m).
    pub fn body_input_map(&self, body: usize) -> nalgebra::DMatrixView<'_, f64> {
        self.psi.rows(6 * body, 6)
    }

    /// `Δ(x)` of (3.49): `Γ̈` with no actuation.
    pub fn joint_drift(&self) -> &DVector<f64> {
        &self.delta
    }

    /// `H(x) V_map` of (3.49): `Γ̈` per unit input (D × m).
    pub fn joint_input_map(&self) -> &DMatrix<f64> {
        &self.h
    }
}

/// Writes `ũ` into `input` through `V_map` (3.44): each actuator's entry into its joint's
/// reduced actuation or its base wrench component. Other entries are left as they are.
pub fn write_command(actuators: &[Actuator], u: &DVector<f64>, input: &mut Input) {
    for (a, &value) in actuators.iter().zip(u.iter()) {
        match *a {
            Actuator::Joint(k) => input.joint_actuation[k] = value,
            Actuator::Base(k) => {
                let mut tilde = input.base_wrench.to_vec6();
                tilde[k] = value;
                input.base_wrench = DualQuaternion::from_vec6(&tilde);
            }
        }
    }
}
