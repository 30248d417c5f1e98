//! [`ModelFile::with_mass_properties`]: a model file's robot with other masses, inertias and
//! centres of mass, its named frames and visuals kept where they are on the bodies.

use dq::{DualQuaternion, Quaternion};
use smm_dynamics::{MassProperties, ModelError};

use super::ModelFile;

impl ModelFile {
    /// This file's robot with the mass properties `properties` (one per body):
    /// [`smm_dynamics::Model::with_mass_properties`], and every named frame and visual on a
    /// body whose frame moves by `c_i` re-posed in the moved frame,
    /// `q_{f/o'_i} = (1 − ε ½ c_i) q_{f/o_i}` (2.25), so that none of them moves. Refuses what
    /// that function refuses.
    pub fn with_mass_properties(
        &self,
        properties: &[MassProperties],
    ) -> Result<ModelFile, ModelError> {
        let mut file = self.clone();
        file.model = self.model.with_mass_properties(properties)?;
        let from_moved = |body: usize| {
            let c = properties[body].com_offset;
            DualQuaternion::from_rotation_translation_local(Quaternion::IDENTITY, -c)
        };
        let moved = |body: usize| properties[body].com_offset != nalgebra::Vector3::zeros();
        for f in file.frames.iter_mut().filter(|f| moved(f.body)) {
            f.pose = from_moved(f.body) * f.pose;
        }
        for v in file.visuals.iter_mut().filter(|v| moved(v.body)) {
            v.pose = from_moved(v.body) * v.pose;
        }
        Ok(file)
    }
}
