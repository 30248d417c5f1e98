//! A run written to an MCAP log, as `smm run -o` and `pydq.simulate(out=…)` do it.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use super::{RunError, RunOutput, simulate};
use crate::log::{
    FLUSH_EVERY, LogError, LogMeta, LogThread, McapLog, check_output, partial_path, place,
};
use crate::sample::Sample;
use crate::scenario::Scenario;

/// Where a run's log goes.
#[derive(Clone, Copy, Debug)]
pub struct LogTarget<'a> {
    /// The log's path.
    pub path: &'a Path,
    /// Whether a completed run replaces an existing file there (`smm run --force`, the
    /// default output, `pydq.simulate(overwrite=True)`); if not, an existing file is refused
    /// before the run starts.
    pub replace: bool,
    /// How to say that replacing needs asking (`pass --force to replace it`).
    pub hint: &'a str,
}

/// A logged run: its output, and where its log went (`None` without a target).
#[derive(Debug)]
pub struct LoggedRun {
    /// The run.
    pub output: RunOutput,
    /// The log's final path: the target, or `<stem>.interrupted.mcap` / `<stem>.failed.mcap`
    /// next to it when the run did not complete and a file was already there
    /// ([`crate::log::place`]).
    pub log: Option<PathBuf>,
}

/// [`simulate`], every sample also written to the MCAP log `out` if given, and the log
/// finished with the summary whatever the outcome (completed, interrupted, failed). The log
/// is refused before the run when its path is an input of the run (the scenario or the model
/// file) or an existing file not to be replaced ([`check_output`]). It is written to a
/// partial file next to it ([`partial_path`]) on its own thread ([`LogThread`], chunks
/// flushed every [`FLUSH_EVERY`]), the samples checked on the run's, and renamed at the end
/// ([`place`]): a completed run replaces the file there (if allowed), an interrupted or failed
/// one never does. `Err` only if the log cannot be created; a log that fails later stops the
/// run (its error is the run's), and a failure to finish it becomes the run's error unless the
/// run already has one.
pub fn simulate_logged(
    scenario: &Scenario,
    out: Option<LogTarget>,
    interrupt: &AtomicBool,
    sink: &mut dyn FnMut(&Sample) -> Result<(), String>,
    progress: &mut dyn FnMut(f64),
) -> Result<LoggedRun, LogError> {
    let (mut log, partial) = match out {
        Some(target) => {
            let inputs = inputs(scenario);
            let named: Vec<(&str, &Path)> = inputs.iter().map(|(w, p)| (*w, p.as_path())).collect();
            check_output(target.path, &named, target.replace, target.hint)?;
            let meta = LogMeta {
                scenario_name: &scenario.name,
                scenario_origin: &scenario.origin,
                scenario_text: &scenario.source,
                model: &scenario.plant_model().model,
                visuals: &scenario.plant_model().visuals,
                smm_version: crate::VERSION,
            };
            let partial = partial_path(target.path);
            let mut log = McapLog::create(&partial, &meta, &scenario.log.channels)?;
            log.set_flush_every(Some(FLUSH_EVERY));
            (Some(LogThread::spawn(log)?), Some(partial))
        }
        None => (None, None),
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
    {
        fail(&mut output, e);
    }
    let mut placed = None;
    if let (Some(target), Some(partial)) = (out, partial) {
        let completed = output.error.is_none() && output.summary.outcome == "completed";
        let tag = if output.error.is_some() {
            "failed"
        } else {
            "interrupted"
        };
        match place(&partial, target.path, completed && target.replace, tag) {
            Ok(p) => placed = Some(p),
            Err(e) => {
                fail(&mut output, e);
                placed = Some(partial);
            }
        }
    }
    Ok(LoggedRun {
        output,
        log: placed,
    })
}

/// `e` as the run's error, unless it already has one.
fn fail(output: &mut RunOutput, e: LogError) {
    if output.error.is_none() {
        output.error = Some(RunError::Sink {
            t: output.summary.simulated_time,
            message: e.to_string(),
        });
    }
}

/// The files a run reads: the scenario file (when its origin is one) and the model file it
/// names (`model`, relative to the scenario's folder).
fn inputs(scenario: &Scenario) -> Vec<(&'static str, PathBuf)> {
    let file = Path::new(&scenario.origin);
    if !file.is_file() {
        return Vec::new();
    }
    let mut inputs = vec![("the run's scenario file", file.to_path_buf())];
    let table = scenario.source.parse::<toml::Table>().ok();
    let dir = match file.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let path = |v: Option<&toml::Value>| v.and_then(toml::Value::as_str).map(|p| dir.join(p));
    if let Some(model) = path(table.as_ref().and_then(|t| t.get("model"))) {
        inputs.push(("the run's model file", model));
    }
    let control = table.as_ref().and_then(|t| t.get("control"));
    if let Some(model) = path(control.and_then(|c| c.get("model"))) {
        inputs.push(("the run's controller model file", model));
    }
    inputs
}
