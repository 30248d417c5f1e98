//! `[[monitor]]`: configuration functions `h(Γ)` (4.34) watched, not enforced: the run's
//! summary gives each one's smallest value at the log instants (`monitor_min`), whatever the
//! controller, so that runs with and without barriers compare on the same figures.

use super::*;

/// The monitors of the file, names unique and not empty.
pub(super) fn monitors(
    items: &[Spanned<MonitorToml>],
    tracked: Option<(usize, usize)>,
    ctx: &Context<'_>,
) -> Result<Vec<Monitor>> {
    let src = ctx.src;
    let mut out: Vec<Monitor> = Vec::with_capacity(items.len());
    for item in items {
        let t = item.get_ref();
        let name = t.name.get_ref().trim().to_owned();
        if name.is_empty() {
            return Err(src.invalid(&t.name.span(), "a monitor's `name` must not be empty"));
        }
        if out.iter().any(|m| m.name == name) {
            return Err(src.invalid(
                &t.name.span(),
                format!("monitor `{name}` is named twice: names must be unique"),
            ));
        }
        let function = configuration_function(
            &FunctionKeys {
                function: &t.function,
                index: &t.index,
                min: &t.min,
                max: &t.max,
                bodies: &t.bodies,
            },
            &format!("monitor `{name}`"),
            tracked,
            ctx,
        )?;
        out.push(Monitor { name, function });
    }
    Ok(out)
}
