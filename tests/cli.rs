//! The `smm` binary: bad input gives a located message and a non-zero exit code, never a
//! panic; `check` prints the topology; `run` writes a log that `summary` reads back; Ctrl-C
//! (SIGINT) leaves a finished, readable log.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use smm::log::read_log;

fn smm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_smm"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smm-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Runs `smm <args>` and checks it failed with `code` and a message containing every `needle`
/// on stderr, without a panic.
fn refuses(args: &[&str], code: i32, needles: &[&str]) {
    let out = smm(args);
    let stderr = text(&out.stderr);
    println!(
        "smm {}: exit {:?}\n{stderr}",
        args.join(" "),
        out.status.code()
    );
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "`{needle}` not in: {stderr}");
    }
}

/// A copy of a bundled scenario with `from` replaced by `to`, written into `dir` next to a
/// copy of its model directory layout (`../models/…` resolves to the repository's models).
fn edited(dir: &Path, scenario: &str, from: &str, to: &str) -> String {
    let source = std::fs::read_to_string(format!("scenarios/{scenario}")).unwrap();
    assert!(source.contains(from), "`{from}` not in {scenario}");
    let models = std::fs::canonicalize("models").unwrap();
    let text = source
        .replace(from, to)
        .replace("../models/", &format!("{}/", models.display()));
    let path = dir.join(scenario);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

/// `path:line:column` (1-based) of the first `needle` in `path`'s text.
fn position(path: &str, needle: &str) -> String {
    position_after(path, needle, 0)
}

/// `path:line:column` of the character `skip` bytes after the first `needle`.
fn position_after(path: &str, needle: &str, skip: usize) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let offset = text.find(needle).unwrap() + skip;
    let line = text[..offset].matches('\n').count() + 1;
    let column = text[..offset].rsplit('\n').next().unwrap().chars().count() + 1;
    format!("{path}:{line}:{column}")
}

#[test]
fn bad_input_is_refused_with_a_located_message() {
    let dir = scratch("bad");
    refuses(
        &["run", "no/such/scenario.toml"],
        2,
        &["no/such/scenario.toml"],
    );
    refuses(&["check", "no/such/file.toml"], 2, &["no/such/file.toml"]);

    let syntax = edited(&dir, "tracking_pinv.toml", "duration = ", "duration = @@ ");
    refuses(&["run", &syntax], 2, &[&position(&syntax, "@@")[..]]);

    let wrong_type = edited(
        &dir,
        "tracking_pinv.toml",
        "duration = ",
        "duration = \"forty\" # ",
    );
    refuses(
        &["check", &wrong_type],
        2,
        &[&position(&wrong_type, "\"forty\"")],
    );

    let unknown = edited(&dir, "tracking_pinv.toml", "duration = ", "durration = ");
    refuses(&["check", &unknown], 2, &["durration"]);

    let negative = edited(&dir, "tracking_pinv.toml", "duration = ", "duration = -");
    let value = "duration = ".len();
    refuses(
        &["check", &negative],
        2,
        &[&position_after(&negative, "duration = -", value)[..]],
    );

    let missing_model = edited(
        &dir,
        "tracking_pinv.toml",
        "ur10e_rail.toml",
        "no_such_model.toml",
    );
    refuses(&["check", &missing_model], 2, &["no_such_model.toml"]);

    // A model with an unknown joint type, and one with NaN in it.
    let model = std::fs::read_to_string("models/ur10e_rail.toml").unwrap();
    let joint_type = dir.join("bad_joint.toml");
    std::fs::write(
        &joint_type,
        model.replacen("type = \"P\"", "type = \"Q\"", 1),
    )
    .unwrap();
    let joint_type = joint_type.to_string_lossy().into_owned();
    refuses(
        &["check", &joint_type],
        2,
        &[&position(&joint_type, "\"Q\"")],
    );
    let nan = dir.join("nan.toml");
    let first_mass = model.find("mass = ").unwrap();
    let mut with_nan = model.clone();
    with_nan.insert_str(first_mass + "mass = ".len(), "nan # ");
    std::fs::write(&nan, with_nan).unwrap();
    refuses(&["check", &nan.to_string_lossy()], 2, &["nan.toml:"]);

    refuses(
        &["run", "scenarios/tracking_pinv.toml", "--duration", "-1"],
        2,
        &["--duration"],
    );
    refuses(&["summary", "no/such/run.mcap"], 2, &["no/such/run.mcap"]);
}

#[test]
fn check_prints_the_topology() {
    let out = smm(&["check", "models/two_arm_spacecraft.toml"]);
    let stdout = text(&out.stdout);
    println!("{stdout}");
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(stdout.contains("bodies") && stdout.contains("joints") && stdout.contains("D = "));
    let out = smm(&["check", "scenarios/tracking_cbf.toml"]);
    let stdout = text(&out.stdout);
    println!("{stdout}");
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(stdout.contains("CLF-CBF-QP"), "{stdout}");
}

#[test]
fn run_logs_and_summary_reads_it_back() {
    let dir = scratch("run");
    let log = dir.join("pinv.mcap");
    let log_arg = log.to_string_lossy().into_owned();
    let out = smm(&[
        "run",
        "scenarios/tracking_pinv.toml",
        "-o",
        &log_arg,
        "--duration",
        "0.5",
    ]);
    let stdout = text(&out.stdout);
    println!("{stdout}");
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(stdout.contains("real-time factor"), "{stdout}");
    let summary = smm(&["summary", &log_arg]);
    let read_back = text(&summary.stdout);
    assert!(summary.status.success());
    // The same table, from the log (the lines after "log: …").
    let printed: String = stdout
        .lines()
        .filter(|l| !l.starts_with("log: "))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(read_back, printed);
}

#[test]
fn sigint_leaves_a_finished_log() {
    let dir = scratch("sigint");
    let log = dir.join("interrupted.mcap");
    let child = Command::new(env!("CARGO_BIN_EXE_smm"))
        .args(["run", "scenarios/tracking_cbf.toml", "--quiet", "-o"])
        .arg(&log)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the log (written to a partial file until the run ends) has some content,
    // then interrupt.
    let partial = dir.join(format!("interrupted.partial-{}.mcap", child.id()));
    let start = Instant::now();
    while std::fs::metadata(&partial).map_or(0, |m| m.len()) == 0 {
        assert!(start.elapsed() < Duration::from_secs(30), "no log appeared");
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(700));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    println!("{}", text(&out.stdout));
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    let contents = read_log(&log).expect("a readable log");
    let summary = contents.summary.expect("the summary");
    println!(
        "interrupted at {} s of simulated time",
        summary.simulated_time
    );
    assert_eq!(summary.outcome, "interrupted");
    assert!(summary.simulated_time > 0.0 && summary.simulated_time < 40.0);
}

#[test]
fn a_diverging_run_fails_with_a_finished_log() {
    // The faithful thesis QP breaks down near t = 4.9 s (tests/circle_tracking.rs).
    let dir = scratch("diverge");
    let log = dir.join("thesis.mcap");
    let log_arg = log.to_string_lossy().into_owned();
    let out = smm(&[
        "run",
        "scenarios/tracking_cbf_thesis.toml",
        "--quiet",
        "--duration",
        "8",
        "-o",
        &log_arg,
    ]);
    let stderr = text(&out.stderr);
    println!("{}{stderr}", text(&out.stdout));
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let summary = read_log(&log).unwrap().summary.expect("the summary");
    assert!(
        summary.outcome.starts_with("failed: "),
        "{}",
        summary.outcome
    );
    assert!(
        (4.0..6.0).contains(&summary.simulated_time),
        "{}",
        summary.simulated_time
    );
}
