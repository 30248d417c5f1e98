//! [`McapLog`]: writes samples as JSON messages into a zstd-compressed MCAP file.

use core::fmt;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use dq::DualQuaternion;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions, Writer};
use serde::Serialize;
use smm_dynamics::Model;

use super::foxglove::{FrameTransforms, FrameTree, Frames};
use super::messages::{self, Column};
use super::{
    Channel, LogError, SCENE_SCHEMA, SCENE_TOPIC, SUMMARY_SCHEMA, SUMMARY_TOPIC, scene, schemas,
};
use crate::model_file::Visual;
use crate::sample::Sample;
use crate::summary::Summary;

/// Uncompressed size at which a chunk is compressed and written [bytes]. What is in the open
/// chunk is lost only if the process dies without unwinding (SIGKILL, abort).
const CHUNK_SIZE: u64 = 1 << 20;
// zstd level 1 on the calling thread: on the 40 s × 100 Hz synthetic log (2 cores) it wrote
// ≈ 1.3× faster than the default level and 10% smaller; worker threads were slower.

/// What the log records about the run besides the samples: MCAP metadata `scenario` {name,
/// origin, text} and `smm` {version}; the model sizes the schemas and names the frames.
#[derive(Clone, Copy, Debug)]
pub struct LogMeta<'a> {
    /// The scenario's name.
    pub scenario_name: &'a str,
    /// Where the scenario came from (its path, or `builtin:…`).
    pub scenario_origin: &'a str,
    /// The scenario's TOML text as read.
    pub scenario_text: &'a str,
    /// The model simulated: body and joint names for the frames, sizes of the vectors.
    pub model: &'a Model,
    /// Its bodies' visuals, drawn by `/scene` (`ModelFile::visuals`; none: computed boxes).
    pub visuals: &'a [Visual],
    /// `smm`'s version.
    pub smm_version: &'a str,
}

/// Wall time after which the log thread closes and flushes the open chunk, whatever its size
/// (`smm run`, `pydq.simulate`): what a SIGKILL can lose (`docs/mcap.md`, measured there).
pub const FLUSH_EVERY: Duration = Duration::from_millis(100);

/// A run log being written. [`McapLog::finish`] writes the `/summary` message and the MCAP
/// summary section; dropping the log unfinished finishes the file without `/summary`, so a
/// panic or an early return still leaves a readable file.
pub struct McapLog {
    out: Out,
    /// Channel id per [`Channel`] (index in `Channel::ALL`), when selected.
    ids: [Option<u16>; 10],
    summary_id: u16,
    /// Frame ids: bodies then joint frames.
    body_frames: Vec<String>,
    joint_frames: Vec<String>,
    /// Each frame's parent in the kinematic tree.
    tree: FrameTree,
    body_names: Vec<String>,
    check: SampleCheck,
    last_log_time: u64,
    /// See [`McapLog::set_flush_every`].
    flush_every: Option<Duration>,
}

/// The MCAP writer and what serializing into it reuses.
struct Out {
    path: PathBuf,
    writer: Option<Writer<BufWriter<File>>>,
    /// Next sequence number per channel slot (`Channel as usize`, 10 for the summary, 11 for
    /// the scene).
    sequence: [u32; 12],
    messages: u64,
    /// `messages` at the last flush: more since, a chunk is open.
    flushed: u64,
    buf: Vec<u8>,
}

impl Out {
    /// Serializes `message` into the reused buffer and writes it on channel `id`.
    fn put<T: Serialize + ?Sized>(
        &mut self,
        slot: usize,
        id: u16,
        ns: u64,
        message: &T,
    ) -> Result<(), LogError> {
        let Some(writer) = self.writer.as_mut() else {
            return Err(LogError::Finished);
        };
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message)?;
        let sequence = self.sequence[slot];
        self.sequence[slot] = sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id: id,
            sequence,
            log_time: ns,
            publish_time: ns,
        };
        writer
            .write_to_known_channel(&header, &self.buf)
            .map_err(write_error(&self.path))?;
        self.messages += 1;
        Ok(())
    }
}

/// [`LogError::Write`] of the file at `path`.
pub(crate) fn write_error(path: &Path) -> impl Fn(mcap::McapError) -> LogError + '_ {
    |source| LogError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// The options every log of ours is written with: zstd chunks of [`CHUNK_SIZE`] at level 1 on
/// the writing thread, no profile.
pub(crate) fn write_options() -> WriteOptions {
    WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .chunk_size(Some(CHUNK_SIZE))
        .compression_level(1)
        .compression_threads(0)
        .profile("")
}

impl std::fmt::Debug for McapLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapLog")
            .field("path", &self.out.path)
            .field("finished", &self.out.writer.is_none())
            .field("messages", &self.out.messages)
            .finish_non_exhaustive()
    }
}

/// Body frames are named after the bodies, joint frames after the joints; a name that is
/// `world` or already taken gets a `body/` or `joint/` prefix.
fn frame_ids(model: &Model) -> (Vec<String>, Vec<String>) {
    let mut taken = std::collections::BTreeSet::from(["world".to_string()]);
    let mut unique = |name: &str, prefix: &str| {
        let mut id = name.to_string();
        while taken.contains(&id) {
            id = format!("{prefix}{id}");
        }
        taken.insert(id.clone());
        id
    };
    let bodies = model
        .bodies()
        .iter()
        .map(|b| unique(&b.name, "body/"))
        .collect();
    let joints = model
        .joints()
        .iter()
        .map(|j| unique(&j.name, "joint/"))
        .collect();
    (bodies, joints)
}

impl McapLog {
    /// Creates (truncates) the file at `path` and writes the schemas, channels and metadata,
    /// flushed to the file at once (a log killed before its first chunk still has them).
    /// `channels` selects groups by [`Channel::name`]; empty selects them all. An unknown
    /// name is [`LogError::UnknownChannel`].
    pub fn create(path: &Path, meta: &LogMeta, channels: &[String]) -> Result<Self, LogError> {
        let mut selected = [channels.is_empty(); 10];
        for name in channels {
            let c = Channel::from_name(name).ok_or_else(|| LogError::UnknownChannel {
                name: name.clone(),
                known: Channel::names(),
            })?;
            selected[c as usize] = true;
        }
        let io = |source| LogError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = File::create(path).map_err(io)?;
        let mcap = write_error(path);
        let mut writer = write_options()
            .create(BufWriter::with_capacity(1 << 16, file))
            .map_err(&mcap)?;

        let model = meta.model;
        let mut ids = [None; 10];
        let no_metadata = BTreeMap::new();
        for c in Channel::ALL {
            if selected[c as usize] {
                let schema = serde_json::to_vec(&schemas::schema(c, model))?;
                let schema_id = writer
                    .add_schema(c.schema_name(), "jsonschema", &schema)
                    .map_err(&mcap)?;
                ids[c as usize] = Some(
                    writer
                        .add_channel(schema_id, c.topic(), "json", &no_metadata)
                        .map_err(&mcap)?,
                );
            }
        }
        let schema = serde_json::to_vec(&schemas::summary())?;
        let schema_id = writer
            .add_schema(SUMMARY_SCHEMA, "jsonschema", &schema)
            .map_err(&mcap)?;
        let summary_id = writer
            .add_channel(schema_id, SUMMARY_TOPIC, "json", &no_metadata)
            .map_err(&mcap)?;
        // With the frames, the scene that draws the bodies in them.
        let scene_id = match ids[Channel::Frames as usize] {
            None => None,
            Some(_) => {
                let schema_id = writer
                    .add_schema(SCENE_SCHEMA, "jsonschema", scene::SCHEMA.as_bytes())
                    .map_err(&mcap)?;
                Some(
                    writer
                        .add_channel(schema_id, SCENE_TOPIC, "json", &no_metadata)
                        .map_err(&mcap)?,
                )
            }
        };

        let record = |name: &str, pairs: &[(&str, &str)]| Metadata {
            name: name.to_string(),
            metadata: pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        };
        writer
            .write_metadata(&record(
                "scenario",
                &[
                    ("name", meta.scenario_name),
                    ("origin", meta.scenario_origin),
                    ("text", meta.scenario_text),
                ],
            ))
            .map_err(&mcap)?;
        writer
            .write_metadata(&record("smm", &[("version", meta.smm_version)]))
            .map_err(&mcap)?;
        writer.flush().map_err(&mcap)?;

        let (body_frames, joint_frames) = frame_ids(model);
        let mut out = Out {
            path: path.to_path_buf(),
            writer: Some(writer),
            sequence: [0; 12],
            messages: 0,
            flushed: 0,
            buf: Vec::with_capacity(1 << 14),
        };
        if let Some(id) = scene_id {
            out.put(
                11,
                id,
                0,
                &scene::scene_update(model, &body_frames, meta.visuals),
            )?;
        }
        let tree = FrameTree::of(model);
        Ok(Self {
            out,
            ids,
            summary_id,
            body_frames,
            joint_frames,
            tree,
            body_names: model.bodies().iter().map(|b| b.name.clone()).collect(),
            check: SampleCheck::new(model),
            last_log_time: 0,
            flush_every: None,
        })
    }

    /// Asks the [`LogThread`](super::LogThread) this log is moved to to close and flush the
    /// open chunk every `every` of wall time ([`FLUSH_EVERY`] for `smm run`), bounding what a
    /// SIGKILL loses; `None` (the default) closes chunks by size only, so that the same samples
    /// give the same bytes.
    pub fn set_flush_every(&mut self, every: Option<Duration>) {
        self.flush_every = every;
    }

    /// See [`Self::set_flush_every`].
    pub fn flush_every(&self) -> Option<Duration> {
        self.flush_every
    }

    /// Closes the open chunk, if any message was written since the last flush, and flushes the
    /// file to the operating system: what is written so far survives a SIGKILL.
    pub fn flush(&mut self) -> Result<(), LogError> {
        let out = &mut self.out;
        let Some(writer) = out.writer.as_mut() else {
            return Err(LogError::Finished);
        };
        if out.messages > out.flushed {
            writer.flush().map_err(write_error(&out.path))?;
            out.flushed = out.messages;
        }
        Ok(())
    }

    /// What [`Self::write`] checks of a sample.
    pub fn sample_check(&self) -> SampleCheck {
        self.check
    }

    /// The log's path.
    pub fn path(&self) -> &Path {
        &self.out.path
    }

    /// Messages written so far (the summary included, once written).
    pub fn message_count(&self) -> u64 {
        self.out.messages
    }

    /// Whether the file is finished (by [`Self::finish`] or a failed write's aftermath).
    pub fn is_finished(&self) -> bool {
        self.out.writer.is_none()
    }

    /// Writes one sample: a message on every selected channel whose data the sample holds
    /// (no tracking, no `/tracking` message; empty reactions or poses, no `/reactions` or
    /// `/tf`). The sample is checked first: a non-finite number is
    /// [`LogError::NonFinite`], a vector of the wrong size [`LogError::Shape`], and nothing
    /// of it is written.
    pub fn write(&mut self, sample: &Sample) -> Result<(), LogError> {
        if self.out.writer.is_none() {
            return Err(LogError::Finished);
        }
        self.check.check(sample)?;
        let ns = to_ns(sample.t)?;
        let t = sample.t;
        let s = sample;

        if let Some(id) = self.ids[Channel::Joints as usize] {
            let m = messages::Joints {
                t,
                gamma: &s.gamma,
                gamma_dot: &s.gamma_dot,
            };
            self.out.put(Channel::Joints as usize, id, ns, &m)?;
        }
        if let Some(id) = self.ids[Channel::Actuation as usize]
            && !s.joint_actuation.is_empty()
        {
            let m = messages::Actuation {
                t,
                joint_actuation: &s.joint_actuation,
                base_wrench: &s.base_wrench,
            };
            self.out.put(Channel::Actuation as usize, id, ns, &m)?;
        }
        if let Some(id) = self.ids[Channel::Reactions as usize]
            && !s.reactions.is_empty()
        {
            let m = messages::Reactions {
                t,
                reactions: &s.reactions,
            };
            self.out.put(Channel::Reactions as usize, id, ns, &m)?;
        }
        if let (Some(id), Some(tr)) = (self.ids[Channel::Tracking as usize], &s.tracking) {
            let names = &self.body_names;
            let m = messages::Tracking {
                t,
                body_0: &names[tr.bodies[0]],
                body_1: &names[tr.bodies[1]],
                dual_pose_error_0: &tr.dual_pose_error[0],
                dual_velocity_error_0: &tr.dual_velocity_error[0],
                position_error_0: tr.position_error[0],
                attitude_error_0: tr.attitude_error[0],
                dual_pose_error_1: &tr.dual_pose_error[1],
                dual_velocity_error_1: &tr.dual_velocity_error[1],
                position_error_1: tr.position_error[1],
                attitude_error_1: tr.attitude_error[1],
                lyapunov: tr.lyapunov,
            };
            self.out.put(Channel::Tracking as usize, id, ns, &m)?;
        }
        if let Some(id) = self.ids[Channel::Energy as usize] {
            let m = messages::Energy {
                t,
                kinetic_energy: s.kinetic_energy,
                dual_momentum: &s.dual_momentum,
                center_of_mass: &s.center_of_mass,
            };
            self.out.put(Channel::Energy as usize, id, ns, &m)?;
        }
        if let Some(id) = self.ids[Channel::Manipulability as usize] {
            let m = messages::Manipulability {
                t,
                manipulability: s.manipulability,
            };
            self.out.put(Channel::Manipulability as usize, id, ns, &m)?;
        }
        if let Some(id) = self.ids[Channel::Barriers as usize]
            && !s.barriers.is_empty()
        {
            let m = messages::Barriers {
                t,
                names: Column(&s.barriers, |b| b.name.as_str()),
                h: Column(&s.barriers, |b| b.h),
                value: Column(&s.barriers, |b| b.value),
            };
            self.out.put(Channel::Barriers as usize, id, ns, &m)?;
        }
        if let (Some(id), Some(qp)) = (self.ids[Channel::Qp as usize], &s.qp) {
            let m = messages::Qp {
                t,
                status: &qp.status,
                source: &qp.source,
                iterations: qp.iterations,
                delta: qp.delta,
                solve_time_us: qp.solve_time_us,
            };
            self.out.put(Channel::Qp as usize, id, ns, &m)?;
        }
        if let (Some(id), Some(phase)) = (self.ids[Channel::Phase as usize], s.phase) {
            let m = messages::Phase { t, phase };
            self.out.put(Channel::Phase as usize, id, ns, &m)?;
        }
        if let Some(id) = self.ids[Channel::Frames as usize]
            && !(s.body_poses.is_empty() && s.joint_frame_poses.is_empty())
        {
            let m = FrameTransforms {
                transforms: Frames {
                    ns,
                    body_frames: &self.body_frames,
                    body_poses: &s.body_poses,
                    joint_frames: &self.joint_frames,
                    joint_poses: &s.joint_frame_poses,
                    tree: &self.tree,
                },
            };
            self.out.put(Channel::Frames as usize, id, ns, &m)?;
        }
        self.last_log_time = self.last_log_time.max(ns);
        Ok(())
    }

    /// Writes the `/summary` message, then the MCAP summary section and footer, and flushes
    /// the file. A second call (or a call after a failed write finished the file) does nothing.
    /// A non-finite figure (a diverged run's drift) is written as `null` and named in the
    /// summary's `non_finite` list ([`Summary::with_non_finite_listed`]).
    pub fn finish(&mut self, summary: &Summary) -> Result<(), LogError> {
        if self.out.writer.is_none() {
            return Ok(());
        }
        let summary = summary.with_non_finite_listed();
        let t = summary.simulated_time;
        let ns = if t.is_finite() && t >= 0.0 {
            to_ns(t)?.max(self.last_log_time)
        } else {
            self.last_log_time
        };
        let written = self.out.put(10, self.summary_id, ns, &summary);
        let finished = self.close();
        written.and(finished)
    }

    /// Finishes the MCAP file (summary section, footer) and flushes it.
    fn close(&mut self) -> Result<(), LogError> {
        let Some(mut writer) = self.out.writer.take() else {
            return Ok(());
        };
        writer.finish().map_err(write_error(&self.out.path))?;
        let mut inner = writer.into_inner();
        inner.flush().map_err(|source| LogError::Io {
            path: self.out.path.clone(),
            source,
        })
    }
}

/// What [`McapLog::write`] checks of a sample before writing it, for the model the log was
/// created for: also usable apart from the log (the log thread checks on the caller's side).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleCheck {
    dof: usize,
    n_reactions: usize,
    n_bodies: usize,
    n_joints: usize,
}

impl SampleCheck {
    /// The sizes of `model`.
    pub fn new(model: &Model) -> Self {
        Self {
            dof: model.dof(),
            n_reactions: model.n_reactions(),
            n_bodies: model.n_bodies(),
            n_joints: model.n_joints(),
        }
    }

    /// Sizes and finiteness of everything in `s`, before anything is written: a non-finite
    /// number is [`LogError::NonFinite`], a negative time [`LogError::NegativeTime`], a vector
    /// of the wrong size [`LogError::Shape`].
    pub fn check(&self, s: &Sample) -> Result<(), LogError> {
        let t = s.t;
        to_ns(t)?;
        let bad = |channel: &'static str, field: String| LogError::NonFinite { channel, field, t };
        if !t.is_finite() {
            return Err(bad("time", "t".into()));
        }
        let shape = |field, expected: usize, got: usize, may_be_empty: bool| {
            if got == expected || (may_be_empty && got == 0) {
                Ok(())
            } else {
                Err(LogError::Shape {
                    field,
                    expected,
                    got,
                })
            }
        };
        shape("gamma", self.dof, s.gamma.len(), false)?;
        shape("gamma_dot", self.dof, s.gamma_dot.len(), false)?;
        shape("joint_actuation", self.dof, s.joint_actuation.len(), true)?;
        shape("reactions", self.n_reactions, s.reactions.len(), true)?;
        shape("body_poses", self.n_bodies, s.body_poses.len(), true)?;
        shape(
            "joint_frame_poses",
            self.n_joints,
            s.joint_frame_poses.len(),
            true,
        )?;

        // Field names are formatted only for the error: a sample is checked at every log
        // instant, on the simulation's thread.
        let vector = |channel, field: fmt::Arguments<'_>, v: &[f64]| match v
            .iter()
            .position(|x| !x.is_finite())
        {
            Some(i) => Err(bad(channel, format!("{field}[{i}]"))),
            None => Ok(()),
        };
        let scalar = |channel, field: fmt::Arguments<'_>, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(bad(channel, field.to_string()))
            }
        };
        vector("joints", format_args!("gamma"), &s.gamma)?;
        vector("joints", format_args!("gamma_dot"), &s.gamma_dot)?;
        vector(
            "actuation",
            format_args!("joint_actuation"),
            &s.joint_actuation,
        )?;
        vector("actuation", format_args!("base_wrench"), &s.base_wrench)?;
        vector("reactions", format_args!("reactions"), &s.reactions)?;
        let poses = |field: &str, poses: &[DualQuaternion]| {
            for (i, p) in poses.iter().enumerate() {
                vector(
                    "frames",
                    format_args!("{field}[{i}]"),
                    p.to_vec8().as_slice(),
                )?;
            }
            Ok::<(), LogError>(())
        };
        poses("body_poses", &s.body_poses)?;
        poses("joint_frame_poses", &s.joint_frame_poses)?;
        scalar("energy", format_args!("kinetic_energy"), s.kinetic_energy)?;
        vector("energy", format_args!("dual_momentum"), &s.dual_momentum)?;
        vector("energy", format_args!("center_of_mass"), &s.center_of_mass)?;
        scalar(
            "manipulability",
            format_args!("manipulability"),
            s.manipulability,
        )?;
        if let Some(tr) = &s.tracking {
            let n = self.n_bodies;
            for (k, &b) in tr.bodies.iter().enumerate() {
                if b >= n {
                    return Err(LogError::Shape {
                        field: ["tracking.bodies[0]", "tracking.bodies[1]"][k],
                        expected: n,
                        got: b,
                    });
                }
            }
            for k in 0..2 {
                vector(
                    "tracking",
                    format_args!("dual_pose_error_{k}"),
                    &tr.dual_pose_error[k],
                )?;
                vector(
                    "tracking",
                    format_args!("dual_velocity_error_{k}"),
                    &tr.dual_velocity_error[k],
                )?;
                scalar(
                    "tracking",
                    format_args!("position_error_{k}"),
                    tr.position_error[k],
                )?;
                scalar(
                    "tracking",
                    format_args!("attitude_error_{k}"),
                    tr.attitude_error[k],
                )?;
            }
            scalar("tracking", format_args!("lyapunov"), tr.lyapunov)?;
        }
        for b in &s.barriers {
            scalar("barriers", format_args!("h[{}]", b.name), b.h)?;
            scalar("barriers", format_args!("value[{}]", b.name), b.value)?;
        }
        if let Some(qp) = &s.qp {
            scalar("qp", format_args!("delta"), qp.delta)?;
            scalar("qp", format_args!("solve_time_us"), qp.solve_time_us)?;
        }
        Ok(())
    }
}

impl Drop for McapLog {
    /// Finishes the file with what was written (no `/summary` message); errors are lost, call
    /// [`McapLog::finish`] to see them.
    fn drop(&mut self) {
        let _ = self.close();
    }
}

/// `t` [s] as MCAP nanoseconds.
fn to_ns(t: f64) -> Result<u64, LogError> {
    if !t.is_finite() {
        return Err(LogError::NonFinite {
            channel: "time",
            field: "t".into(),
            t,
        });
    }
    if t < 0.0 {
        return Err(LogError::NegativeTime { t });
    }
    Ok((t * 1e9).round() as u64)
}
