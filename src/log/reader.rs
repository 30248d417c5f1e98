//! [`read_log`]: a run log read back, as far as it goes when it was cut short ([`scan`]).

use std::collections::BTreeMap;
use std::path::Path;

use super::recompute::{SUMMARY_INPUTS, recompute_summary};
use super::scan::{Cut, Records, scan};
use super::{LogError, SUMMARY_TOPIC};
use crate::summary::Summary;

/// One channel of a log.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelInfo {
    /// The topic (`/joints`, `/tf`, …).
    pub topic: String,
    /// The schema's name (`smm.Joints`, `foxglove.FrameTransforms`, …); empty without a schema.
    pub schema_name: String,
    /// The schema's encoding (`jsonschema`).
    pub schema_encoding: String,
    /// The schema itself, parsed (`Null` when it is not JSON or absent).
    pub schema: serde_json::Value,
    /// The messages' encoding (`json`).
    pub message_encoding: String,
    /// Messages read on the channel.
    pub message_count: u64,
}

/// The MCAP summary section's statistics record.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Statistics {
    /// Messages in the file.
    pub message_count: u64,
    /// Chunks in the file.
    pub chunk_count: u32,
    /// Metadata records in the file.
    pub metadata_count: u32,
    /// Earliest and latest message log time \[ns\].
    pub message_start_time: u64,
    /// See `message_start_time`.
    pub message_end_time: u64,
    /// Messages per topic.
    pub message_counts: BTreeMap<String, u64>,
}

/// Everything in a run log.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogContents {
    /// Metadata records by name (`scenario` {name, origin, text}, `smm` {version}).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The `/summary` message, when the run finished the log with one.
    pub summary: Option<Summary>,
    /// Every channel, in channel-id order (the order the log registered them).
    pub channels: Vec<ChannelInfo>,
    /// The messages read by topic, `(log time [ns], JSON)` in file order.
    pub messages: BTreeMap<String, Vec<(u64, serde_json::Value)>>,
    /// The MCAP summary section's statistics; `None` when the file has no summary section.
    pub statistics: Option<Statistics>,
    /// Where the file stops being readable: `None` for a finished file (data end record,
    /// summary section and footer whole), else the log was cut short (a process killed, a
    /// full disk) and everything above is what was recovered before the cut.
    pub cut: Option<Cut>,
}

impl LogContents {
    /// Whether the file is a finished MCAP file ([`Self::cut`] is `None`).
    pub fn complete(&self) -> bool {
        self.cut.is_none()
    }

    /// The log's `/summary`, with `false`; or, when it has none (cut short, or dropped
    /// unfinished), one recomputed from the messages read ([`recompute_summary`], which needs
    /// those of [`SUMMARY_INPUTS`]), with `true`: outcome `incomplete log (…)`, or `log without
    /// /summary (…)` for a finished file.
    pub fn summary_or_recomputed(&self) -> (Summary, bool) {
        match &self.summary {
            Some(s) => (s.clone(), false),
            None if self.complete() => (recompute_summary(self, "log without /summary"), true),
            None => (recompute_summary(self, "incomplete log"), true),
        }
    }

    /// The channel on `topic`.
    pub fn channel(&self, topic: &str) -> Option<&ChannelInfo> {
        self.channels.iter().find(|c| c.topic == topic)
    }

    /// The messages on `topic` (empty when none).
    pub fn topic(&self, topic: &str) -> &[(u64, serde_json::Value)] {
        self.messages.get(topic).map_or(&[], Vec::as_slice)
    }
}

/// Reads the whole log at `path`, chunk CRCs checked. A log cut short (SIGKILL, a full disk,
/// a truncated copy) is read as far as it goes: every message of every whole chunk before the
/// cut, [`LogContents::cut`] saying where. Errors: the file cannot be read, holds no MCAP
/// record at all ([`LogError::Unreadable`]), or a recovered message is not JSON.
pub fn read_log(path: &Path) -> Result<LogContents, LogError> {
    read(path, None)
}

/// [`read_log`], keeping the messages of `topics` only (channels, statistics, metadata and the
/// summary are read all the same): `smm summary` reads `&[]`.
pub fn read_log_topics(path: &Path, topics: &[&str]) -> Result<LogContents, LogError> {
    read(path, Some(topics))
}

/// The bytes of the file at `path`.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, LogError> {
    std::fs::read(path).map_err(|source| LogError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The records of the file at `path` ([`scan`]), refused when nothing is recoverable.
pub(crate) fn read_records(path: &Path) -> Result<(Vec<u8>, Records), LogError> {
    let bytes = read_bytes(path)?;
    let records = scan(&bytes).map_err(|source| LogError::Unreadable {
        path: path.to_path_buf(),
        source,
    })?;
    Ok((bytes, records))
}

fn read(path: &Path, topics: Option<&[&str]>) -> Result<LogContents, LogError> {
    let (bytes, records) = read_records(path)?;
    contents(&bytes, &records, topics)
}

/// What `smm summary` shows of the log at `path`: its contents ([`read_log_topics`] of no
/// topic, unless the summary has to be recomputed) and [`LogContents::summary_or_recomputed`].
pub fn read_summary(path: &Path) -> Result<(LogContents, Summary, bool), LogError> {
    let (bytes, records) = read_records(path)?;
    let stored = records
        .channels
        .values()
        .filter(|c| c.topic == SUMMARY_TOPIC)
        .any(|c| records.messages.iter().any(|(h, _)| h.channel_id == c.id));
    let topics: &[&str] = if stored { &[] } else { &SUMMARY_INPUTS };
    let read = contents(&bytes, &records, Some(topics))?;
    let (summary, recomputed) = read.summary_or_recomputed();
    Ok((read, summary, recomputed))
}

/// The contents of `records`, read from `bytes`, the messages of `topics` only if given
/// (`/summary` always parsed).
pub(crate) fn contents(
    bytes: &[u8],
    records: &Records,
    topics: Option<&[&str]>,
) -> Result<LogContents, LogError> {
    let mut out = LogContents {
        cut: records.cut.clone(),
        ..LogContents::default()
    };
    for m in &records.metadata {
        out.metadata.insert(m.name.clone(), m.metadata.clone());
    }
    let mut channels: BTreeMap<u16, ChannelInfo> = records
        .channels
        .values()
        .map(|c| {
            let schema = records.schemas.get(&c.schema_id);
            let info = ChannelInfo {
                topic: c.topic.clone(),
                schema_name: schema.map(|s| s.name.clone()).unwrap_or_default(),
                schema_encoding: schema.map(|s| s.encoding.clone()).unwrap_or_default(),
                schema: schema
                    .and_then(|s| serde_json::from_slice(&s.data).ok())
                    .unwrap_or_default(),
                message_encoding: c.message_encoding.clone(),
                message_count: 0,
            };
            (c.id, info)
        })
        .collect();

    for (header, data) in &records.messages {
        let Some(channel) = channels.get_mut(&header.channel_id) else {
            continue;
        };
        channel.message_count += 1;
        let topic = &channel.topic;
        let wanted = topic == SUMMARY_TOPIC || topics.is_none_or(|t| t.contains(&topic.as_str()));
        if !wanted {
            continue;
        }
        let parse_error = |source| LogError::Message {
            topic: topic.clone(),
            log_time: header.log_time,
            source,
        };
        let value: serde_json::Value = serde_json::from_slice(data).map_err(parse_error)?;
        if topic == SUMMARY_TOPIC {
            out.summary = Some(serde_json::from_value(value.clone()).map_err(parse_error)?);
            if topics.is_some_and(|t| !t.contains(&SUMMARY_TOPIC)) {
                continue;
            }
        }
        out.messages
            .entry(topic.clone())
            .or_default()
            .push((header.log_time, value));
    }

    let section = if out.cut.is_none() {
        mcap::read::Summary::read(bytes)?
    } else {
        None
    };
    if let Some(stats) = section.as_ref().and_then(|s| s.stats.as_ref()) {
        let topic_of = |id: &u16| {
            channels
                .get(id)
                .map_or_else(|| format!("#{id}"), |c| c.topic.clone())
        };
        out.statistics = Some(Statistics {
            message_count: stats.message_count,
            chunk_count: stats.chunk_count,
            metadata_count: stats.metadata_count,
            message_start_time: stats.message_start_time,
            message_end_time: stats.message_end_time,
            message_counts: stats
                .channel_message_counts
                .iter()
                .map(|(id, n)| (topic_of(id), *n))
                .collect(),
        });
    }
    out.channels = channels.into_values().collect();
    Ok(out)
}
