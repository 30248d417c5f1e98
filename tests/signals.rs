//! Termination signals stop any run at once — also one whose RK4 step is 1e-15 s, which used to
//! read its interrupt flag only between control instants — and leave a finished, readable log
//! with its summary; the exit code is 128 + the signal. Sent at seeded random instants of real
//! runs.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use smm::log::read_log;
use smm_testkit::SplitMix64;

mod binary;

use binary::{scenario_copy, scratch};

/// A generous guard against a run that ignores the signal (it used to spin for minutes); the
/// time measured is printed, not asserted closer, since the machine is shared.
const HANG_GUARD: Duration = Duration::from_secs(10);

fn spawn(scenario: &Path, log: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_smm"))
        .args(["run", "--quiet", "-o"])
        .arg(log)
        .arg(scenario)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Sends `signal` (`INT`, `TERM`, `HUP`) to `child` and waits for it: its exit code and the
/// wall time it took to exit.
fn signal_and_wait(mut child: Child, signal: &str) -> (Option<i32>, Duration, String) {
    let sent = Instant::now();
    binary::signal(child.id(), signal);
    while child.try_wait().unwrap().is_none() {
        if sent.elapsed() > HANG_GUARD {
            child.kill().unwrap();
            panic!("SIG{signal} ignored for {HANG_GUARD:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let took = sent.elapsed();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    (out.status.code(), took, stderr)
}

/// The one log the run left in `dir` (whatever name it was finished under), read back.
fn the_log(dir: &Path) -> smm::log::LogContents {
    let logs: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains(".mcap"))
        .collect();
    assert_eq!(logs.len(), 1, "{logs:?}");
    read_log(&logs[0]).expect("a readable log")
}

#[test]
fn every_termination_signal_stops_a_run_whose_step_is_1e_15_s() {
    for (signal, code) in [("INT", 130), ("TERM", 143), ("HUP", 129)] {
        let dir = scratch("signals", &format!("tiny-{signal}"));
        let path = scenario_copy(
            &dir,
            "tracking_pinv",
            &[("step = 1e-3", "step = 1e-15")],
            "\n[limits]\nsteps = 1e30\n",
        );
        let child = spawn(&path, &dir.join("tiny.mcap"));
        std::thread::sleep(Duration::from_millis(500));
        let (exit, took, stderr) = signal_and_wait(child, signal);
        println!("SIG{signal}: exit {exit:?} after {took:?}");
        assert_eq!(exit, Some(code), "{stderr}");
        let log = the_log(&dir);
        let summary = log.summary.as_ref().expect("the summary");
        assert_eq!(summary.outcome, "interrupted");
        // Stopped inside the first control interval (10¹² steps of 1e-15 s).
        assert_eq!(summary.simulated_time, 0.0);
        assert!(!log.topic("/joints").is_empty());
    }
}

#[test]
fn sigint_and_sigterm_at_random_instants_of_tracking_cbf_leave_finished_logs() {
    let mut rng = SplitMix64::new(12);
    for (k, (signal, code)) in [("INT", 130), ("TERM", 143)]
        .iter()
        .cycle()
        .take(6)
        .enumerate()
    {
        let dir = scratch("signals", &format!("random-{k}"));
        // 400 s of simulated time take ≈ 13 s on a quiet machine: every signal lands mid-run.
        let path = scenario_copy(
            &dir,
            "tracking_cbf",
            &[("duration = 40.0", "duration = 400.0")],
            "",
        );
        let child = spawn(&path, &dir.join("cbf.mcap"));
        let delay = rng.range(0.1, 1.5);
        std::thread::sleep(Duration::from_secs_f64(delay));
        let (exit, took, stderr) = signal_and_wait(child, signal);
        let log = the_log(&dir);
        let summary = log.summary.as_ref().expect("the summary");
        let last = log.topic("/joints").last().map_or(0, |(ns, _)| *ns);
        println!(
            "SIG{signal} after {delay:.2} s: exit {exit:?} in {took:?}, simulated {} s, last \
             /joints at {} s",
            summary.simulated_time,
            last as f64 * 1e-9
        );
        assert_eq!(exit, Some(*code), "{stderr}");
        assert_eq!(summary.outcome, "interrupted");
        assert!(summary.simulated_time < 400.0);
        // The summary's time is the last sample's: nothing logged was lost.
        assert_eq!((summary.simulated_time * 1e9).round() as u64, last);
    }
}
