//! `[[monitor]]`: configuration functions `h(Γ)` (4.34) watched, not enforced: the run's
//! summary gives each one's smallest value at the log instants (`monitor_min`), whatever the
//! controller, so that runs with and without barriers compare on the same figures.

use super::*;
use crate::named_settings::{self, Step};

/// The monitors of the file, names unique and not empty.
pub(super) fn monitors(items: &[Spanned<MonitorToml>], ctx: &Context<'_>) -> Result<Vec<Monitor>> {
    let src = ctx.src;
    let mut out: Vec<Monitor> = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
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
        let value = serde_json::to_value(t.function.get_ref())
            .map_err(|e| src.invalid(&t.function.span(), e.to_string()))?;
        let at = [
            Step::Key("monitor".into()),
            Step::Index(i),
            Step::Key("function".into()),
        ];
        let function = named_settings::function_settings(ctx.file, value).map_err(|e| {
            let path = [at.to_vec(), e.path].concat();
            src.invalid_at(&path, format!("monitor `{name}`: {}", e.message))
        })?;
        // Built once, so that what it refuses is reported here, not when the run starts.
        function
            .build(&ctx.file.model)
            .map_err(|e| src.invalid_at(&at, format!("monitor `{name}`: {e}")))?;
        out.push(Monitor { name, function });
    }
    Ok(out)
}
