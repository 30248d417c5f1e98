//! The JSON Schemas (draft 2020-12) of the log's channels. Every field carries a description
//! with its unit; vectors are flat arrays (Foxglove's Plot cannot index nested arrays), sized
//! and labelled for the model the log is written for.

use serde_json::{Value, json};
use smm_dynamics::{JointType, Model};

use super::Channel;

const DRAFT: &str = "https://json-schema.org/draft/2020-12/schema";

/// The labels and units of Γ's entries, `name` or `name.component`, in Γ's order.
pub(crate) fn coordinates(model: &Model) -> Vec<(String, &'static str)> {
    let mut joints: Vec<_> = model.joints().iter().collect();
    joints.sort_by_key(|j| j.gamma_offset);
    let mut out = Vec::with_capacity(model.dof());
    for j in joints {
        let parts: &[(&str, &str)] = match j.kind {
            JointType::Revolute => &[("", "rad")],
            JointType::Prismatic => &[("", "m")],
            JointType::Spherical => &[("phi", "rad"), ("theta", "rad"), ("psi", "rad")],
            JointType::Cylindrical => &[("theta", "rad"), ("z", "m")],
            JointType::Cartesian => &[("x", "m"), ("y", "m"), ("z", "m")],
        };
        for (component, unit) in parts {
            let label = if component.is_empty() {
                j.name.clone()
            } else {
                format!("{}.{component}", j.name)
            };
            out.push((label, *unit));
        }
    }
    out
}

fn rate_unit(unit: &str) -> &'static str {
    if unit == "rad" { "rad/s" } else { "m/s" }
}

fn effort_unit(unit: &str) -> &'static str {
    if unit == "rad" { "N·m" } else { "N" }
}

/// `"[0] rail [m], [1] shoulder_pan [rad], …"`.
fn list(coords: &[(String, &'static str)], unit: fn(&str) -> &'static str) -> String {
    coords
        .iter()
        .enumerate()
        .map(|(i, (label, u))| format!("[{i}] {label} [{}]", unit(u)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn number(description: &str) -> Value {
    json!({ "type": "number", "description": description })
}

fn array(len: usize, description: &str) -> Value {
    json!({
        "type": "array",
        "items": { "type": "number" },
        "minItems": len,
        "maxItems": len,
        "description": description,
    })
}

fn object(title: &str, description: &str, properties: Value) -> Value {
    let required: Vec<String> = properties
        .as_object()
        .map(|p| p.keys().cloned().collect())
        .unwrap_or_default();
    json!({
        "$schema": DRAFT,
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}

fn t() -> Value {
    number("Simulated time t [s] (the message's log time is t in ns).")
}

const DQ8: &str = "as a dual quaternion [r0, r1, r2, r3, d0, d1, d2, d3]: real part then dual \
                   part, scalar first";

/// The schema of `channel` for `model`.
pub(crate) fn schema(channel: Channel, model: &Model) -> Value {
    let coords = coordinates(model);
    let d = coords.len();
    let ident = |u: &str| -> &'static str { if u == "rad" { "rad" } else { "m" } };
    match channel {
        Channel::Joints => object(
            "smm.Joints",
            "Joint coordinates Γ and their rates Γ̇ (2.36), (2.58).",
            json!({
                "t": t(),
                "gamma": array(d, &format!("Γ, joint coordinates: {}.", list(&coords, ident))),
                "gamma_dot": array(d, &format!("Γ̇, joint rates: {}.", list(&coords, rate_unit))),
            }),
        ),
        Channel::Actuation => object(
            "smm.Actuation",
            "The actuation applied (held since the last control instant).",
            json!({
                "t": t(),
                "joint_actuation": array(d, &format!(
                    "Joint torques and forces, Γ's order: {}.", list(&coords, effort_unit))),
                "base_wrench": array(6,
                    "Base actuation wrench in base axes [f_x, f_y, f_z, τ_x, τ_y, τ_z] \
                     [N, N, N, N·m, N·m, N·m]."),
            }),
        ),
        Channel::Reactions => {
            let mut joints: Vec<_> = model.joints().iter().collect();
            joints.sort_by_key(|j| j.reaction_offset);
            let parts = joints
                .iter()
                .map(|j| {
                    let n = 6 - j.dof();
                    format!(
                        "{} [{}..{})",
                        j.name,
                        j.reaction_offset,
                        j.reaction_offset + n
                    )
                })
                .collect::<Vec<_>>()
                .join(", ");
            object(
                "smm.Reactions",
                "Joint reaction wrenches (2.95): every joint's constrained components.",
                json!({
                    "t": t(),
                    "reactions": array(model.n_reactions(), &format!(
                        "Reduced reaction wrenches 𝒯 (2.57), per joint the constrained \
                         components of its wrench in joint axes, forces [N] then torques \
                         [N·m]; index ranges: {parts}.")),
                }),
            )
        }
        Channel::Tracking => {
            let body = |k: usize| {
                json!({
                    "type": "string",
                    "description": format!("Name of tracked body {k} (index {k} of the \
                        tracker's [base, end effector] pair, (3.86)–(3.88))."),
                })
            };
            let mut p = serde_json::Map::new();
            p.insert("t".into(), t());
            p.insert("body_0".into(), body(0));
            p.insert("body_1".into(), body(1));
            for k in 0..2 {
                p.insert(
                    format!("dual_pose_error_{k}"),
                    array(8, &format!(
                        "Dual pose error q_{{X/R}} of tracked body {k} (3.86), {DQ8}; real part \
                         [-], dual part [m] (½ q r)."
                    )),
                );
                p.insert(
                    format!("dual_velocity_error_{k}"),
                    array(8, &format!(
                        "Dual velocity error ω^X_{{X/R}} of tracked body {k} (3.87), {DQ8}; real \
                         part angular [rad/s], dual part linear [m/s]; scalars 0."
                    )),
                );
                p.insert(
                    format!("position_error_{k}"),
                    number(&format!(
                        "Position error |r_{{X/R}}| of tracked body {k} [m]."
                    )),
                );
                p.insert(
                    format!("attitude_error_{k}"),
                    number(&format!(
                        "Attitude error of tracked body {k}: rotation angle of q_{{X/R}} [rad]."
                    )),
                );
            }
            p.insert(
                "lyapunov".into(),
                number(
                    "The control Lyapunov function V (3.92) [mixed: a gain-weighted sum of squared \
                 pose and velocity errors].",
                ),
            );
            object(
                "smm.Tracking",
                "Pose tracking errors of the two tracked bodies and the CLF.",
                Value::Object(p),
            )
        }
        Channel::Energy => object(
            "smm.Energy",
            "Kinetic energy, dual momentum about the inertial origin, and the system's CoM.",
            json!({
                "t": t(),
                "kinetic_energy": number("Kinetic energy (2.72) [J]."),
                "dual_momentum": array(8, &format!(
                    "Dual momentum about the inertial origin (2.71), {DQ8}: [0, P; 0, L] with \
                     the linear momentum P [N·s] in the real part and the angular momentum L \
                     [N·m·s] in the dual part, in inertial axes.")),
                "center_of_mass": array(3,
                    "The system's centre of mass [x, y, z] in the inertial frame [m]."),
            }),
        ),
        Channel::Manipulability => object(
            "smm.Manipulability",
            "The manipulability index (5.4) of the end effector.",
            json!({
                "t": t(),
                "manipulability": number(
                    "Manipulability index w = √det(J Jᵀ) (5.4) of the end effector (the tracked \
                     one, else the last body) [mixed: the product of the Jacobian's row units]."),
            }),
        ),
        Channel::Barriers => object(
            "smm.Barriers",
            "The QP's control barrier functions, in row order; names[i] goes with h[i] and \
             value[i].",
            json!({
                "t": t(),
                "names": {
                    "type": "array",
                    "items": { "type": "string" },
                    "description": "Each barrier's name in the scenario.",
                },
                "h": {
                    "type": "array",
                    "items": { "type": "number" },
                    "description": "h(Γ) (4.34) of each barrier [the unit of its constrained \
                                    quantity: rad, m or the manipulability's].",
                },
                "value": {
                    "type": "array",
                    "items": { "type": "number" },
                    "description": "Each barrier's own scalar: B (4.38) for the reciprocal \
                                    condition [1/unit of h], h − h_min for the exponential one \
                                    [unit of h].",
                },
            }),
        ),
        Channel::Qp => object(
            "smm.Qp",
            "The CLF-CBF-QP's (4.53) last solve.",
            json!({
                "t": t(),
                "status": { "type": "string", "description": "Clarabel's status [text]." },
                "source": {
                    "type": "string",
                    "description": "What produced the applied answer (polished, raw or a \
                                    fallback) [text].",
                },
                "iterations": {
                    "type": "integer",
                    "minimum": 0,
                    "description": "Interior-point iterations [count].",
                },
                "delta": number("The CLF relaxation δ [units of V̇]."),
                "solve_time_us": number("Wall time of the whole controller step [µs]."),
            }),
        ),
        Channel::Phase => object(
            "smm.Phase",
            "The maneuver's phase.",
            json!({
                "t": t(),
                "phase": {
                    "type": "string",
                    "description": "Relocating, Settling or Tracking [text].",
                },
            }),
        ),
        Channel::Frames => frame_transforms(),
    }
}

/// `foxglove.FrameTransforms`, the field structure of the foxglove-sdk's
/// `schemas/jsonschema/FrameTransforms.json`, with our units in the descriptions.
fn frame_transforms() -> Value {
    json!({
        "$schema": DRAFT,
        "title": "foxglove.FrameTransforms",
        "description": "The pose of every body frame o_i (child_frame_id = body name) and every \
                        joint frame i (child_frame_id = joint name) in the inertial frame \
                        (parent_frame_id = \"world\").",
        "type": "object",
        "properties": {
            "transforms": {
                "type": "array",
                "description": "One transform per body, then one per joint frame.",
                "items": {
                    "title": "foxglove.FrameTransform",
                    "description": "q_{X/I} as a transform: the child frame's origin and \
                                    attitude in the parent frame.",
                    "type": "object",
                    "properties": {
                        "timestamp": {
                            "type": "object",
                            "title": "time",
                            "description": "Simulated time t of the transform.",
                            "properties": {
                                "sec": {
                                    "type": "integer",
                                    "minimum": 0,
                                    "description": "Whole seconds of t [s].",
                                },
                                "nsec": {
                                    "type": "integer",
                                    "minimum": 0,
                                    "maximum": 999_999_999,
                                    "description": "Nanoseconds of t past sec [ns].",
                                },
                            },
                            "required": ["sec", "nsec"],
                        },
                        "parent_frame_id": {
                            "type": "string",
                            "description": "The inertial frame I, \"world\".",
                        },
                        "child_frame_id": {
                            "type": "string",
                            "description": "The body's or the joint's name.",
                        },
                        "translation": {
                            "title": "foxglove.Vector3",
                            "description": "The frame's origin in inertial coordinates, \
                                            r^I_{X/I} = 2 q_d q_r* [m].",
                            "type": "object",
                            "properties": {
                                "x": { "type": "number", "description": "x [m]" },
                                "y": { "type": "number", "description": "y [m]" },
                                "z": { "type": "number", "description": "z [m]" },
                            },
                            "required": ["x", "y", "z"],
                        },
                        "rotation": {
                            "title": "foxglove.Quaternion",
                            "description": "The frame's attitude q_{X/I} (the pose's real \
                                            part) [-].",
                            "type": "object",
                            "properties": {
                                "x": { "type": "number", "description": "x [-]" },
                                "y": { "type": "number", "description": "y [-]" },
                                "z": { "type": "number", "description": "z [-]" },
                                "w": { "type": "number", "description": "w, the scalar [-]" },
                            },
                            "required": ["x", "y", "z", "w"],
                        },
                    },
                    "required": [
                        "timestamp", "parent_frame_id", "child_frame_id", "translation",
                        "rotation"
                    ],
                },
            },
        },
        "required": ["transforms"],
    })
}

/// `smm.Summary`, the fields of [`crate::summary::Summary`] as serde writes them.
pub(crate) fn summary() -> Value {
    let opt = |description: &str| json!({ "type": ["number", "null"], "description": description });
    let mut schema = object(
        "smm.Summary",
        "The figures of the run (smm::summary::Summary), written once when the log finishes.",
        json!({
            "scenario": { "type": "string", "description": "The scenario's name [text]." },
            "outcome": {
                "type": "string",
                "description": "How the run ended: completed, interrupted or failed: <why> [text].",
            },
            "simulated_time": opt("Simulated time reached [s]; null if not finite (see non_finite)."),
            "steps": {
                "type": "integer",
                "minimum": 0,
                "description": "Control steps taken (integrator steps when uncontrolled) [count].",
            },
            "wall_time": opt("Wall time of the simulation [s]; null if not finite."),
            "real_time_factor": opt("Simulated time over wall time [-]; null if not finite."),
            "position_error_max": opt("The end effector's largest position error [m]; null when not tracking."),
            "position_error_final": opt("The end effector's final position error [m]; null when not tracking."),
            "attitude_error_max": opt("The end effector's largest attitude error [rad]; null when not tracking."),
            "attitude_error_final": opt("The end effector's final attitude error [rad]; null when not tracking."),
            "manipulability_min": opt("The smallest manipulability index (5.4) seen [as /manipulability]; null when the run stopped before its first sample."),
            "barrier_min": {
                "type": "array",
                "description": "The smallest h of each barrier, in row order, as [name, h_min] pairs [text, unit of h].",
                "items": {
                    "type": "array",
                    "prefixItems": [{ "type": "string" }, { "type": ["number", "null"] }],
                    "items": false,
                    "minItems": 2,
                },
            },
            "actuation_max": {
                "type": "array",
                "items": { "type": ["number", "null"] },
                "description": "The largest |actuation| of each joint coordinate, Γ's order, null if not finite [N·m or N].",
            },
            "energy_drift": opt("Uncontrolled runs: max |E − E₀| / E₀ [-]; null otherwise."),
            "momentum_drift": opt("Uncontrolled runs: max |H − H₀| / |H₀| [-]; null otherwise."),
            "qp_fallbacks": {
                "type": "integer",
                "minimum": 0,
                "description": "QP steps answered by a fallback [count].",
            },
            "qp_clarabel": {
                "type": "integer",
                "minimum": 0,
                "description": "QP steps on which Clarabel ran; the others reused the previous active set [count].",
            },
            "qp_relaxed": {
                "type": "integer",
                "minimum": 0,
                "description": "QP steps that relaxed the CLF (δ > 0) [count].",
            },
            "non_finite": {
                "type": "array",
                "items": { "type": "string" },
                "description": "The figures that were not finite, written as null, as `field = value` (`momentum_drift = inf`); absent when all are finite [text].",
            },
        }),
    );
    // `non_finite` is written only when some figure is not finite.
    if let Some(required) = schema["required"].as_array_mut() {
        required.retain(|k| k != "non_finite");
    }
    schema
}
