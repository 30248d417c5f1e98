//! Exogenous disturbances on any body: the thesis's sinusoidal force (5.14) of Sec. 5.6.1 along
//! any inertial axis, and a constant inertial wrench.
//!
//! The thesis disturbs the UR10e's cart (its body `𝔢₂`, the child of the prismatic joint, index
//! 1 here) with `W_{𝔢₂,x} = A sin(ω_dis t)` (5.14) "in the X inertial direction", with
//! `A = 0.25 N` and `ω_dis = 10 rad/s` (Table 5.18); [`Disturbance::thesis`] builds exactly that.
//!
//! Frame convention. A disturbance is specified in inertial axes and acts at the body frame's
//! origin, which in this project is the body's center of mass (see `smm_dynamics`). The
//! dynamics take exogenous wrenches `W^{o_i}_{o_i,non-act} = f + ε τ` (2.29), (2.99) about the
//! body's CoM and in body axes ([`smm_dynamics::Input::body_wrenches`]), so [`Disturbance::apply`]
//! only rotates the inertial force and torque into body axes, `f^{o_i} = q* f^I q` (2.11) with
//! `q = q_{o_i/I}` the body's attitude: there is no transport (2.30), since the point of
//! application is already the point the dynamics expect.
//!
//! ```
//! # use nalgebra::Vector3;
//! # use smm_control::Disturbance;
//! # use smm_dynamics::{Body, Input, ModelBuilder, State, Workspace, forward_kinematics};
//! let mut builder = ModelBuilder::new();
//! builder.body(Body { name: "ball".into(), mass: 2.0, inertia: nalgebra::Matrix3::identity() });
//! let model = builder.build().unwrap();
//! let push = Disturbance::sinusoid(&model, 0, Vector3::x(), 0.25, 10.0, 0.0).unwrap();
//! let (state, mut ws) = (State::new(&model), Workspace::new(&model));
//! forward_kinematics(&model, &mut ws, &state);
//! let mut input = Input::zero(&model);
//! push.apply(&model, &ws, 0.1, &mut input).unwrap();
//! assert!((input.body_wrenches[0].r.x - 0.25 * 1.0_f64.sin()).abs() < 1e-15);
//! ```

use crate::thesis;
use dq::{DualQuaternion, Quaternion};
use nalgebra::Vector3;
use smm_dynamics::{Input, Model, Workspace};
use thiserror::Error;

/// Why a disturbance was refused.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum DisturbanceError {
    /// The body index does not exist in the model (or in the input's wrench list).
    #[error("disturbance on body {body}, but the model has {n_bodies} bodies")]
    BodyOutOfRange {
        /// The index asked for.
        body: usize,
        /// Number of bodies available.
        n_bodies: usize,
    },
    /// A parameter (or the time given to [`Disturbance::apply`]) is NaN or infinite.
    #[error("disturbance {what} is not finite")]
    NonFinite {
        /// Which parameter.
        what: &'static str,
    },
    /// The direction of a sinusoidal force has zero (or subnormal) length.
    #[error("disturbance axis has zero length")]
    ZeroAxis,
    /// The input's wrench list does not match the model.
    #[error("input has {got} body wrenches, the model has {expected} bodies")]
    InputLength {
        /// Wrenches in the input.
        got: usize,
        /// Bodies in the model.
        expected: usize,
    },
}

/// The time profile of a disturbance, all vectors in inertial axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Profile {
    /// The force (5.14) `f^I(t) = A sin(ω t + φ) n̂`, no torque.
    Sinusoid {
        /// The unit direction `n̂` in inertial axes (normalized at construction).
        axis: Vector3<f64>,
        /// The amplitude `A` \[N\] (Table 5.18: 0.25 N).
        amplitude: f64,
        /// The angular frequency `ω_dis` \[rad/s\] (Table 5.18: 10 rad/s).
        omega: f64,
        /// The phase `φ` \[rad\] (0 in (5.14)).
        phase: f64,
    },
    /// A constant wrench, force and torque in inertial axes.
    Constant {
        /// Force \[N\], inertial axes.
        force: Vector3<f64>,
        /// Torque \[N m\], inertial axes.
        torque: Vector3<f64>,
    },
}

/// An exogenous wrench on one body, given in inertial axes and applied at the body frame's
/// origin (its center of mass). Build it with [`Disturbance::sinusoid`],
/// [`Disturbance::thesis`] or [`Disturbance::constant`], which validate it against a model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disturbance {
    body: usize,
    profile: Profile,
}

fn finite(v: f64, what: &'static str) -> Result<(), DisturbanceError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(DisturbanceError::NonFinite { what })
    }
}

fn finite3(v: &Vector3<f64>, what: &'static str) -> Result<(), DisturbanceError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(DisturbanceError::NonFinite { what })
    }
}

fn check_body(model: &Model, body: usize) -> Result<(), DisturbanceError> {
    if body < model.n_bodies() {
        Ok(())
    } else {
        Err(DisturbanceError::BodyOutOfRange {
            body,
            n_bodies: model.n_bodies(),
        })
    }
}

impl Disturbance {
    /// The sinusoidal force (5.14), generalized: `f^I(t) = A sin(ω t + φ) n̂` on `body` along the
    /// inertial direction `axis` (normalized here), applied at the body's CoM. Refuses a body
    /// outside `model`, a zero or non-finite axis and non-finite `amplitude`, `omega`, `phase`.
    pub fn sinusoid(
        model: &Model,
        body: usize,
        axis: Vector3<f64>,
        amplitude: f64,
        omega: f64,
        phase: f64,
    ) -> Result<Self, DisturbanceError> {
        check_body(model, body)?;
        finite3(&axis, "axis")?;
        finite(amplitude, "amplitude")?;
        finite(omega, "omega")?;
        finite(phase, "phase")?;
        // Scaled by the largest component first, so that huge axes do not overflow; a zero or
        // subnormal axis has no reliable direction.
        let largest = axis.amax();
        if largest < f64::MIN_POSITIVE {
            return Err(DisturbanceError::ZeroAxis);
        }
        let scaled = axis / largest;
        Ok(Self {
            body,
            profile: Profile::Sinusoid {
                axis: scaled / scaled.norm(),
                amplitude,
                omega,
                phase,
            },
        })
    }

    /// The thesis's disturbance (5.14) with Table 5.18: `0.25 sin(10 t)` N along inertial X on
    /// the cart, body [`thesis::DISTURBED_BODY`] (the child of the prismatic joint of the thesis
    /// model). Refuses a model with fewer than two bodies.
    pub fn thesis(model: &Model) -> Result<Self, DisturbanceError> {
        Self::sinusoid(
            model,
            thesis::DISTURBED_BODY,
            Vector3::x(),
            thesis::DISTURBANCE_AMPLITUDE,
            thesis::DISTURBANCE_OMEGA,
            0.0,
        )
    }

    /// A constant wrench on `body`: `force` \[N\] and `torque` \[N m\] in inertial axes, applied at
    /// (the torque about) the body's CoM. Refuses a body outside `model` and non-finite values.
    pub fn constant(
        model: &Model,
        body: usize,
        force: Vector3<f64>,
        torque: Vector3<f64>,
    ) -> Result<Self, DisturbanceError> {
        check_body(model, body)?;
        finite3(&force, "force")?;
        finite3(&torque, "torque")?;
        Ok(Self {
            body,
            profile: Profile::Constant { force, torque },
        })
    }

    /// The disturbed body's index.
    pub fn body(&self) -> usize {
        self.body
    }

    /// The time profile.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// The inertial force \[N\] and torque about the body's CoM \[N m\] at time `t` \[s\]: (5.14)
    /// `A sin(ω t + φ) n̂` and zero torque for a sinusoid, the constants otherwise.
    pub fn force_at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        match self.profile {
            Profile::Sinusoid {
                axis,
                amplitude,
                omega,
                phase,
            } => (
                axis * (amplitude * (omega * t + phase).sin()),
                Vector3::zeros(),
            ),
            Profile::Constant { force, torque } => (force, torque),
        }
    }

    /// The impulse of the force from `t0` to `t1`, `∫ f^I dt` \[N s\], inertial axes: for (5.14)
    /// `A n̂ (cos(ω t0 + φ) − cos(ω t1 + φ)) / ω` (written without cancellation, and
    /// `A n̂ sin φ (t1 − t0)` at ω = 0); `f (t1 − t0)` for a constant force.
    pub fn impulse(&self, t0: f64, t1: f64) -> Vector3<f64> {
        match self.profile {
            Profile::Sinusoid {
                axis,
                amplitude,
                omega,
                phase,
            } => {
                // cos a − cos b = 2 sin((a + b)/2) sin((b − a)/2), b − a = ω (t1 − t0).
                let dt = t1 - t0;
                let half = 0.5 * omega * dt;
                let sin_half_over_omega = if half.abs() < 1e-8 {
                    0.5 * dt
                } else {
                    half.sin() / omega
                };
                let mid = (0.5 * omega * (t0 + t1) + phase).sin();
                axis * (amplitude * 2.0 * mid * sin_half_over_omega)
            }
            Profile::Constant { force, .. } => force * (t1 - t0),
        }
    }

    /// The wrench the dynamics take, `W^{o_i}_{o_i,non-act} = q* f^I q + ε q* τ^I q` ((2.11),
    /// (2.29), (2.99)): the force (5.14) (or the constant wrench) at time `t` rotated into the
    /// axes of the body whose pose is `q_body = q_{o_i/I}`. Only its attitude is used: the
    /// wrench already acts at the body's origin, its CoM.
    pub fn body_wrench(&self, q_body: &DualQuaternion, t: f64) -> DualQuaternion {
        let (f, tau) = self.force_at(t);
        let q = q_body.r;
        let to_body = |v: Vector3<f64>| q.to_local(Quaternion::pure(v)).vector();
        DualQuaternion::pure(to_body(f), to_body(tau))
    }

    /// Adds the disturbance (5.14) (or the constant wrench) at time `t` to
    /// `input.body_wrenches[body]`, in the body axes and about the CoM that
    /// [`Input::body_wrenches`] expects (see [`Self::body_wrench`]). `ws` must hold the
    /// kinematics of the current state ([`smm_dynamics::forward_kinematics`] or any dynamics
    /// evaluation of it). Adds, so several disturbances compose; reset the input's wrenches
    /// each evaluation. Allocates nothing. Refuses a body outside `model`, an input of another
    /// size and a non-finite `t`.
    pub fn apply(
        &self,
        model: &Model,
        ws: &Workspace,
        t: f64,
        input: &mut Input,
    ) -> Result<(), DisturbanceError> {
        check_body(model, self.body)?;
        if input.body_wrenches.len() != model.n_bodies() {
            return Err(DisturbanceError::InputLength {
                got: input.body_wrenches.len(),
                expected: model.n_bodies(),
            });
        }
        finite(t, "time")?;
        input.body_wrenches[self.body] += self.body_wrench(&ws.body_pose(self.body), t);
        Ok(())
    }
}

/// Adds every disturbance of `disturbances` at time `t` to `input` ([`Disturbance::apply`]);
/// stops at the first refusal. Allocates nothing.
pub fn apply_all(
    disturbances: &[Disturbance],
    model: &Model,
    ws: &Workspace,
    t: f64,
    input: &mut Input,
) -> Result<(), DisturbanceError> {
    disturbances
        .iter()
        .try_for_each(|d| d.apply(model, ws, t, input))
}
