//! `[log]`: the log rate and channels.

use super::*;

pub(super) fn log(t: Option<&LogToml>, src: Source<'_>) -> Result<LogSettings> {
    let rate = t
        .and_then(|t| t.rate.as_ref())
        .map_or(Ok(DEFAULT_LOG_RATE), |r| positive(r, "rate", src))?;
    // No `channels`, or an empty list, selects them all (docs/mcap.md).
    let channels = match t.and_then(|t| t.channels.as_ref()) {
        Some(list) if !list.get_ref().is_empty() => {
            let mut names: Vec<String> = Vec::new();
            for c in list.get_ref() {
                let name = c.get_ref();
                if !CHANNELS.contains(&name.as_str()) {
                    return Err(src.invalid(
                        &c.span(),
                        format!(
                            "unknown channel group `{name}`, expected one of {}",
                            quoted(CHANNELS)
                        ),
                    ));
                }
                if names.contains(name) {
                    return Err(
                        src.invalid(&c.span(), format!("channel group `{name}` is named twice"))
                    );
                }
                names.push(name.clone());
            }
            names
        }
        _ => CHANNELS.iter().map(|c| (*c).to_owned()).collect(),
    };
    Ok(LogSettings { rate, channels })
}
