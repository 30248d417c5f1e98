//! A [`McapLog`] written on a thread of its own, so that a run pays only for checking and
//! copying its samples while the JSON serialization and the zstd compression — about 45 µs a
//! sample of the thesis model, as much as a control step — run on another core.

use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::writer::SampleCheck;
use super::{LogError, McapLog};
use crate::sample::Sample;
use crate::summary::Summary;

/// Samples handed to the writer at once: one wake-up of its thread a batch, not a sample (at
/// one a sample, the wake-ups took ≈ 4 % of `tracking_cbf`'s wall time, in the kernel).
const BATCH: usize = 20;

/// A batch not yet full is handed over with the first sample that finds its oldest one this old,
/// so that a slow run's samples still reach the writer within about this much wall time.
const BATCH_AGE: Duration = Duration::from_millis(20);

/// Batches queued at most before [`LogThread::write`] waits for the writer. With the batch
/// being filled, at most `(QUEUE + 1) × BATCH` = 100 samples (1 s of a 100 Hz log) are not yet
/// with the writer: what a SIGKILL can lose besides the open chunk, however long the writer is
/// kept from running (a disk that stalls its writes, a loaded machine).
const QUEUE: usize = 4;

/// A [`McapLog`] moved to a writer thread. [`Self::write`] checks a sample as
/// [`McapLog::write`] does — a non-finite number or a wrong size is refused at once, for the
/// sample that has it — and keeps a copy, handed to the thread in batches of 20; the
/// thread writes the samples in order, so the file is the one [`McapLog`] alone would write.
/// An error of the writer itself (a full disk) stops the thread and is returned by the
/// [`Self::write`] that hands over the next batch or by [`Self::finish`]. Dropped unfinished,
/// it hands over what it holds, waits for the writer and finishes the file without
/// `/summary`, as [`McapLog`] does.
#[derive(Debug)]
pub struct LogThread {
    check: SampleCheck,
    queue: Option<SyncSender<Vec<Sample>>>,
    /// The samples not yet handed over, and when the first of them came.
    batch: Vec<Sample>,
    batch_since: Instant,
    worker: Option<JoinHandle<Result<McapLog, LogError>>>,
}

impl LogThread {
    /// Moves `log` to a new thread. Errors: the thread cannot be started.
    pub fn spawn(log: McapLog) -> Result<Self, LogError> {
        let check = log.sample_check();
        let path = log.path().to_path_buf();
        let (queue, samples) = sync_channel(QUEUE);
        let worker = std::thread::Builder::new()
            .name("smm-log".into())
            .spawn(move || write_all(log, samples))
            .map_err(|source| LogError::Io { path, source })?;
        Ok(Self {
            check,
            queue: Some(queue),
            batch: Vec::with_capacity(BATCH),
            batch_since: Instant::now(),
            worker: Some(worker),
        })
    }

    /// Checks `sample` and keeps a copy for writing; a full batch, or one whose first sample is
    /// 20 ms old, is handed to the writer, waiting only if its queue is full.
    pub fn write(&mut self, sample: &Sample) -> Result<(), LogError> {
        self.check.check(sample)?;
        let Some(queue) = &self.queue else {
            return Err(LogError::Finished);
        };
        if self.batch.is_empty() {
            self.batch_since = Instant::now();
        }
        self.batch.push(sample.clone());
        if self.batch.len() < BATCH && self.batch_since.elapsed() < BATCH_AGE {
            return Ok(());
        }
        let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
        if queue.send(batch).is_ok() {
            return Ok(());
        }
        // The writer stopped on an error: report it.
        match self.stop() {
            Ok(_) => Err(LogError::Finished),
            Err(e) => Err(e),
        }
    }

    /// Writes every sample kept, then `/summary` and the MCAP summary section
    /// ([`McapLog::finish`]).
    pub fn finish(mut self, summary: &Summary) -> Result<(), LogError> {
        self.stop()?.finish(summary)
    }

    /// Hands over the batch being filled, closes the queue and waits for the writer: the log,
    /// once every sample is in it, or the writer's error (the log then already finished
    /// without `/summary`).
    fn stop(&mut self) -> Result<McapLog, LogError> {
        if let Some(queue) = self.queue.take()
            && !self.batch.is_empty()
        {
            // A writer that stopped on an error reports it below.
            let _ = queue.send(std::mem::take(&mut self.batch));
        }
        let worker = self.worker.take().ok_or(LogError::Finished)?;
        worker.join().unwrap_or_else(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(LogError::Writer(what))
        })
    }
}

impl Drop for LogThread {
    /// Waits for the queued samples; the log's own drop then finishes the file without
    /// `/summary`. Errors are lost: call [`LogThread::finish`] to see them.
    fn drop(&mut self) {
        if self.worker.is_some() {
            let _ = self.stop();
        }
    }
}

/// The writer thread: every sample of every batch in order, until the queue closes or a write
/// fails; with a flush budget ([`McapLog::set_flush_every`]) the open chunk is closed and
/// flushed once that much wall time has passed since the last flush, also while no sample
/// comes.
fn write_all(mut log: McapLog, batches: Receiver<Vec<Sample>>) -> Result<McapLog, LogError> {
    let Some(every) = log.flush_every() else {
        for sample in batches.iter().flatten() {
            log.write(&sample)?;
        }
        return Ok(log);
    };
    let mut flushed = Instant::now();
    loop {
        match batches.recv_timeout(every.saturating_sub(flushed.elapsed())) {
            Ok(batch) => {
                for sample in &batch {
                    log.write(sample)?;
                }
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return Ok(log),
        }
        if flushed.elapsed() >= every {
            log.flush()?;
            flushed = Instant::now();
        }
    }
}
