//! Errors of the controllers.

use smm_dynamics::{DynamicsError, IntegrationError};
use thiserror::Error;

use crate::barrier::BarrierError;
use crate::qp::QpError;
use crate::reference::ReferenceError;

/// Why a controller could not be built or could not compute a command.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ControlError {
    /// The dynamics behind the feedback-linearization terms failed.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// A setting that does not fit the model.
    #[error("{0}")]
    Settings(String),
    /// A barrier's settings that do not fit the model or the other barriers: the barrier's
    /// position in [`QpSettings::barriers`](crate::settings::QpSettings::barriers) and the
    /// message, which names it (``barrier `elbow`: …``).
    #[error("{message}")]
    BarrierSettings {
        /// The barrier's position in the list.
        index: usize,
        /// What is wrong with it.
        message: String,
    },
    /// A barrier could not write its row of (4.48).
    #[error(transparent)]
    Barrier(#[from] BarrierError),
    /// The CLF-CBF-QP (4.53) could not be solved.
    #[error(transparent)]
    Qp(#[from] QpError),
    /// A reference sampled at a step was non-finite or not a unit pose.
    #[error(transparent)]
    Reference(#[from] ReferenceError),
    /// The command computed has a NaN or infinite entry (it is never returned).
    #[error("the command has a non-finite entry (entry {0})")]
    NonFiniteCommand(usize),
    /// The integrator of a closed loop failed.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// The state or the command of a closed loop stopped being finite.
    #[error("{0} is not finite: the run diverged")]
    Diverged(&'static str),
    /// The square input map of (3.82) is singular at this state.
    #[error("the input map E(x) of (3.73) is singular at this state")]
    Singular,
}
