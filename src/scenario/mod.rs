//! Simulation scenarios in TOML (`docs/scenarios.md`): the model, the initial state, the
//! integrator, the controller and its references, disturbances and the log, validated into a
//! [`Scenario`] with errors that point at `file:line:column`.

mod spec;

pub use spec::{
    Allocation, BarrierSpec, ConditionSpec, Control, Controller, FunctionSpec, Initial,
    Integrator, LogSettings, ReferenceSpec, Scenario, Tracking,
};
