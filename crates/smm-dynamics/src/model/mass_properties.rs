//! [`Model::with_mass_properties`]: the same robot with other masses, inertias and centres of
//! mass — the plant of a controller whose model has the nominal ones (the thesis's
//! "uncertainties in the physical properties").

use dq::DualQuaternion;
use nalgebra::{Matrix3, Vector3};

use super::{Model, check_body};
use crate::dynamics::JointConstants;
use crate::error::ModelError;
use crate::tree::h_block;
use crate::{Body, MAX_LENGTH};

/// A body's mass properties, as [`Model::with_mass_properties`] takes them.
#[derive(Clone, Debug, PartialEq)]
pub struct MassProperties {
    /// The mass `m_{o_i}` \[kg\].
    pub mass: f64,
    /// The inertia `Ī_{o_i}` about the (new) centre of mass, in body axes [kg m²].
    pub inertia: Matrix3<f64>,
    /// `c_i`: the new centre of mass from the body frame's origin, in body axes \[m\] (zero:
    /// where it is).
    pub com_offset: Vector3<f64>,
}

impl MassProperties {
    /// Body `body`'s properties in `model`, its centre of mass where it is.
    pub fn of(model: &Model, body: usize) -> Self {
        let b = &model.bodies()[body];
        Self {
            mass: b.mass,
            inertia: b.inertia,
            com_offset: Vector3::zeros(),
        }
    }
}

impl Model {
    /// This model with body `i`'s mass and inertia replaced by `properties[i]`'s and its
    /// frame o_i moved by `c_i = properties[i].com_offset` (its axes kept) to the new centre of
    /// mass: the joint offsets that refer to o_i move with it, so the geometry — every joint
    /// frame's pose for every Γ — is unchanged. The parent joint's child pose becomes
    /// `q_{o'_i/j} = q_{o_i/j} (1 + ε ½ c_i)` and each child joint's
    /// `q_{k/o'_i} = (1 − ε ½ c_i) q_{k/o_i}` (2.25); a zero `c_i` leaves them as they are,
    /// bit for bit. Refuses `properties` of another length than the bodies, and what
    /// [`crate::ModelBuilder::build`] refuses of a body (the mass and inertia bounds, an
    /// inertia not symmetric positive definite or breaking the triangle inequality), or a
    /// `c_i` not finite or longer than [`MAX_LENGTH`].
    pub fn with_mass_properties(&self, properties: &[MassProperties]) -> Result<Self, ModelError> {
        if properties.len() != self.n_bodies() {
            return Err(ModelError::BodyCount {
                got: properties.len(),
                expected: self.n_bodies(),
            });
        }
        let mut model = self.clone();
        for (i, p) in properties.iter().enumerate() {
            let body = Body {
                name: self.bodies[i].name.clone(),
                mass: p.mass,
                inertia: p.inertia,
            };
            check_body(&body)?;
            let c = p.com_offset;
            if !c.iter().all(|x| x.is_finite()) {
                return Err(ModelError::NonFiniteBody {
                    body: body.name,
                    what: "centre-of-mass offset",
                });
            }
            if c.norm() > MAX_LENGTH {
                return Err(ModelError::ComOffsetTooLong {
                    body: body.name,
                    length: c.norm(),
                    max: MAX_LENGTH,
                });
            }
            model.bodies[i] = body;
            if c == Vector3::zeros() {
                continue;
            }
            let to_new =
                DualQuaternion::from_rotation_translation_local(dq::Quaternion::IDENTITY, c);
            if let Some(j) = self.parent_joint(i) {
                model.joints[j].pose_child_joint = self.joints[j].pose_child_joint * to_new;
            }
            for &k in self.child_joints(i) {
                model.joints[k].pose_joint_parent =
                    to_new.conj() * self.joints[k].pose_joint_parent;
            }
        }
        model.base_inertia = h_block(model.bodies[0].mass, &model.bodies[0].inertia);
        model.constants = (0..model.joints.len())
            .map(|j| JointConstants::of(&model.joints, &model.bodies, j))
            .collect();
        Ok(model)
    }
}
