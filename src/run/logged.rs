//! A run written to an MCAP log, as `smm run -o` and `pydq.simulate(out=…)` do it.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use super::{RunError, RunOutput, simulate};
use crate::log::{LogError, LogMeta, LogThread, McapLog};
use crate::sample::Sample;
use crate::scenario::Scenario;

/// [`simulate`], every sample also written to the MCAP log `out` if given, and the log
/// finished with the summary whatever the outcome (completed, interrupted, failed). `Err` only
/// if the log cannot be created; a log that fails later stops the run (its error is the run's),
/// and a failure to finish it becomes the run's error unless the run already has one. The log
/// is written on its own thread ([`LogThread`]), the samples checked on the run's.
pub fn simulate_logged(
    scenario: &Scenario,
    out: Option<&Path>,
    interrupt: &AtomicBool,
    sink: &mut dyn FnMut(&Sample) -> Result<(), String>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunOutput, LogError> {
    let mut log = match out {
        Some(path) => {
            let meta = LogMeta {
                scenario_name: &scenario.name,
                scenario_origin: &scenario.origin,
                scenario_text: &scenario.source,
                model: &scenario.model.model,
                smm_version: crate::VERSION,
            };
            Some(LogThread::spawn(McapLog::create(
                path,
                &meta,
                &scenario.log.channels,
            )?)?)
        }
        None => None,
    };
    let mut output = simulate(
        scenario,
        interrupt,
        &mut |sample| {
            sink(sample)?;
            match log.as_mut() {
                Some(l) => l.write(sample).map_err(|e| e.to_string()),
                None => Ok(()),
            }
        },
        progress,
    );
    if let Some(l) = log
        && let Err(e) = l.finish(&output.summary)
        && output.error.is_none()
    {
        output.error = Some(RunError::Sink {
            t: output.summary.simulated_time,
            message: e.to_string(),
        });
    }
    Ok(output)
}
