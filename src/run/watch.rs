//! [`Watch`]: what the runner asks between any two integration steps — has the caller asked to
//! stop (a signal), and is it time to report progress.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Wall time between two progress reports from inside one integration interval; also bounds
/// how long `pydq.simulate` goes without looking at Python's signals.
const PROGRESS_PERIOD: Duration = Duration::from_millis(50);
/// Steps between two looks at the clock (a step costs microseconds, the clock tens of ns).
const CLOCK_EVERY: u32 = 64;

/// The interrupt flag and the progress callback, polled at every integration step.
pub(super) struct Watch<'a> {
    interrupt: &'a AtomicBool,
    progress: &'a mut dyn FnMut(f64),
    duration: f64,
    last_report: Instant,
    since_clock: u32,
}

impl<'a> Watch<'a> {
    pub(super) fn new(
        interrupt: &'a AtomicBool,
        progress: &'a mut dyn FnMut(f64),
        duration: f64,
    ) -> Self {
        Self {
            interrupt,
            progress,
            duration,
            last_report: Instant::now(),
            since_clock: 0,
        }
    }

    /// True when the run must stop now. Reports the progress at `t` every
    /// [`PROGRESS_PERIOD`] of wall time (the callback may itself set the interrupt flag).
    pub(super) fn stop(&mut self, t: f64) -> bool {
        self.since_clock += 1;
        if self.since_clock >= CLOCK_EVERY {
            self.since_clock = 0;
            if self.last_report.elapsed() >= PROGRESS_PERIOD {
                self.report(t);
            }
        }
        self.interrupted()
    }

    /// Reports the progress at `t` now.
    pub(super) fn report(&mut self, t: f64) {
        self.last_report = Instant::now();
        (self.progress)(t / self.duration);
    }

    /// Whether the interrupt flag is set.
    pub(super) fn interrupted(&self) -> bool {
        self.interrupt.load(Ordering::Relaxed)
    }
}
