//! From a URDF's links and joints to smm's bodies and joints.
//!
//! - The root link becomes the free-floating base (Pinocchio's
//!   `buildModelFromUrdf(path, JointModelFreeFlyer())`).
//! - A fixed joint merges its child link into the link carrying its parent: masses, centres of
//!   mass and inertias are lumped (parallel-axis theorem), and the merged link's frame is kept as
//!   a named [`Frame`].
//! - Every other link is a body. Its frame `o` sits at its (lumped) centre of mass with the link
//!   frame's axes, so its inertia is the `<inertial>` one turned from the `<inertial>` origin's
//!   axes into the link's, `R I Rᵀ`.
//! - A revolute, continuous or prismatic joint on axis `a` gets a joint frame turned by `R_a`
//!   (`R_a ẑ = a`) from the URDF joint frame, so that its motion is about or along its Z; the
//!   child body's attitude in it is then `R_aᵀ`, so that the child link frame is the URDF's:
//!   `R_J R_a R_z(θ) R_aᵀ = R_J Rot(a, θ)`.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use smm_dynamics::{
    Body, JointSpec, JointType, MAX_LENGTH, Model, ModelBuilder, ModelError, TRIANGLE_TOLERANCE,
};

use super::chains::{Chain, chain_at, unit_axis};
use super::xml::{Joint, Kind, Link, Robot};
use crate::model_file::annotations::{Frame, JointLimits, Mimic};
use crate::model_file::error::{Location, ModelFileError};

/// The model of a URDF and what it carries beside the dynamics.
pub(super) struct Assembled {
    pub model: Model,
    pub frames: Vec<Frame>,
    pub limits: Vec<JointLimits>,
    pub mimics: Vec<Mimic>,
    pub warnings: Vec<String>,
}

/// A URDF's bodies and joints before they are validated into a model (so that they can be
/// mounted on a body of another model, `super::super::mount`).
pub(crate) struct Parts {
    /// Bodies, the root first, in depth-first order (the root's mass may be zero when mounted).
    pub bodies: Vec<Body>,
    /// Joints, the same order as their child bodies.
    pub joints: Vec<JointSpec>,
    /// Every link's frame: its name, its body's name and its pose in that body's frame.
    pub frames: Vec<(String, String, Isometry3<f64>)>,
    /// Each joint's limits, the order of `joints`.
    pub limits: Vec<JointLimits>,
    pub mimics: Vec<Mimic>,
    pub warnings: Vec<String>,
    /// The root body's frame in the root link's frame: its (lumped) centre of mass.
    pub root_com: Vector3<f64>,
}

fn error(at: &Location, message: String) -> ModelFileError {
    ModelFileError::Format {
        at: at.clone(),
        message,
    }
}

/// A body being gathered: the link that carries it and its lumped mass properties in that
/// link's frame.
struct Lump {
    link: usize,
    /// The joint that moves it (`None` for the root).
    joint: Option<usize>,
    mass: f64,
    /// Σ m c, in the carrying link's frame.
    first_moment: Vector3<f64>,
    /// Σ (I_c + m (|c|² E − c cᵀ)): the inertia about the carrying link's origin, its axes.
    inertia_origin: Matrix3<f64>,
}

impl Lump {
    /// The centre of mass in the carrying link's frame (its origin if massless).
    fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// The inertia about the centre of mass, in the carrying link's axes.
    fn inertia(&self) -> Matrix3<f64> {
        let c = self.com();
        let shift = self.mass * (c.norm_squared() * Matrix3::identity() - c * c.transpose());
        let i = self.inertia_origin - shift;
        (i + i.transpose()) * 0.5
    }
}

/// The topology of `robot`: the root link, and each link's parent joint. Refuses joints naming
/// links that do not exist, a link with two parent joints, no root, two roots and cycles.
fn topology(robot: &Robot) -> Result<(usize, Vec<Option<usize>>), ModelFileError> {
    for (k, link) in robot.links.iter().enumerate() {
        if let Some(first) = robot.links[..k].iter().find(|l| l.name == link.name) {
            return Err(error(
                &link.at,
                format!(
                    "two links are called `{}` (the first at {})",
                    link.name, first.at
                ),
            ));
        }
    }
    let index = |name: &str| robot.links.iter().position(|l| l.name == name);
    let mut parent_joint = vec![None; robot.links.len()];
    for (k, joint) in robot.joints.iter().enumerate() {
        if let Some(first) = robot.joints[..k].iter().find(|j| j.name == joint.name) {
            return Err(error(
                &joint.at,
                format!(
                    "two joints are called `{}` (the first at {})",
                    joint.name, first.at
                ),
            ));
        }
        let missing = |link: &str, at: &Location, role: &str| {
            error(
                at,
                format!(
                    "joint `{}`: its {role} link `{link}` is not defined (no <link name=\"{link}\">)",
                    joint.name
                ),
            )
        };
        index(&joint.parent).ok_or_else(|| missing(&joint.parent, &joint.parent_at, "parent"))?;
        let c =
            index(&joint.child).ok_or_else(|| missing(&joint.child, &joint.child_at, "child"))?;
        if joint.parent == joint.child {
            return Err(error(
                &joint.child_at,
                format!(
                    "joint `{}`: link `{}` is its own parent (a cycle)",
                    joint.name, joint.child
                ),
            ));
        }
        if let Some(first) = parent_joint[c] {
            let first: &Joint = &robot.joints[first];
            return Err(error(
                &joint.child_at,
                format!(
                    "link `{}` is the child of two joints, `{}` and `{}`: a URDF is a tree, each \
                     link but the root has one parent joint (a closed chain or a cycle)",
                    joint.child, first.name, joint.name
                ),
            ));
        }
        parent_joint[c] = Some(k);
    }
    let mut roots = (0..robot.links.len()).filter(|&l| parent_joint[l].is_none());
    let Some(root) = roots.next() else {
        let link = &robot.links[0];
        return Err(error(
            &link.at,
            format!(
                "no root link: every link is some joint's child, so the joints form a cycle \
                 (through `{}`)",
                link.name
            ),
        ));
    };
    if let Some(second) = roots.next() {
        let (first, second) = (&robot.links[root], &robot.links[second]);
        return Err(error(
            &second.at,
            format!(
                "two root links, `{}` and `{}`: no joint has `{}` as its child, so it is not \
                 connected to the tree of `{}` (a URDF has one root)",
                first.name, second.name, second.name, first.name
            ),
        ));
    }
    Ok((root, parent_joint))
}

/// The links in depth-first order from `root`, children in the file's joint order, each with
/// its parent joint; refuses links the root does not reach (they lie on a cycle).
fn depth_first(
    robot: &Robot,
    root: usize,
    parent_joint: &[Option<usize>],
) -> Result<Vec<usize>, ModelFileError> {
    let index = |name: &str| robot.links.iter().position(|l| l.name == name);
    let mut order = Vec::with_capacity(robot.links.len());
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        order.push(l);
        let first = stack.len();
        let name = &robot.links[l].name;
        stack.extend(
            robot
                .joints
                .iter()
                .filter(|j| &j.parent == name)
                .filter_map(|j| index(&j.child)),
        );
        stack[first..].reverse();
    }
    if let Some(lost) = (0..robot.links.len()).find(|l| !order.contains(l)) {
        let link = &robot.links[lost];
        let joint = parent_joint[lost].map(|j| robot.joints[j].name.as_str());
        return Err(error(
            &link.at,
            format!(
                "link `{}` is not reachable from the root link `{}`: its joints (`{}`) form a \
                 cycle",
                link.name,
                robot.links[root].name,
                joint.unwrap_or_default()
            ),
        ));
    }
    Ok(order)
}

/// Checks a link's own `<inertial>`: a non-negative finite mass, an inertia that is positive
/// semi-definite and obeys the triangle inequality, none on a massless link.
fn check_inertial(link: &Link) -> Result<(), ModelFileError> {
    let Some(inertial) = &link.inertial else {
        return Ok(());
    };
    let name = &link.name;
    if inertial.mass < 0.0 {
        return Err(error(
            &inertial.mass_at,
            format!("link `{name}`: mass {} kg is negative", inertial.mass),
        ));
    }
    let i = &inertial.inertia;
    if inertial.mass == 0.0 {
        if i.iter().any(|&x| x != 0.0) {
            return Err(error(
                &inertial.inertia_at,
                format!("link `{name}`: a massless link with a nonzero inertia is not physical"),
            ));
        }
        return Ok(());
    }
    let mut moments = [0.0; 3];
    moments.copy_from_slice(i.symmetric_eigenvalues().as_slice());
    moments.sort_by(f64::total_cmp);
    let [i1, i2, i3] = moments;
    if i1 < -1e-12 * i3.abs().max(f64::MIN_POSITIVE) {
        return Err(error(
            &inertial.inertia_at,
            format!(
                "link `{name}`: the inertia is not positive semi-definite (principal moments \
                 {moments:?} kg m²)"
            ),
        ));
    }
    if i3 - (i1 + i2) > TRIANGLE_TOLERANCE * i3 {
        return Err(error(
            &inertial.inertia_at,
            format!(
                "link `{name}`: the principal moments of inertia {moments:?} kg m² violate the \
                 triangle inequality (the largest exceeds the sum of the other two, which no \
                 rigid body does)"
            ),
        ));
    }
    Ok(())
}

/// The rotation taking Z onto the unit `axis`.
pub(super) fn axis_rotation(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::z(), axis).unwrap_or_else(|| {
        // Opposite to Z: half a turn about X.
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), core::f64::consts::PI)
    })
}

/// The joint's limits (positions ignored on continuous joints, a zero speed or effort and a
/// position bound beyond `MAX_LENGTH` read as none), refused if inverted or negative.
fn limits(joint: &Joint) -> Result<JointLimits, ModelFileError> {
    let Some(limit) = &joint.limit else {
        return Ok(JointLimits::default());
    };
    let name = &joint.name;
    let positions = joint.kind != Kind::Continuous;
    // URDF requires `velocity` and `effort` on revolute and prismatic joints; 0 is what writers
    // (`smm export` among them) put where they know none, so it reads as no limit.
    let given = |v: Option<f64>| v.filter(|&v| v != 0.0);
    // A position bound at `MAX_LENGTH` or beyond bounds nothing (`smm export` writes ±MAX_LENGTH
    // for prismatic joints without limits, since URDF's readers take a missing one as 0).
    let out = JointLimits {
        lower: limit.lower.filter(|&v| positions && v > -MAX_LENGTH),
        upper: limit.upper.filter(|&v| positions && v < MAX_LENGTH),
        velocity: given(limit.velocity),
        effort: given(limit.effort),
    };
    if let (Some(lower), Some(upper)) = (out.lower, out.upper)
        && lower > upper
    {
        return Err(error(
            &limit.at,
            format!("joint `{name}`: inverted limits, lower {lower} > upper {upper}"),
        ));
    }
    for (key, value) in [("velocity", out.velocity), ("effort", out.effort)] {
        if let Some(v) = value
            && v < 0.0
        {
            return Err(error(
                &limit.at,
                format!("joint `{name}`: the {key} limit {v} is negative"),
            ));
        }
    }
    Ok(out)
}

/// The smm model of `robot` (see the module's documentation).
pub(super) fn assemble(robot: &Robot) -> Result<Assembled, ModelFileError> {
    let parts = parts(robot, false, false)?;
    let mut builder = ModelBuilder::new();
    for b in &parts.bodies {
        builder.body(b.clone());
    }
    for j in &parts.joints {
        builder.joint(j.clone());
    }
    let model = builder.build().map_err(|e| located(robot, e))?;
    let frames = Frame::on_bodies(&model, parts.frames);
    Ok(Assembled {
        model,
        frames,
        limits: parts.limits,
        mimics: parts.mimics,
        warnings: parts.warnings,
    })
}

/// The bodies and joints of `robot` (see the module's documentation); a massless root is
/// refused unless `mounted` (it is then merged into the body it is mounted on); its `<mimic>`s
/// marked `coupled` if `couple_mimics`, else each with a warning.
pub(crate) fn parts(
    robot: &Robot,
    mounted: bool,
    couple_mimics: bool,
) -> Result<Parts, ModelFileError> {
    let (root, parent_joint) = topology(robot)?;
    let order = depth_first(robot, root, &parent_joint)?;
    let mut warnings = Vec::new();
    let links = &robot.links;
    let link_index = |name: &str| links.iter().position(|p| p.name == name).unwrap_or(0);
    // Chains of joints through massless links that are one S, C or U joint: by first joint;
    // per link, whether it is inside one and the chain it ends.
    let mut chains: Vec<Option<Chain>> = vec![None; robot.joints.len()];
    let mut inside = vec![false; links.len()];
    let mut ends: Vec<Option<usize>> = vec![None; links.len()];
    for &l in &order {
        let Some(j) = parent_joint[l] else { continue };
        if inside[link_index(&robot.joints[j].parent)] || ends[l].is_some() || inside[l] {
            continue;
        }
        if let Some(chain) = chain_at(robot, j) {
            let (last, between) = chain.joints.split_last().unwrap_or((&j, &[]));
            for &k in between {
                inside[link_index(&robot.joints[k].child)] = true;
            }
            ends[link_index(&robot.joints[*last].child)] = Some(j);
            chains[j] = Some(chain);
        }
    }
    // Per link: the body carrying it and its pose in that body's link frame.
    let mut carrier = vec![(usize::MAX, Isometry3::identity()); links.len()];
    let mut lumps: Vec<Lump> = Vec::new();
    for &l in &order {
        let link = &links[l];
        check_inertial(link)?;
        if inside[l] {
            continue; // moves with the chain: no body, no frame
        }
        if let Some(first) = ends[l] {
            lumps.push(Lump::new(l, Some(first)));
            carrier[l] = (lumps.len() - 1, Isometry3::identity());
            if let Some(inertial) = &link.inertial {
                let last = lumps.len() - 1;
                lumps[last].add(&inertial.origin, inertial.mass, &inertial.inertia);
            }
            continue;
        }
        let (body, pose) = match parent_joint[l].map(|j| (j, &robot.joints[j])) {
            None => {
                lumps.push(Lump::new(l, None));
                (lumps.len() - 1, Isometry3::identity())
            }
            Some((j, joint)) => {
                let parent = links
                    .iter()
                    .position(|p| p.name == joint.parent)
                    .unwrap_or(0);
                let (parent_body, parent_pose) = carrier[parent];
                match joint.kind {
                    Kind::Fixed => (parent_body, parent_pose * joint.origin),
                    Kind::Revolute | Kind::Continuous | Kind::Prismatic => {
                        lumps.push(Lump::new(l, Some(j)));
                        (lumps.len() - 1, Isometry3::identity())
                    }
                    Kind::Floating | Kind::Planar => {
                        return Err(error(
                            &joint.at,
                            format!(
                                "joint `{}`: a {} joint has no counterpart among smm's joint \
                                 types (R, P, S, C, U: one rigid body per joint, every body \
                                 with mass); describe it as a chain of those joints in a model \
                                 TOML, or make it the root (the base is free-floating)",
                                joint.name,
                                joint.kind.name()
                            ),
                        ));
                    }
                }
            }
        };
        carrier[l] = (body, pose);
        if let Some(inertial) = &link.inertial {
            lumps[body].add(&(pose * inertial.origin), inertial.mass, &inertial.inertia);
        }
    }
    let mut bodies = Vec::with_capacity(lumps.len());
    let mut joints = Vec::with_capacity(lumps.len());
    let mut limits_out = Vec::new();
    let mut mimics = Vec::new();
    for (b, lump) in lumps.iter().enumerate() {
        let link = &links[lump.link];
        if lump.mass <= 0.0 && !(mounted && b == 0) {
            return Err(massless(robot, &lumps, b));
        }
        bodies.push(Body {
            name: link.name.clone(),
            mass: lump.mass,
            inertia: lump.inertia(),
        });
        let Some(j) = lump.joint else { continue };
        let joint = &robot.joints[j];
        let (kind, turn) = match &chains[j] {
            Some(chain) => (chain.kind, chain.frame),
            None => {
                if joint.axis.is_none() {
                    warnings.push(format!(
                        "{}: joint `{}` has no <axis>: the URDF default (1, 0, 0) is used",
                        joint.at, joint.name
                    ));
                }
                let axis = unit_axis(joint).ok_or_else(|| {
                    let at = joint.axis.as_ref().map_or(&joint.at, |(_, at)| at);
                    error(at, format!("joint `{}`: the axis is zero", joint.name))
                })?;
                let kind = if joint.kind == Kind::Prismatic {
                    JointType::Prismatic
                } else {
                    JointType::Revolute
                };
                (kind, axis_rotation(&axis))
            }
        };
        let (parent_body, parent_pose) = carrier[link_index(&joint.parent)];
        let joint_in_link = parent_pose * joint.origin;
        joints.push(JointSpec {
            name: joint.name.clone(),
            kind,
            parent: links[lumps[parent_body].link].name.clone(),
            child: link.name.clone(),
            q_joint_parent: (joint_in_link.rotation * turn).into(),
            r_joint_parent: joint_in_link.translation.vector - lumps[parent_body].com(),
            q_child_joint: turn.inverse().into(),
            r_child_joint: lump.com(),
        });
        if chains[j].is_some() {
            limits_out.push(JointLimits::default());
            continue;
        }
        limits_out.push(limits(joint)?);
        if let Some(m) = &joint.mimic {
            if !couple_mimics {
                warnings.push(format!(
                    "{}: joint `{}` mimics `{}`: imported as an independent joint (as \
                     Pinocchio's parser does by default); the coupling is not enforced (mount \
                     the URDF with `mimic = \"coupled\"` to enforce it)",
                    joint.at, joint.name, m.joint
                ));
            }
            mimics.push(Mimic {
                joint: joint.name.clone(),
                leader: m.joint.clone(),
                multiplier: m.multiplier,
                offset: m.offset,
                coupled: couple_mimics,
            });
        }
    }
    let frames = order
        .iter()
        .filter(|&&l| !inside[l])
        .map(|&l| {
            let (body, pose) = carrier[l];
            let lump = &lumps[body];
            let in_body = Translation3::from(-lump.com()) * pose;
            (
                links[l].name.clone(),
                links[lump.link].name.clone(),
                in_body,
            )
        })
        .collect();
    Ok(Parts {
        bodies,
        joints,
        frames,
        limits: limits_out,
        mimics,
        warnings,
        root_com: lumps[0].com(),
    })
}

impl Lump {
    fn new(link: usize, joint: Option<usize>) -> Self {
        Self {
            link,
            joint,
            mass: 0.0,
            first_moment: Vector3::zeros(),
            inertia_origin: Matrix3::zeros(),
        }
    }

    /// Adds a mass `mass` with inertia `inertia` about its CoM in the axes of `com_frame`, the
    /// CoM frame's pose in the carrying link's frame.
    fn add(&mut self, com_frame: &Isometry3<f64>, mass: f64, inertia: &Matrix3<f64>) {
        let r = com_frame.rotation.to_rotation_matrix();
        let c = com_frame.translation.vector;
        self.mass += mass;
        self.first_moment += mass * c;
        self.inertia_origin += r.matrix() * inertia * r.matrix().transpose()
            + mass * (c.norm_squared() * Matrix3::identity() - c * c.transpose());
    }
}

/// The error for body `b`, which has no mass: the root, a link moved by a joint and carrying
/// others, or a leaf.
fn massless(robot: &Robot, lumps: &[Lump], b: usize) -> ModelFileError {
    let link = &robot.links[lumps[b].link];
    let Some(j) = lumps[b].joint else {
        return error(
            &link.at,
            format!(
                "the root link `{}` (the free-flying base), with the links fixed to it, has no \
                 mass: give it an <inertial>",
                link.name
            ),
        );
    };
    let joint = &robot.joints[j];
    let carries = lumps
        .iter()
        .any(|l| l.joint.is_some_and(|k| robot.joints[k].parent == link.name));
    if carries {
        error(
            &link.at,
            format!(
                "link `{}` is moved by the {} joint `{}` but has no mass, nor have the links \
                 fixed to it: smm needs a positive mass on every moving body (give it an \
                 <inertial>, or make `{}` fixed)",
                link.name,
                joint.kind.name(),
                joint.name,
                joint.name
            ),
        )
    } else {
        error(
            &link.at,
            format!(
                "zero-mass leaf: link `{}` ends a branch at the {} joint `{}` with no mass (nor \
                 have the links fixed to it), so that joint's acceleration is undefined: give \
                 it an <inertial>, make `{}` fixed, or remove it",
                link.name,
                joint.kind.name(),
                joint.name,
                joint.name
            ),
        )
    }
}

/// [`ModelBuilder::build`]'s error, located at the link or joint it names.
fn located(robot: &Robot, error: ModelError) -> ModelFileError {
    let link_at = |name: &str| {
        robot.links.iter().find(|l| l.name == name).map(|l| {
            l.inertial
                .as_ref()
                .map_or(l.at.clone(), |i| i.inertia_at.clone())
        })
    };
    let joint_at = |name: &str| {
        robot
            .joints
            .iter()
            .find(|j| j.name == name)
            .map(|j| j.at.clone())
    };
    let at = match (error.body(), &error) {
        (Some(body), _) => link_at(body),
        (
            None,
            ModelError::NonUnitQuaternion { joint, .. }
            | ModelError::NonFiniteJoint { joint, .. }
            | ModelError::OffsetTooLong { joint, .. }
            | ModelError::UnknownBody { joint, .. },
        ) => joint_at(joint),
        _ => None,
    };
    let at = at.unwrap_or_else(|| {
        robot.links.first().map_or_else(
            || Location {
                origin: String::new(),
                line: 1,
                column: 1,
            },
            |l| l.at.clone(),
        )
    });
    ModelFileError::Model { at, error }
}
