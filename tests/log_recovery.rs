//! Logs cut short (a killed process, a full disk, a truncated copy) read back and recovered;
//! what `smm run -o` refuses to destroy; a diverging run's `/summary` (`docs/mcap.md`).

#[allow(dead_code)]
#[path = "../examples/write_sample_log.rs"]
mod write_sample_log;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;
use smm::log::{LogContents, LogError, LogMeta, McapLog, read_log, read_summary, recover};
use smm_testkit::SplitMix64;
use write_sample_log::{SCENARIO_TEXT, model, summary, synthetic_samples};

mod binary;

use binary::{scratch, smm, text};

/// A synthetic 2 s × 50 Hz log with a chunk closed every 7 samples (as the flush budget
/// does), so that cuts fall before, inside and after many chunks.
fn chunked_log(path: &Path) -> Vec<smm::sample::Sample> {
    let (model, gamma0) = model();
    let samples = synthetic_samples(&model, &gamma0, 2.0, 50.0);
    let meta = LogMeta {
        scenario_name: "synthetic",
        scenario_origin: "examples/write_sample_log.rs",
        scenario_text: SCENARIO_TEXT,
        model: &model,
        visuals: &[],
        smm_version: env!("CARGO_PKG_VERSION"),
    };
    let mut log = McapLog::create(path, &meta, &[]).unwrap();
    for (k, s) in samples.iter().enumerate() {
        log.write(s).unwrap();
        if k % 7 == 6 {
            log.flush().unwrap();
        }
    }
    log.finish(&summary(&samples)).unwrap();
    samples
}

/// Whether every topic's messages in `cut` are the first ones of that topic in `full`.
fn assert_prefix(cut: &LogContents, full: &LogContents, at: usize) {
    for (topic, messages) in &cut.messages {
        let all = full.topic(topic);
        assert!(
            messages.len() <= all.len() && messages[..] == all[..messages.len()],
            "cut at {at}: {topic} is not a prefix of the full log's"
        );
    }
}

fn count(c: &LogContents) -> usize {
    c.messages.values().map(Vec::len).sum()
}

#[test]
fn a_log_cut_at_any_byte_reads_back_a_prefix_of_its_messages() {
    let dir = scratch("log-recovery", "cut");
    let path = dir.join("full.mcap");
    chunked_log(&path);
    let bytes = std::fs::read(&path).unwrap();
    let full = read_log(&path).unwrap();
    assert!(full.complete());
    let total = count(&full);

    // Every offset of the first 1200 bytes (magic, header, the schema chunk), the last 1200
    // (the last chunk's end, its message indexes, the data end, the summary section, the
    // footer), and 300 seeded random ones.
    let n = bytes.len();
    let mut offsets: Vec<usize> = (0..1200).chain(n - 1200..n).collect();
    let mut rng = SplitMix64::new(0x5EED_1234);
    offsets.extend((0..300).map(|_| (rng.unit() * n as f64) as usize));
    offsets.sort_unstable();
    offsets.dedup();

    let cut_path = dir.join("cut.mcap");
    let mut recovered_at = BTreeMap::new();
    for &at in &offsets {
        std::fs::write(&cut_path, &bytes[..at]).unwrap();
        match read_log(&cut_path) {
            Err(LogError::Unreadable { .. }) if at < 8 => continue,
            Err(e) => panic!("cut at {at} of {n}: {e}"),
            Ok(cut) => {
                assert!(at >= 8, "cut at {at}: read without the magic");
                assert!(!cut.complete(), "cut at {at}: called complete");
                let c = cut.cut.as_ref().unwrap();
                assert!(c.offset as usize <= at && c.offset as usize + c.unreadable as usize == at);
                assert_prefix(&cut, &full, at);
                recovered_at.insert(at, count(&cut));
                if count(&cut) > 0 {
                    // The schema chunk and the metadata come first: every channel is there.
                    assert_eq!(cut.channels.len(), full.channels.len(), "cut at {at}");
                    assert_eq!(cut.metadata, full.metadata, "cut at {at}");
                }
            }
        }
    }
    // More of the file never recovers less, and the summary section alone is not needed.
    let counts: Vec<usize> = recovered_at.values().copied().collect();
    assert!(counts.windows(2).all(|w| w[0] <= w[1]), "not monotone");
    assert_eq!(*counts.last().unwrap(), total, "the last cut lost messages");
    assert!(counts.iter().filter(|&&c| c > 0 && c < total).count() > 50);
    let cut = {
        std::fs::write(&cut_path, &bytes[..n - 1]).unwrap();
        read_log(&cut_path).unwrap()
    };
    assert_eq!(
        cut.summary, full.summary,
        "the summary is before the summary section"
    );
    println!(
        "{} cuts of a {n}-byte log: {} recovered nothing, {} part, {} all {total} messages",
        recovered_at.len(),
        counts.iter().filter(|&&c| c == 0).count(),
        counts.iter().filter(|&&c| c > 0 && c < total).count(),
        counts.iter().filter(|&&c| c == total).count()
    );
}

#[test]
fn nothing_recoverable_is_an_error_naming_the_file() {
    let dir = scratch("log-recovery", "nothing");
    for (name, bytes) in [
        ("empty.mcap", &b""[..]),
        ("short.mcap", &b"\x89MC"[..]),
        ("text.mcap", &b"name = \"not a log\"\n"[..]),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let err = read_log(&path).unwrap_err();
        println!("{err}");
        assert!(matches!(err, LogError::Unreadable { .. }), "{err:?}");
        assert!(err.to_string().contains(name));
    }
}

#[test]
fn a_cut_log_gets_a_summary_recomputed_from_its_messages_and_recovers() {
    let dir = scratch("log-recovery", "recompute");
    let path = dir.join("full.mcap");
    let samples = chunked_log(&path);
    let bytes = std::fs::read(&path).unwrap();
    let cut_path = dir.join("cut.mcap");
    std::fs::write(&cut_path, &bytes[..bytes.len() * 3 / 5]).unwrap();

    let (contents, s, recomputed) = read_summary(&cut_path).unwrap();
    assert!(recomputed && !contents.complete());
    let n = contents.topic("/joints").len();
    assert!(n > 10 && n < samples.len(), "{n}");
    // The figures of the n samples that were recovered, computed from the samples.
    let kept = &samples[..n];
    let last = kept.last().unwrap();
    let hand = |s: &smm::sample::Sample| s.tracking.as_ref().unwrap().position_error[1];
    assert_eq!(s.scenario, "synthetic");
    assert!(
        s.outcome
            .contains(&format!("recomputed from {n} recovered log instants"))
    );
    assert_eq!(s.simulated_time, last.t);
    assert_eq!(s.position_error_final, Some(hand(last)));
    assert_eq!(s.position_error_max, kept.iter().map(hand).reduce(f64::max));
    assert_eq!(
        s.manipulability_min,
        kept.iter().map(|s| s.manipulability).reduce(f64::min)
    );
    assert_eq!(s.actuation_max, summary(kept).actuation_max);
    let w_t = kept
        .iter()
        .map(|s| s.barriers.iter().find(|b| b.name == "w_T").unwrap().h)
        .reduce(f64::min)
        .unwrap();
    assert!(s.barrier_min.contains(&("w_T".into(), w_t)));
    // The synthetic scenario has no [control]: the drifts are reported.
    let mut drift = smm::summary::Drift::default();
    kept.iter()
        .for_each(|s| drift.add(s.kinetic_energy, &s.dual_momentum));
    assert_eq!(s.energy_drift, drift.energy());
    assert_eq!(s.momentum_drift, drift.momentum());

    // `smm recover`: a finished file with the same messages and that summary.
    let fixed = dir.join("fixed.mcap");
    let r = recover(&cut_path, &fixed, false).unwrap();
    assert!(r.recomputed);
    let read = read_log(&fixed).unwrap();
    assert!(read.complete() && read.statistics.is_some());
    let cut = read_log(&cut_path).unwrap();
    assert_eq!(read.metadata, cut.metadata);
    assert_eq!(read.channels.len(), cut.channels.len());
    for (topic, m) in &cut.messages {
        assert_eq!(read.topic(topic), &m[..], "{topic}");
    }
    let stored = read.summary.unwrap();
    assert!(
        stored
            .outcome
            .starts_with("recovered from an incomplete log")
    );
    assert_eq!(stored.simulated_time, s.simulated_time);
    // Refusals: onto the input, onto an existing file without force; the files intact.
    let before = std::fs::read(&fixed).unwrap();
    assert!(matches!(
        recover(&cut_path, &fixed, false),
        Err(LogError::Output { .. })
    ));
    assert!(matches!(
        recover(&cut_path, &dir.join(".").join("cut.mcap"), true),
        Err(LogError::Output { .. })
    ));
    assert_eq!(std::fs::read(&fixed).unwrap(), before);
    assert_eq!(
        std::fs::read(&cut_path).unwrap(),
        &bytes[..bytes.len() * 3 / 5]
    );
    recover(&cut_path, &fixed, true).expect("--force replaces");

    // The CLI: `summary` says incomplete and prints the recomputed summary, exit 0.
    let out = smm(&["summary", cut_path.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    println!("{stdout}");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(stdout.contains("incomplete log: cut at byte"));
    assert!(stdout.contains("recomputed from"));
}

/// A scenario file in `dir` that diverges (issue 12): the free response of the two-arm
/// spacecraft from joint rates of 2 rad/s with RK4 steps of 2 s, logged every 2 s. Its kinetic
/// energy, quadratic in the rates, overflows while the state is still finite, so the summary
/// has a non-finite figure whatever the round-off: the rates grow by orders of magnitude a
/// step, every joint is revolute, so no coordinate grows with them (the thesis model's rail
/// does, and there the run could as well end on a singular articulated inertia, depending on
/// the last bits of the arithmetic).
fn diverging_scenario(dir: &Path) -> PathBuf {
    let model = Path::new("models/two_arm_spacecraft.toml")
        .canonicalize()
        .unwrap();
    let text = format!(
        "name = \"diverge\"\nmodel = {:?}\nduration = 20.0\n\n[initial]\n\
         gamma_dot = [2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2]\n\n[integrator]\nmethod = \"rk4\"\n\
         step = 2.0\n\n[log]\nrate = 0.5\n",
        model.to_str().unwrap()
    );
    let path = dir.join("diverge.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_diverging_run_writes_its_summary_with_the_non_finite_figures_named() {
    let dir = scratch("log-recovery", "diverge");
    let scenario = diverging_scenario(&dir);
    let log = dir.join("diverge.mcap");
    let out = smm(&[
        "run",
        scenario.to_str().unwrap(),
        "-q",
        "-o",
        log.to_str().unwrap(),
    ]);
    let stderr = text(&out.stderr);
    println!("{}{stderr}", text(&out.stdout));
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let read = read_log(&log).unwrap();
    assert!(read.complete());
    let s = read
        .summary
        .clone()
        .expect("the /summary of the failed run");
    println!("{s:?}");
    assert!(s.outcome.starts_with("failed"), "{}", s.outcome);
    assert!(
        s.non_finite
            .iter()
            .any(|f| f.starts_with("energy_drift = ")),
        "{:?}",
        s.non_finite
    );
    assert_eq!(s.energy_drift, None, "written as null");
    let raw: &Value = &read.topic("/summary")[0].1;
    assert!(raw["energy_drift"].is_null());
    // Every figure named non-finite is null in the message.
    for named in &s.non_finite {
        let key = named.split(" = ").next().unwrap();
        let key = key.split('[').next().unwrap();
        assert!(
            raw[key].is_null()
                || raw[key]
                    .as_array()
                    .is_some_and(|a| a.iter().any(Value::is_null)),
            "{named}: {}",
            raw[key]
        );
    }
    let out = smm(&["summary", log.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    assert!(text(&out.stdout).contains("not finite"));
}

#[test]
fn run_refuses_to_write_onto_its_inputs_or_an_existing_log() {
    let dir = scratch("log-recovery", "inputs");
    let model_text = std::fs::read_to_string("models/ur10e_rail.toml").unwrap();
    std::fs::write(dir.join("model.toml"), &model_text).unwrap();
    // tracking_cbf for 0.2 s, its model next to it.
    let scenario_text: String = std::fs::read_to_string("scenarios/tracking_cbf.toml")
        .unwrap()
        .lines()
        .map(|line| match line.split('=').next().map(str::trim) {
            Some("model") => "model = \"model.toml\"\n".to_string(),
            Some("duration") => "duration = 0.2\n".to_string(),
            _ => format!("{line}\n"),
        })
        .collect();
    let scenario = dir.join("s.toml");
    std::fs::write(&scenario, &scenario_text).unwrap();
    let s = scenario.to_str().unwrap();

    // Onto the scenario, the model (spelled another way): refused, exit 2, files intact.
    let sub = dir.join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    let model_other = sub.join("..").join("model.toml");
    for (target, what) in [
        (scenario.clone(), "scenario file"),
        (model_other, "model file"),
    ] {
        for force in [false, true] {
            let mut args = vec!["run", s, "-q", "-o", target.to_str().unwrap()];
            if force {
                args.push("--force");
            }
            let out = smm(&args);
            let stderr = text(&out.stderr);
            println!("{stderr}");
            assert_eq!(out.status.code(), Some(2), "{stderr}");
            assert!(stderr.contains(what), "{stderr}");
        }
    }
    assert_eq!(std::fs::read_to_string(&scenario).unwrap(), scenario_text);
    assert_eq!(
        std::fs::read_to_string(dir.join("model.toml")).unwrap(),
        model_text
    );

    // An existing log: refused without --force, replaced with it.
    let log = dir.join("run.mcap");
    std::fs::write(&log, b"an earlier log").unwrap();
    let l = log.to_str().unwrap();
    let out = smm(&["run", s, "-q", "-o", l]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--force"), "{stderr}");
    assert_eq!(std::fs::read(&log).unwrap(), b"an earlier log");
    let out = smm(&["run", s, "-q", "-o", l, "--force"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(read_log(&log).unwrap().complete());
    // No partial file is left behind.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_failed_run_keeps_the_earlier_log() {
    let dir = scratch("log-recovery", "keep");
    let scenario = diverging_scenario(&dir);
    let log = dir.join("diverge.mcap");
    std::fs::write(&log, b"an earlier log").unwrap();
    let out = smm(&[
        "run",
        scenario.to_str().unwrap(),
        "-q",
        "--force",
        "-o",
        log.to_str().unwrap(),
    ]);
    let stdout = text(&out.stdout);
    println!("{stdout}");
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert_eq!(std::fs::read(&log).unwrap(), b"an earlier log");
    let failed = dir.join("diverge.failed.mcap");
    assert!(
        stdout.contains(&format!("log: {}", failed.display())),
        "{stdout}"
    );
    let s = read_log(&failed).unwrap().summary.unwrap();
    assert!(s.outcome.starts_with("failed"));
}

#[test]
fn run_refuses_an_output_that_is_not_a_regular_file() {
    // The log is renamed onto its output at the end: a device there would be replaced.
    for target in ["/dev/null", "/dev/full"] {
        let out = smm(&[
            "run",
            "scenarios/tracking_pinv.toml",
            "-q",
            "--duration",
            "0.05",
            "--force",
            "-o",
            target,
        ]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("not a regular file"), "{stderr}");
    }
    assert!(!Path::new("/dev/null").is_file());
}

#[test]
fn a_full_disk_names_the_file_and_the_os_error() {
    let meta_model = model().0;
    let meta = LogMeta {
        scenario_name: "full",
        scenario_origin: "test",
        scenario_text: "",
        model: &meta_model,
        visuals: &[],
        smm_version: "0",
    };
    let err = McapLog::create(Path::new("/dev/full"), &meta, &[]).unwrap_err();
    println!("{err}");
    let message = err.to_string();
    assert!(message.contains("/dev/full"), "{message}");
    assert!(message.contains("No space left on device"), "{message}");
}

/// Simulated seconds of `tracking_cbf` for the tests that kill or interrupt it: ten times the scenario's 40 s,
/// so that a kill within their first 2.3 s of wall time lands mid-run (the 40 s take about 1.2 s
/// of wall time on a loaded 2-core machine).
const KILLED_RUN_DURATION: f64 = 400.0;

/// SIGKILL of a real `smm run scenarios/tracking_cbf.toml -o x.mcap` at 5 seeded instants: the
/// partial log it leaves is read back (`smm summary`, `read_log`) and recovered. The Python
/// test reads the same kind of logs with `pydq.read_mcap` and the official `mcap` package.
#[test]
fn sigkill_at_random_instants_leaves_a_readable_log() {
    let dir = scratch("log-recovery", "sigkill");
    let mut rng = SplitMix64::new(0xC0FF_EE12);
    let duration = KILLED_RUN_DURATION.to_string();
    for k in 0..5 {
        let delay = 0.2 + rng.unit() * 2.0;
        let log = dir.join(format!("x{k}.mcap"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_smm"))
            .args(["run", "scenarios/tracking_cbf.toml", "-q", "--duration"])
            .arg(&duration)
            .arg("-o")
            .arg(&log)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_secs_f64(delay));
        child.kill().unwrap(); // SIGKILL
        let status = child.wait().unwrap();
        if status.success() {
            println!("kill {k}: the run had completed");
            assert!(read_log(&log).unwrap().complete());
            continue;
        }
        let partial = dir.join(format!("x{k}.partial-{}.mcap", child.id()));
        assert!(!log.exists(), "a killed run renamed its log");
        let contents = read_log(&partial).expect("the killed run's log reads back");
        assert!(!contents.complete());
        let last = contents
            .topic("/joints")
            .last()
            .map_or(0.0, |(ns, _)| *ns as f64 * 1e-9);
        println!(
            "kill {k} after {delay:.3} s: last recovered message at {last:.2} s; {}",
            contents.cut.as_ref().unwrap()
        );
        let out = smm(&["summary", partial.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(0));
        assert!(text(&out.stdout).contains("incomplete log"));
        let fixed = dir.join(format!("x{k}.recovered.mcap"));
        recover(&partial, &fixed, false).expect("recovers");
        assert!(read_log(&fixed).unwrap().complete());
    }
}

/// The child of [`sigkill_loses_at_most_the_flush_budget`]: `tracking_cbf` logged as `smm run`
/// logs it ([`smm::run::simulate_logged`]), every log instant's t printed (and flushed) before
/// the sample goes to the log. Run by the parent only (`--ignored`), which sets
/// `SMM_KILL_CHILD` to the log path.
#[test]
#[ignore = "the child process of sigkill_loses_at_most_the_flush_budget"]
fn sigkill_child() {
    use std::io::Write;
    let out = std::env::var_os("SMM_KILL_CHILD").expect("SMM_KILL_CHILD: the log path");
    let mut scenario =
        smm::scenario::load_scenario(Path::new("scenarios/tracking_cbf.toml")).unwrap();
    scenario.set_duration(KILLED_RUN_DURATION).unwrap();
    let target = smm::run::LogTarget {
        path: Path::new(&out),
        replace: true,
        hint: "",
    };
    let interrupt = std::sync::atomic::AtomicBool::new(false);
    let mut stdout = std::io::stdout().lock();
    smm::run::simulate_logged(
        &scenario,
        Some(target),
        &interrupt,
        &mut |s| {
            writeln!(stdout, "t={}", s.t)
                .and_then(|()| stdout.flush())
                .map_err(|e| e.to_string())
        },
        &mut |_| {},
    )
    .unwrap();
}

/// SIGKILL at 8 seeded instants of `tracking_cbf` (run for [`KILLED_RUN_DURATION`]) logged as
/// `smm run` logs it: the simulated time between the last message recovered from the partial log
/// and the last instant the run reached (printed by the child before logging it) is at most what
/// the flush budget and the chunk size allow (`docs/mcap.md`).
#[test]
fn sigkill_loses_at_most_the_flush_budget() {
    use std::io::{BufRead, BufReader};
    let dir = scratch("log-recovery", "loss");
    let mut rng = SplitMix64::new(0xB0D6E7);
    let mut lost = Vec::new();
    for k in 0..8 {
        let log = dir.join(format!("k{k}.mcap"));
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "sigkill_child", "--ignored", "--nocapture"])
            .env("SMM_KILL_CHILD", &log)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdout = child.stdout.take().unwrap();
        let delay = Duration::from_secs_f64(0.3 + rng.unit() * 2.0);
        let reader = std::thread::spawn(move || {
            let mut last = f64::NAN;
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if let Some(t) = line.strip_prefix("t=") {
                    last = t.parse().unwrap();
                }
            }
            last
        });
        let start = Instant::now();
        std::thread::sleep(delay);
        child.kill().unwrap();
        let status = child.wait().unwrap();
        let reached = reader.join().unwrap();
        if status.success() {
            println!("kill {k}: completed before {:?}", start.elapsed());
            continue;
        }
        let partial = dir.join(format!("k{k}.partial-{}.mcap", child.id()));
        let contents = read_log(&partial).expect("readable");
        let last = contents
            .topic("/joints")
            .last()
            .map_or(0.0, |(ns, _)| *ns as f64 * 1e-9);
        let bytes = std::fs::metadata(&partial).unwrap().len();
        println!(
            "kill {k} after {delay:.2?}: reached t = {reached:.2} s, last recovered {last:.2} s, \
             lost {:.2} s of simulated time ({} of {bytes} bytes unreadable)",
            reached - last,
            contents.cut.as_ref().unwrap().unreadable
        );
        assert!(reached >= last);
        lost.push(reached - last);
    }
    let worst = lost.iter().copied().fold(0.0, f64::max);
    println!("lost [s]: {lost:.2?}; worst {worst:.2} s");
    assert!(!lost.is_empty(), "every run completed before its kill");
    // At most the open chunk (≤ 1 MiB of uncompressed JSON, ≈ 1.1 s of this log at 100 Hz,
    // every channel) and the samples not yet with the log thread (its batch being filled and
    // its queue: 100 samples, 1 s), however the machine's load delays the writer.
    assert!(worst <= 2.5, "lost {worst} s");
}

#[test]
fn an_interrupted_run_keeps_the_earlier_log_and_logs_next_to_it() {
    let dir = scratch("log-recovery", "interrupted");
    let log = dir.join("cbf.mcap");
    std::fs::write(&log, b"an earlier log").unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_smm"))
        .args([
            "run",
            "scenarios/tracking_cbf.toml",
            "-q",
            "--force",
            "--duration",
        ])
        .arg(KILLED_RUN_DURATION.to_string())
        .arg("-o")
        .arg(&log)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(600));
    binary::signal(child.id(), "INT");
    let out = child.wait_with_output().unwrap();
    let stdout = text(&out.stdout);
    println!("{stdout}");
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    assert_eq!(std::fs::read(&log).unwrap(), b"an earlier log");
    let next = dir.join("cbf.interrupted.mcap");
    assert!(
        stdout.contains(&format!("log: {}", next.display())),
        "{stdout}"
    );
    let read = read_log(&next).unwrap();
    assert!(read.complete());
    assert_eq!(read.summary.unwrap().outcome, "interrupted");
}

#[test]
fn the_default_output_is_replaced_by_a_completed_run() {
    // `smm run` without a scenario, from a folder that is not a checkout: the bundled scenario
    // of the source tree, all of its 40 s, logged to runs/tracking_cbf.mcap of the working
    // directory, replaced each time.
    let dir = scratch("log-recovery", "default");
    std::fs::create_dir_all(dir.join("runs")).unwrap();
    let log = dir.join("runs/tracking_cbf.mcap");
    std::fs::write(&log, b"an earlier log").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_smm"))
        .arg("run")
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("tracking_cbf"));
    let read = read_log(&log).unwrap();
    assert!(read.complete());
    let summary = read.summary.unwrap();
    assert_eq!(summary.outcome, "completed");
    assert_eq!(summary.scenario, "tracking_cbf");
    assert!(
        (summary.simulated_time - 40.0).abs() < 1e-9,
        "{}",
        summary.simulated_time
    );
}
