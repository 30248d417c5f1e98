//! [`scan`]: the records of an MCAP file read as far as they go, for a log cut short (SIGKILL,
//! a full disk, a truncated copy) as for a finished one.
//!
//! The file is walked record by record from its start. A record whose length runs past the end
//! of the file ends the walk: the chunk the writer had open when it was stopped (its length
//! still the placeholder 2⁶⁴ − 1) or any record cut mid-way. A chunk is kept whole or not at
//! all: its records count only if it decompresses and its CRC matches. So what is recovered is
//! every record before the cut, in file order.

use std::collections::BTreeMap;

use mcap::read::{ChunkReader, parse_record};
use mcap::records::{Channel, MessageHeader, Record, op};

/// Where and why a file stops being readable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Cut {
    /// Bytes read before it (the offset of the first record not recovered).
    pub offset: u64,
    /// Bytes from there to the end of the file, not recovered.
    pub unreadable: u64,
    /// What is there (`an unfinished chunk`, `a record cut after 12 of its 93 bytes`, …).
    pub reason: String,
}

impl std::fmt::Display for Cut {
    /// `cut at byte N: <reason>; M bytes unreadable`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "cut at byte {}: {}; {} bytes unreadable",
            self.offset, self.reason, self.unreadable
        )
    }
}

/// A schema record.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct SchemaRecord {
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

/// The records recovered from a file, in file order.
#[derive(Debug, Default)]
pub(crate) struct Records {
    /// Schemas by id.
    pub schemas: BTreeMap<u16, SchemaRecord>,
    /// Channels by id.
    pub channels: BTreeMap<u16, Channel>,
    /// Metadata records, in file order.
    pub metadata: Vec<mcap::records::Metadata>,
    /// Messages in file order.
    pub messages: Vec<(MessageHeader, Vec<u8>)>,
    /// `None` when the data section ended with its data end record and the summary section
    /// and footer that follow are whole.
    pub cut: Option<Cut>,
}

/// Why nothing at all can be recovered from a file.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Unreadable {
    /// The file is shorter than the MCAP magic.
    #[error("the file holds {0} bytes, not even the MCAP magic: nothing to recover")]
    Empty(usize),
    /// The file does not start with the MCAP magic.
    #[error("not an MCAP file (it does not start with the MCAP magic)")]
    NotMcap,
}

/// Every record of `bytes` up to where the file stops being readable (see the module).
/// Errors only when not even the magic is there.
pub(crate) fn scan(bytes: &[u8]) -> Result<Records, Unreadable> {
    let magic = mcap::MAGIC;
    if bytes.len() < magic.len() {
        return if magic.starts_with(bytes) {
            Err(Unreadable::Empty(bytes.len()))
        } else {
            Err(Unreadable::NotMcap)
        };
    }
    if !bytes.starts_with(magic) {
        return Err(Unreadable::NotMcap);
    }
    let mut out = Records::default();
    let mut at = magic.len();
    let cut = |at: usize, reason: String| Cut {
        offset: at as u64,
        unreadable: (bytes.len() - at) as u64,
        reason,
    };
    loop {
        let rest = &bytes[at..];
        if rest.len() < 9 {
            let reason = if rest.is_empty() {
                "the file ends after a complete record (no data end record, summary or footer)"
                    .to_string()
            } else {
                format!("a record header cut after {} of its 9 bytes", rest.len())
            };
            out.cut = Some(cut(at, reason));
            return Ok(out);
        }
        let opcode = rest[0];
        let length = u64::from_le_bytes(rest[1..9].try_into().expect("8 bytes"));
        let body_len = (rest.len() - 9) as u64;
        if length > body_len {
            let reason = if opcode == op::CHUNK && length == u64::MAX {
                "an unfinished chunk (the writer stopped before closing it)".to_string()
            } else {
                format!(
                    "a record (opcode {opcode:#04x}) cut after {body_len} of its {length} bytes"
                )
            };
            out.cut = Some(cut(at, reason));
            return Ok(out);
        }
        let body = &rest[9..9 + length as usize];
        let record = match parse_record(opcode, body) {
            Ok(r) => r,
            Err(e) => {
                out.cut = Some(cut(at, format!("an unreadable record: {e}")));
                return Ok(out);
            }
        };
        match record {
            Record::Chunk { header, data } => {
                let records: Result<Vec<Record>, _> =
                    ChunkReader::new(header, &data).and_then(Iterator::collect);
                match records {
                    Ok(records) => records.into_iter().for_each(|r| out.keep(r)),
                    Err(e) => {
                        out.cut = Some(cut(at, format!("an unreadable chunk: {e}")));
                        return Ok(out);
                    }
                }
            }
            Record::DataEnd(_) => {
                let end = at + 9 + length as usize;
                if let Err(e) = mcap::read::Summary::read(bytes) {
                    let reason = format!("an unreadable summary section or footer: {e}");
                    out.cut = Some(cut(end, reason));
                }
                return Ok(out);
            }
            other => out.keep(other),
        }
        at += 9 + length as usize;
    }
}

impl Records {
    /// Keeps a schema, channel, message or metadata record (the others index or frame them).
    fn keep(&mut self, record: Record) {
        match record {
            Record::Schema { header, data } => {
                self.schemas.insert(
                    header.id,
                    SchemaRecord {
                        name: header.name,
                        encoding: header.encoding,
                        data: data.into_owned(),
                    },
                );
            }
            Record::Channel(c) => {
                self.channels.insert(c.id, c);
            }
            Record::Message { header, data } => self.messages.push((header, data.into_owned())),
            Record::Metadata(m) => self.metadata.push(m),
            _ => {}
        }
    }
}
