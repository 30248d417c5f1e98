//! The MCAP run log (`docs/mcap.md`): what `smm run` writes and `smm summary` reads back.
//!
//! Every message is JSON (`json` encoding) under a JSON Schema (`jsonschema` encoding, draft
//! 2020-12) stored in the file, so Foxglove and the official `mcap` readers decode it without
//! our code. The log time and the publish time of a message are the simulated time `t` in
//! nanoseconds. Channel groups ([`Channel`]) are selected by name; `/summary` is always there.
//! A log cut short (a killed process, a full disk) is read as far as it goes ([`read_log`],
//! [`LogContents::cut`], [`recompute_summary`]) and rewritten whole by [`recover`]; a log is
//! written where it destroys no earlier file ([`check_output`], [`partial_path`], [`place`]).
//!
//! ```no_run
//! # fn run(model: &smm_dynamics::Model, samples: &[smm::sample::Sample],
//! #        summary: &smm::summary::Summary) -> Result<(), smm::log::LogError> {
//! use smm::log::{LogMeta, McapLog, read_log};
//! let meta = LogMeta {
//!     scenario_name: "tracking_cbf",
//!     scenario_origin: "scenarios/tracking_cbf.toml",
//!     scenario_text: "…",
//!     model,
//!     visuals: &[], // or a model file's `visuals`
//!     smm_version: env!("CARGO_PKG_VERSION"),
//! };
//! let mut log = McapLog::create("run.mcap".as_ref(), &meta, &[])?; // [] = every channel
//! for sample in samples {
//!     log.write(sample)?;
//! }
//! log.finish(summary)?;
//! let contents = read_log("run.mcap".as_ref())?;
//! assert_eq!(contents.summary.as_ref(), Some(summary));
//! # Ok(()) }
//! ```

use std::path::PathBuf;

mod foxglove;
mod messages;
mod output;
mod reader;
mod recompute;
mod recover;
mod scan;
mod scene;
mod schemas;
mod thread;
mod writer;

pub use output::{check_output, partial_path, place};
pub use reader::{ChannelInfo, LogContents, Statistics, read_log, read_log_topics, read_summary};
pub use recompute::{SUMMARY_INPUTS, recompute_summary};
pub use recover::{Recovered, recover};
pub use scan::{Cut, Unreadable};
pub use thread::LogThread;
pub use writer::{FLUSH_EVERY, LogMeta, McapLog, SampleCheck};

/// The topic of the run summary, written once by [`McapLog::finish`].
pub const SUMMARY_TOPIC: &str = "/summary";
/// The schema name of [`SUMMARY_TOPIC`].
pub const SUMMARY_SCHEMA: &str = "smm.Summary";
/// The topic of the one `foxglove.SceneUpdate` message, at t = 0, of every log with `/tf`.
pub const SCENE_TOPIC: &str = "/scene";
/// The schema name of [`SCENE_TOPIC`].
pub const SCENE_SCHEMA: &str = "foxglove.SceneUpdate";

/// A selectable group of the log: one channel each.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Channel {
    /// `/joints`: Γ and Γ̇.
    Joints,
    /// `/actuation`: the joint actuation and the base wrench.
    Actuation,
    /// `/reactions`: the joint reaction wrenches (2.95).
    Reactions,
    /// `/tracking`: pose and velocity errors of the two tracked bodies, and the CLF.
    Tracking,
    /// `/energy`: kinetic energy, dual momentum, centre of mass.
    Energy,
    /// `/manipulability`: the manipulability index (5.4).
    Manipulability,
    /// `/barriers`: h and the barrier's value, per barrier.
    Barriers,
    /// `/qp`: the QP's status, source, iterations, δ and solve time.
    Qp,
    /// `/phase`: the maneuver's phase.
    Phase,
    /// `/tf`: `foxglove.FrameTransforms` of every body and joint frame.
    Frames,
}

impl Channel {
    /// Every group, in the order the log registers them.
    pub const ALL: [Self; 10] = [
        Self::Joints,
        Self::Actuation,
        Self::Reactions,
        Self::Tracking,
        Self::Energy,
        Self::Manipulability,
        Self::Barriers,
        Self::Qp,
        Self::Phase,
        Self::Frames,
    ];

    /// The name a scenario selects the group by.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Joints => "joints",
            Self::Actuation => "actuation",
            Self::Reactions => "reactions",
            Self::Tracking => "tracking",
            Self::Energy => "energy",
            Self::Manipulability => "manipulability",
            Self::Barriers => "barriers",
            Self::Qp => "qp",
            Self::Phase => "phase",
            Self::Frames => "frames",
        }
    }

    /// The MCAP topic.
    pub fn topic(self) -> &'static str {
        match self {
            Self::Frames => "/tf",
            Self::Joints => "/joints",
            Self::Actuation => "/actuation",
            Self::Reactions => "/reactions",
            Self::Tracking => "/tracking",
            Self::Energy => "/energy",
            Self::Manipulability => "/manipulability",
            Self::Barriers => "/barriers",
            Self::Qp => "/qp",
            Self::Phase => "/phase",
        }
    }

    /// The schema's name (Foxglove recognises `foxglove.*` names exactly).
    pub fn schema_name(self) -> &'static str {
        match self {
            Self::Joints => "smm.Joints",
            Self::Actuation => "smm.Actuation",
            Self::Reactions => "smm.Reactions",
            Self::Tracking => "smm.Tracking",
            Self::Energy => "smm.Energy",
            Self::Manipulability => "smm.Manipulability",
            Self::Barriers => "smm.Barriers",
            Self::Qp => "smm.Qp",
            Self::Phase => "smm.Phase",
            Self::Frames => "foxglove.FrameTransforms",
        }
    }

    /// The group called `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The names of every group, comma-separated (for error messages).
    pub fn names() -> String {
        Self::ALL.map(Self::name).join(", ")
    }
}

/// What went wrong writing or reading a log.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be created, written or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The log's path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The MCAP library refused a record, or the file is not valid MCAP.
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    /// Writing the log failed (a full disk, a closed file system): the path and the cause,
    /// the operating system's error when there is one.
    #[error("{}: writing the log: {}", path.display(), write_cause(source))]
    Write {
        /// The file being written.
        path: PathBuf,
        /// The cause.
        source: mcap::McapError,
    },
    /// Nothing of the file is recoverable: empty, or not MCAP at all.
    #[error("{}: {source}", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// Why.
        source: Unreadable,
    },
    /// An output that would destroy a file: an input of the run, the log being recovered, or
    /// an existing file without `--force`.
    #[error("{}: {why}", path.display())]
    Output {
        /// The output path given.
        path: PathBuf,
        /// Why it is refused.
        why: String,
    },
    /// A channel selection names no channel group.
    #[error("unknown log channel `{name}`; the channels are: {known}")]
    UnknownChannel {
        /// The name given.
        name: String,
        /// Every channel's name.
        known: String,
    },
    /// A sample (or the summary) holds NaN or ±∞, which JSON cannot carry (serde_json would
    /// write `null`). Nothing of that sample was written; the file stays readable.
    #[error("non-finite value in log channel `{channel}`, field `{field}`, at t = {t} s")]
    NonFinite {
        /// The channel group the value belongs to (`summary` for the run summary, `time` for t).
        channel: &'static str,
        /// The field, with its index (`gamma[3]`, `h[w_T]`).
        field: String,
        /// The sample's simulated time \[s\].
        t: f64,
    },
    /// A sample's vector does not fit the model the log was created for.
    #[error("log sample field `{field}` has {got} entries, the model needs {expected}")]
    Shape {
        /// The field.
        field: &'static str,
        /// What the model asks for.
        expected: usize,
        /// What the sample holds.
        got: usize,
    },
    /// A negative simulated time: MCAP times are unsigned nanoseconds.
    #[error("negative simulated time t = {t} s cannot be logged")]
    NegativeTime {
        /// The time \[s\].
        t: f64,
    },
    /// `write` after `finish`.
    #[error("the log is already finished")]
    Finished,
    /// A message of the log is not the JSON its schema describes.
    #[error("message on `{topic}` at {log_time} ns: {source}")]
    Message {
        /// The message's topic.
        topic: String,
        /// Its log time \[ns\].
        log_time: u64,
        /// The JSON error.
        source: serde_json::Error,
    },
    /// Serializing a message failed (should not happen on our types).
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// The writer thread of a [`LogThread`] panicked (a bug), with its message.
    #[error("the log writer thread stopped: {0}")]
    Writer(String),
}

/// The cause of a [`LogError::Write`]: the operating system's error when the MCAP library
/// wraps one (its own text, `I/O error from writing`, says nothing).
fn write_cause(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::Io(io) => io.to_string(),
        other => other.to_string(),
    }
}
