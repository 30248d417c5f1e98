//! `[control] model`: the controller's own model file (`docs/scenarios.md`, "Plant and
//! controller models"), read like the scenario's `model` and refused unless it has the same
//! topology: the same bodies, and the same joints, of the same types, joining the same bodies.

use super::*;

/// The model `path` names, relative to `dir`, if it has the topology of `plant`.
pub(super) fn controller_model(
    path: &Spanned<String>,
    plant: &Model,
    src: Source<'_>,
    dir: &Path,
) -> Result<ModelFile> {
    let file = load_model(path, src, dir)?;
    same_topology(&file.model, plant)
        .map_err(|why| src.invalid_about(&path.span(), "control.model", why))?;
    Ok(file)
}

/// Why `controller` does not have the topology of `plant`, if it does not.
fn same_topology(controller: &Model, plant: &Model) -> core::result::Result<(), String> {
    let names = |m: &Model| -> Vec<String> { m.bodies().iter().map(|b| b.name.clone()).collect() };
    if names(controller) != names(plant) {
        return Err(format!(
            "its bodies are {}, the scenario model's are {}: the controller's model must have the \
             same bodies, joints and coordinates",
            quoted(names(controller)),
            quoted(names(plant)),
        ));
    }
    let describe = |m: &Model, j: &smm_dynamics::Joint| {
        let body = |b: usize| m.bodies()[b].name.clone();
        format!(
            "`{}` ({:?}, `{}` to `{}`)",
            j.name,
            j.kind,
            body(j.parent),
            body(j.child)
        )
    };
    let joints = |m: &Model| -> Vec<String> { m.joints().iter().map(|j| describe(m, j)).collect() };
    let (c, p) = (joints(controller), joints(plant));
    if let Some((a, b)) = c.iter().zip(&p).find(|(a, b)| a != b) {
        return Err(format!(
            "it has the joint {a} where the scenario model has {b}: the controller's model must \
             have the same joints, of the same types, joining the same bodies"
        ));
    }
    if c.len() != p.len() {
        return Err(format!(
            "it has {} joints, the scenario model {}",
            c.len(),
            p.len()
        ));
    }
    Ok(())
}
