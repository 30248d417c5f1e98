//! What used to hang, fill the disk or panic now ends with a clear message: a scenario over its
//! step or log budget is refused by `check` and `run` at its `duration`, a collapsing adaptive
//! step fails the run at once, `--duration -inf` is read as a duration, and standard output
//! that cannot be written is an error (a full disk) or ends quietly (a closed pipe).

use std::io::Read;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod binary;

use binary::{position, scenario_copy, scratch, smm};

/// [`scenario_copy`]'s path as a string.
fn scenario(dir: &Path, name: &str, edits: &[(&str, &str)], extra: &str) -> String {
    let path = scenario_copy(dir, name, edits, extra);
    path.to_string_lossy().into_owned()
}

fn stderr(out: &Output) -> String {
    let text = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!text.contains("panicked"), "{text}");
    text
}

#[test]
fn a_run_over_its_step_budget_is_refused_at_its_duration() {
    let dir = scratch("limits", "steps");
    let path = scenario(
        &dir,
        "tracking_pinv",
        &[("step = 1e-3", "step = 1e-15")],
        "",
    );
    for command in ["check", "run"] {
        let out = smm(&[command, &path]);
        let err = stderr(&out);
        println!("{err}");
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(&position(&path, "40.0")), "{err}");
        assert!(err.contains("4.000e16 integration steps"), "{err}");
        assert!(err.contains("[limits] steps"), "{err}");
    }
    // Raised, the same scenario is valid, and `check` prints the estimate.
    let raised = scenario(
        &dir,
        "tracking_pinv",
        &[("step = 1e-3", "step = 1e-15")],
        "\n[limits]\nsteps = 1e17\n",
    );
    let out = smm(&["check", &raised]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        text.contains("4.000e16 integration steps (limit 1.000e17)"),
        "{text}"
    );
    // A limit must be a number ≥ 1.
    let bad = scenario(&dir, "tracking_pinv", &[], "\n[limits]\nsteps = 0.25\n");
    let out = smm(&["check", &bad]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(&position(&bad, "0.25")), "{err}");
}

#[test]
fn a_log_rate_of_1e12_is_refused_before_the_log_grows() {
    // (A rate of 1e308 is refused before that, beyond the bound on any number of a scenario.)
    let dir = scratch("limits", "rate");
    let path = scenario(
        &dir,
        "free_response_2",
        &[("rate = 100 ", "rate = 1e12 ")],
        "",
    );
    let out = smm(&["check", &path]);
    let err = stderr(&out);
    println!("{err}");
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(&position(&path, "20.0")), "{err}");
    assert!(err.contains("[limits] log_messages"), "{err}");
}

#[test]
fn a_duration_given_on_the_command_line_is_held_to_the_budget_and_may_be_negative_infinity() {
    let out = smm(&["run", "scenarios/tracking_pinv.toml", "--duration", "1e9"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--duration 1000000000: "), "{err}");
    assert!(err.contains("more than the limit"), "{err}");
    let out = smm(&["run", "scenarios/tracking_pinv.toml", "--duration", "-inf"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("duration -inf: must be a positive number of seconds"),
        "{err}"
    );
}

#[test]
fn a_collapsing_adaptive_step_fails_the_run_at_once() {
    // Joint rates of 10⁵ rad/s: Dormand–Prince's steps fall to ~1e-11 s, accepted, and the run
    // used to spin for hours at simulated time 0. A budget of 10⁵ steps sets the minimum at
    // 20 s / 1e5 / 100 = 2e-6 s, far above the steps these rates need: the first step fails
    // whatever the round-off (at 1000 rad/s and the default minimum of 2e-8 s the outcome
    // depended on it: a change of the arithmetic could keep the step above the minimum).
    let dir = scratch("limits", "dopri");
    let path = scenario(
        &dir,
        "free_response_2",
        &[(
            "gamma_dot = [0, 0.3, 0, 0.3, -0.1, -0.2, 0]",
            "gamma_dot = [0, 1e5, 1e5, 1e5, 1e5, 1e5, 1e5]",
        )],
        "\n[limits]\nsteps = 1e5\n",
    );
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_smm"))
        .args(["run", "--quiet", &path])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("still running after a minute");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    println!("{err} after {:?}", start.elapsed());
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("at t = 0 s fell below the minimum 2e-6 s"),
        "{err}"
    );
}

#[test]
fn standard_output_on_a_full_disk_is_an_error_and_a_closed_pipe_ends_quietly() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_smm"))
        .args(["check", "models/ur10e_rail.toml"])
        .stdout(full)
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("writing to standard output"), "{err}");

    // The reader goes away before anything is written (`smm … | head -1`): the pipe is closed.
    for args in [
        &["check", "models/two_arm_spacecraft.toml"][..],
        &["run", "scenarios/tracking_pinv.toml", "--duration", "0.05"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_smm"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let status = child.wait().unwrap();
        let mut err = String::new();
        let mut stderr = child.stderr.take().unwrap();
        stderr.read_to_string(&mut err).unwrap();
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(status.code(), Some(0), "{args:?}: {err}");
    }
}
