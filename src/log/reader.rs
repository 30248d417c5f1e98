//! [`read_log`]: a run log read back with the `mcap` crate's reader.

use std::collections::BTreeMap;
use std::path::Path;

use mcap::read::{LinearReader, MessageStream, Options};
use mcap::records::Record;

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
    /// Earliest and latest message log time [ns].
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
}

impl LogContents {
    /// The channel on `topic`.
    pub fn channel(&self, topic: &str) -> Option<&ChannelInfo> {
        self.channels.iter().find(|c| c.topic == topic)
    }

    /// The messages on `topic` (empty when none).
    pub fn topic(&self, topic: &str) -> &[(u64, serde_json::Value)] {
        self.messages.get(topic).map_or(&[], Vec::as_slice)
    }
}

/// Reads the whole log at `path`, chunk CRCs checked. A file without a summary section or end
/// magic (a process killed mid-run) is read as far as it goes.
pub fn read_log(path: &Path) -> Result<LogContents, LogError> {
    read(path, None)
}

/// [`read_log`], keeping the messages of `topics` only (channels, statistics, metadata and the
/// summary are read all the same): `smm summary` reads `&[]`.
pub fn read_log_topics(path: &Path, topics: &[&str]) -> Result<LogContents, LogError> {
    read(path, Some(topics))
}

fn read(path: &Path, topics: Option<&[&str]>) -> Result<LogContents, LogError> {
    let bytes = std::fs::read(path).map_err(|source| LogError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut out = LogContents::default();

    // Top-level records: metadata (chunks are skipped whole).
    for record in LinearReader::new_with_options(&bytes, Options::IgnoreEndMagic.into())? {
        if let Record::Metadata(m) = record? {
            out.metadata.insert(m.name, m.metadata);
        }
    }

    let section = mcap::read::Summary::read(&bytes)?;
    let mut channels: BTreeMap<u16, ChannelInfo> = BTreeMap::new();
    let info = |c: &mcap::Channel| ChannelInfo {
        topic: c.topic.clone(),
        schema_name: c
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default(),
        schema_encoding: c
            .schema
            .as_ref()
            .map(|s| s.encoding.clone())
            .unwrap_or_default(),
        schema: c
            .schema
            .as_ref()
            .and_then(|s| serde_json::from_slice(&s.data).ok())
            .unwrap_or_default(),
        message_encoding: c.message_encoding.clone(),
        message_count: 0,
    };
    if let Some(section) = &section {
        for (id, c) in &section.channels {
            channels.insert(*id, info(c));
        }
    }

    let options = Options::IgnoreEndMagic | Options::ValidateChunkCrcs;
    for message in MessageStream::new_with_options(&bytes, options)? {
        let message = message?;
        let channel = channels
            .entry(message.channel.id)
            .or_insert_with(|| info(&message.channel));
        channel.message_count += 1;
        let topic = &message.channel.topic;
        let wanted = topic == SUMMARY_TOPIC || topics.is_none_or(|t| t.contains(&topic.as_str()));
        if !wanted {
            continue;
        }
        let parse_error = |source| LogError::Message {
            topic: topic.clone(),
            log_time: message.log_time,
            source,
        };
        let value: serde_json::Value =
            serde_json::from_slice(&message.data).map_err(parse_error)?;
        if topic == SUMMARY_TOPIC {
            out.summary = Some(serde_json::from_value(value.clone()).map_err(parse_error)?);
            if topics.is_some_and(|t| !t.contains(&SUMMARY_TOPIC)) {
                continue;
            }
        }
        out.messages
            .entry(topic.clone())
            .or_default()
            .push((message.log_time, value));
    }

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
