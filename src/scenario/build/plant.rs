//! `[plant]`: the simulated plant's mass properties, the scenario model's changed by the
//! `[[plant.perturbation]]` items in file order (`docs/scenarios.md`, "Plant").

use super::*;

/// The plant `plant` makes of `model`; none without perturbation items. A body left
/// unphysical is refused at the last item that changed it.
pub(super) fn plant(
    plant: Option<&PlantToml>,
    model: &ModelFile,
    src: Source<'_>,
) -> Result<Option<Plant>> {
    let items = plant.map_or(&[][..], |p| &p.perturbation[..]);
    if items.is_empty() {
        return Ok(None);
    }
    let m = &model.model;
    let mut properties: Vec<MassProperties> = (0..m.n_bodies())
        .map(|b| MassProperties::of(m, b))
        .collect();
    let mut changed_by: Vec<Option<usize>> = vec![None; m.n_bodies()];
    for (k, item) in items.iter().enumerate() {
        let t = item.get_ref();
        let mass_scale = t
            .mass_scale
            .as_ref()
            .map(|v| positive(v, "mass_scale", src))
            .transpose()?;
        let mass_add = t
            .mass_add
            .as_ref()
            .map(|v| finite(v, "mass_add", src))
            .transpose()?;
        let inertia_scale = t
            .inertia_scale
            .as_ref()
            .map(|v| positive(v, "inertia_scale", src))
            .transpose()?;
        let inertia_add = t
            .inertia_add
            .as_ref()
            .map(|v| matrix3(v, "inertia_add", src))
            .transpose()?;
        let com_offset = t
            .com_offset
            .as_ref()
            .map(|v| vector3(v, "com_offset", src).map(to_vector))
            .transpose()?;
        for b in selected(&t.body, m, src)? {
            let p = &mut properties[b];
            if let Some(s) = mass_scale {
                p.mass *= s;
            }
            if let Some(a) = mass_add {
                p.mass += a;
            }
            if let Some(s) = inertia_scale {
                p.inertia *= s;
            }
            if let Some(a) = inertia_add {
                p.inertia += a;
            }
            if let Some(c) = com_offset {
                p.com_offset += c;
            }
            changed_by[b] = Some(k);
        }
    }
    let perturbed = model.with_mass_properties(&properties).map_err(|e| {
        let k = e
            .body()
            .and_then(|name| m.body_index(name))
            .and_then(|b| changed_by[b])
            .unwrap_or(0);
        let label = items[k].get_ref().name.as_ref();
        let label = label.map_or_else(String::new, |n| format!(" `{}`", n.get_ref()));
        src.invalid(
            &items[k].span(),
            format!("`plant.perturbation`{label}: the perturbed {e}"),
        )
    })?;
    Ok(Some(Plant {
        model: perturbed,
        com_offset: properties.iter().map(|p| p.com_offset).collect(),
    }))
}

/// The bodies `body` selects: one by index or name, or all (`"*"`).
fn selected(body: &Spanned<BodySelector>, model: &Model, src: Source<'_>) -> Result<Vec<usize>> {
    let n = model.n_bodies();
    match body.get_ref() {
        BodySelector::All => Ok((0..n).collect()),
        BodySelector::Index(i) => usize::try_from(*i)
            .ok()
            .filter(|&i| i < n)
            .map(|i| vec![i])
            .ok_or_else(|| {
                src.invalid(
                    &body.span(),
                    format!(
                        "`body`: index {i} is out of range: the model has {n} bodies (0 to {})",
                        n - 1
                    ),
                )
            }),
        BodySelector::Name(name) => model.body_index(name).map(|i| vec![i]).ok_or_else(|| {
            src.invalid(
                &body.span(),
                format!(
                    "`body`: {} (or \"*\", all)",
                    not_in_model(("body", "bodies"), name, body_names(model))
                ),
            )
        }),
    }
}

/// A 3×3 matrix, row by row, of finite numbers.
fn matrix3(v: &Spanned<[[f64; 3]; 3]>, key: &str, src: Source<'_>) -> Result<Matrix3<f64>> {
    let rows = v.get_ref();
    if rows.iter().flatten().all(|x| x.is_finite()) {
        Ok(Matrix3::from_fn(|r, c| rows[r][c]))
    } else {
        Err(src.invalid(&v.span(), format!("`{key}` must hold finite numbers")))
    }
}
