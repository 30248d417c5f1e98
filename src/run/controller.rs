//! The controller of a scenario, built from its [`Controller`] spec: the settings resolved by
//! the scenario layer, and the references that start from the initial state.

use nalgebra::Vector3;
use smm_control::controller::{BoxedReference, Maneuver, Tracking};
use smm_control::maneuver::RelocateAndTrack;
use smm_control::mismatch::{Mismatched, to_controller};
use smm_control::{
    Circle, ConstantPose, Controller as Control, Delayed, JointStabilizer, PointToPoint,
    PoseTracker,
};
use smm_dynamics::{Model, State, Workspace, forward_kinematics, frame_pose};

use crate::scenario::{Controller, ReferenceSpec, Scenario};

/// Builds the controller of `spec` at the initial `state`.
pub(super) fn build(
    model: &Model,
    state: &State,
    spec: &Controller,
) -> Result<Box<dyn Control>, String> {
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, state);
    let error = |e: smm_control::ControlError| e.to_string();
    Ok(match spec {
        Controller::JointStabilization(settings) => {
            Box::new(JointStabilizer::from_settings(model, settings).map_err(error)?)
        }
        Controller::Tracking(tracking) => {
            let settings = &tracking.tracker;
            Box::new(Tracking::new(
                PoseTracker::from_settings(model, settings).map_err(error)?,
                reference(&tracking.base_reference, ws.body_pose(settings.base))?,
                reference(
                    &tracking.end_effector_reference,
                    frame_pose(&ws, settings.end_effector, &settings.end_effector_offset),
                )?,
            ))
        }
        Controller::RelocateAndTrack {
            tracking,
            hold,
            center,
            settings,
        } => {
            let tracker = &tracking.tracker;
            let maneuver = RelocateAndTrack::from_settings(
                model,
                state,
                tracker,
                hold.as_slice(),
                *center,
                settings.clone(),
            )
            .map_err(error)?;
            Box::new(Maneuver::new(
                maneuver,
                reference(
                    &tracking.end_effector_reference,
                    frame_pose(&ws, tracker.end_effector, &tracker.end_effector_offset),
                )?,
            ))
        }
    })
}

/// The controller of `spec` on `scenario`'s controller model, driving its plant from the
/// plant's initial `state` ([`Mismatched`]): built at that state seen in the controller's
/// frames.
pub(super) fn mismatched(
    scenario: &Scenario,
    state: &State,
    spec: &Controller,
) -> Result<Box<dyn Control>, String> {
    let model = &scenario.controller_model().model;
    let com_offset = scenario.plant.as_ref().map_or_else(
        || vec![Vector3::zeros(); model.n_bodies()],
        |p| p.com_offset.clone(),
    );
    let mut view = State::new(model);
    to_controller(state, &com_offset, &mut view);
    let inner = build(model, &view, spec)?;
    Mismatched::new(inner, model.clone(), com_offset)
        .map(|c| Box::new(c) as Box<dyn Control>)
        .map_err(|e| e.to_string())
}

/// The reference of `spec` for a body whose pose at t = 0 is `start`.
fn reference(spec: &ReferenceSpec, start: dq::DualQuaternion) -> Result<BoxedReference, String> {
    let error = |e: smm_control::ReferenceError| e.to_string();
    Ok(match spec {
        ReferenceSpec::Hold => Box::new(ConstantPose::new(start).map_err(error)?),
        ReferenceSpec::Constant { pose } => Box::new(ConstantPose::new(*pose).map_err(error)?),
        ReferenceSpec::Circle {
            center,
            radius,
            rate,
            plane,
            attitude,
        } => Box::new(Circle::new(*center, *radius, *rate, *plane, *attitude).map_err(error)?),
        ReferenceSpec::PointToPoint {
            pose,
            start: delay,
            duration,
        } => Box::new(Delayed::new(
            PointToPoint::new(start, *pose, *duration).map_err(error)?,
            *delay,
        )),
    })
}
