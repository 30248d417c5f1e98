//! Where in the file a [`ModelError`] of [`smm_dynamics::ModelBuilder::build`] is: the span of
//! the key or table of the body or joint it names.

use core::ops::Range;

use smm_dynamics::ModelError;
use toml::Spanned;

use super::schema::{BodyToml, FileToml, JointToml};

impl BodyToml {
    /// The span of the inertia key the body was given.
    fn inertia_span(&self) -> Option<Range<usize>> {
        let given = self.inertia.as_ref().or(self.inertia_cad.as_ref());
        given.map(Spanned::span)
    }
}

impl JointToml {
    /// The span of the key that gave the builder's `what` (`q_joint_parent`, `q_child_joint`,
    /// `r_joint_parent`, `r_child_joint`), in whichever form the file wrote it.
    fn key_span(&self, what: &str) -> Option<Range<usize>> {
        let vector = |body: &Option<Spanned<[f64; 3]>>, inertial: &Option<Spanned<[f64; 3]>>| {
            body.as_ref().or(inertial.as_ref()).map(Spanned::span)
        };
        match what {
            "q_joint_parent" => Some(self.q_joint_parent.span()),
            "q_child_joint" => self.q_child_joint.as_ref().map(Spanned::span),
            "r_joint_parent" => vector(&self.r_joint_parent, &self.r_joint_parent_inertial),
            "r_child_joint" => vector(&self.r_child_joint, &self.r_child_joint_inertial),
            _ => None,
        }
    }
}

/// The span of the key or table that `error` is about; the file's start if it names nothing
/// in the file.
pub(super) fn locate(error: &ModelError, file: &FileToml) -> Range<usize> {
    let bodies = |name: &str| {
        let name = name.to_owned();
        file.body
            .iter()
            .filter(move |b| *b.get_ref().name.get_ref() == name)
    };
    let joints = |name: &str| {
        let name = name.to_owned();
        file.joint
            .iter()
            .filter(move |j| *j.get_ref().name.get_ref() == name)
    };
    let body = |name: &str| bodies(name).next().map(Spanned::get_ref);
    let joint = |name: &str| joints(name).next().map(Spanned::get_ref);
    let child_of = |body: &str| {
        let joints = file.joint.iter().map(Spanned::get_ref);
        let mut children = joints.filter(|j| j.child.get_ref() == body);
        children.next().map(|j| j.child.span())
    };
    let span = match error {
        ModelError::NoBodies
        | ModelError::ComOffsetTooLong { .. }
        | ModelError::BodyCount { .. } => None,
        ModelError::DuplicateBody(name) => bodies(name).nth(1).map(|b| b.get_ref().name.span()),
        ModelError::DuplicateJoint(name) => joints(name).nth(1).map(|j| j.get_ref().name.span()),
        ModelError::NonPositiveMass { body: name, .. }
        | ModelError::MassTooLarge { body: name, .. } => body(name).map(|b| b.mass.span()),
        ModelError::InertiaNotSymmetric { body: name, .. }
        | ModelError::InertiaNotPositiveDefinite { body: name }
        | ModelError::InertiaNotPhysical { body: name, .. }
        | ModelError::InertiaTooLarge { body: name, .. } => {
            body(name).and_then(BodyToml::inertia_span)
        }
        ModelError::NonUnitQuaternion {
            joint: name, what, ..
        } => joint(name).and_then(|j| j.key_span(what)),
        ModelError::NonFiniteBody { body: name, .. } => body(name).and_then(BodyToml::inertia_span),
        ModelError::NonFiniteJoint { joint: name, what }
        | ModelError::OffsetTooLong {
            joint: name, what, ..
        } => joint(name).and_then(|j| j.key_span(what)),
        ModelError::UnknownBody { joint: name, body } => joint(name).map(|j| {
            if j.parent.get_ref() == body {
                j.parent.span()
            } else {
                j.child.span()
            }
        }),
        ModelError::TwoParents { second, .. } => joint(second).map(|j| j.child.span()),
        ModelError::TwoRoots { second, .. } => body(second).map(|b| b.name.span()),
        ModelError::NoRoot { body } => child_of(body),
        // Only a mount's `mimic = "coupled"` makes couplings.
        ModelError::Coupling { .. } => file
            .mount
            .iter()
            .filter_map(|m| m.get_ref().mimic.as_ref())
            .find(|m| m.get_ref() == "coupled")
            .map(Spanned::span),
        ModelError::Cycle { body } => {
            let joints = file.joint.iter().map(Spanned::get_ref);
            let mut own =
                joints.filter(|j| j.parent.get_ref() == body && j.child.get_ref() == body);
            own.next()
                .map(|j| j.child.span())
                .or_else(|| child_of(body))
        }
    };
    span.unwrap_or(0..0)
}
