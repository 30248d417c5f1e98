//! [`recover`]: a log cut short rewritten into a finished, indexed MCAP file (`smm recover`),
//! as the official `mcap recover` does.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use mcap::records::MessageHeader;

use super::reader::{contents, read_records};
use super::recompute::{SUMMARY_INPUTS, recompute_summary};
use super::scan::{Cut, Records};
use super::writer::{write_error, write_options};
use super::{LogError, SUMMARY_SCHEMA, SUMMARY_TOPIC, check_output, partial_path, place, schemas};
use crate::summary::Summary;

/// What [`recover`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Recovered {
    /// Where the input stopped being readable (`None`: it was a finished file).
    pub cut: Option<Cut>,
    /// Messages copied (the summary not counted).
    pub messages: u64,
    /// The `/summary` of the new file.
    pub summary: Summary,
    /// Whether that summary was recomputed from the messages (the input had none).
    pub recomputed: bool,
}

impl Recovered {
    /// What `smm recover` prints: what `input` held, what `output` now holds, its summary.
    pub fn report(&self, input: &Path, output: &Path) -> String {
        let state = match &self.cut {
            Some(cut) => format!("incomplete log: {cut}"),
            None => "a finished log".to_string(),
        };
        let summary = if self.recomputed {
            "a /summary recomputed from them"
        } else {
            "its /summary"
        };
        format!(
            "{}: {state}\nwrote {}: {} messages and {summary}\n{}",
            input.display(),
            output.display(),
            self.messages,
            self.summary.table()
        )
    }
}

/// Reads `input` as far as it goes ([`super::read_log`]) and writes `output`: the same
/// schemas and channels (ids kept), metadata and messages in the same order (log times and
/// sequence numbers kept), in chunks as `smm run` writes them, with a summary section and
/// footer. Without a `/summary` in `input`, one is recomputed ([`recompute_summary`], outcome
/// `recovered from an incomplete log (…)`, or `… from a log without /summary` for a finished
/// file) and written at the last message's log time.
/// `output` is refused when it is `input`, or exists and `replace` is false (`--force`); it is
/// written to a partial file renamed at the end, removed on an error.
pub fn recover(input: &Path, output: &Path, replace: bool) -> Result<Recovered, LogError> {
    check_output(
        output,
        &[("the log being recovered", input)],
        replace,
        "pass --force to replace it",
    )?;
    let (bytes, records) = read_records(input)?;
    let read = contents(&bytes, &records, Some(&SUMMARY_INPUTS))?;
    let outcome = if read.complete() {
        "recovered from a log without /summary"
    } else {
        "recovered from an incomplete log"
    };
    let (summary, recomputed) = match &read.summary {
        Some(s) => (s.clone(), false),
        None => (recompute_summary(&read, outcome), true),
    };
    let partial = partial_path(output);
    let written = write(&partial, &records, recomputed.then_some(&summary));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&partial);
        return Err(e);
    }
    place(&partial, output, true, "")?;
    Ok(Recovered {
        cut: records.cut,
        messages: records.messages.len() as u64,
        summary,
        recomputed,
    })
}

/// Writes `records` to a new file at `path`, and `summary` on `/summary` if given.
fn write(path: &Path, records: &Records, summary: Option<&Summary>) -> Result<(), LogError> {
    let io = |source| LogError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mcap = write_error(path);
    let file = File::create(path).map_err(io)?;
    let mut writer = write_options()
        .create(BufWriter::with_capacity(1 << 16, file))
        .map_err(&mcap)?;
    for (id, s) in &records.schemas {
        writer
            .add_schema_with_id(*id, &s.name, &s.encoding, &s.data)
            .map_err(&mcap)?;
    }
    for (id, c) in &records.channels {
        writer
            .add_channel_with_id(*id, c.schema_id, &c.topic, &c.message_encoding, &c.metadata)
            .map_err(&mcap)?;
    }
    for m in &records.metadata {
        writer.write_metadata(m).map_err(&mcap)?;
    }
    let mut last = 0;
    for (header, data) in &records.messages {
        writer.write_to_known_channel(header, data).map_err(&mcap)?;
        last = last.max(header.log_time);
    }
    if let Some(summary) = summary {
        let existing = records
            .channels
            .values()
            .find(|c| c.topic == SUMMARY_TOPIC)
            .map(|c| c.id);
        let id = match existing {
            Some(id) => id,
            None => {
                let schema = serde_json::to_vec(&schemas::summary())?;
                let schema_id = writer
                    .add_schema(SUMMARY_SCHEMA, "jsonschema", &schema)
                    .map_err(&mcap)?;
                writer
                    .add_channel(schema_id, SUMMARY_TOPIC, "json", &BTreeMap::new())
                    .map_err(&mcap)?
            }
        };
        let t = summary.simulated_time;
        let ns = if t.is_finite() && t >= 0.0 {
            ((t * 1e9).round() as u64).max(last)
        } else {
            last
        };
        let header = MessageHeader {
            channel_id: id,
            sequence: 0,
            log_time: ns,
            publish_time: ns,
        };
        let data = serde_json::to_vec(&summary.with_non_finite_listed())?;
        writer
            .write_to_known_channel(&header, &data)
            .map_err(&mcap)?;
    }
    writer.finish().map_err(&mcap)?;
    writer.into_inner().flush().map_err(io)
}
