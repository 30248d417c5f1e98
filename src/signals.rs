//! The termination signals of a run (`smm run`): SIGINT (Ctrl-C), SIGTERM (`kill`, `timeout`,
//! a container stop) and SIGHUP (a closed terminal) each ask the run to stop; the runner reads
//! the flag before every integration step, finishes the log with its summary, and the process
//! exits with 128 + the signal's number. A second signal while the run is stopping ends the
//! process at once (the log is then read back by recovery, `docs/mcap.md`).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};

/// The handled signals.
const SIGNALS: [i32; 3] = [SIGINT, SIGTERM, SIGHUP];

/// Handlers installed for SIGINT, SIGTERM and SIGHUP: the flag the runner reads and the last
/// signal received.
#[derive(Debug)]
pub struct Signals {
    stop: Arc<AtomicBool>,
    received: Arc<AtomicUsize>,
}

impl Signals {
    /// Installs the handlers (for the rest of the process). Errors: the OS refused one.
    pub fn install() -> std::io::Result<Self> {
        let stop = Arc::new(AtomicBool::new(false));
        let received = Arc::new(AtomicUsize::new(0));
        for signal in SIGNALS {
            // The shutdown goes first, so that it is armed only by an earlier signal.
            signal_hook::flag::register_conditional_shutdown(
                signal,
                128 + signal,
                Arc::clone(&stop),
            )?;
            signal_hook::flag::register_usize(signal, Arc::clone(&received), signal as usize)?;
            signal_hook::flag::register(signal, Arc::clone(&stop))?;
        }
        Ok(Self { stop, received })
    }

    /// The flag a signal sets: the runner's `interrupt`.
    pub fn flag(&self) -> &AtomicBool {
        &self.stop
    }

    /// The exit code of the signal received, 128 + its number (130 SIGINT, 143 SIGTERM, 129
    /// SIGHUP); `None` if none was.
    pub fn exit_code(&self) -> Option<u8> {
        match self.received.load(Ordering::SeqCst) {
            0 => None,
            signal => u8::try_from(128 + signal).ok(),
        }
    }
}
