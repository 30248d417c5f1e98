//! The `smm` binary: alone it prints its help; bad input gives a located message and a
//! non-zero exit code, never a panic; `check` prints the topology in plain, rounded words;
//! `run` writes a log that `summary` reads back; the summary's labels say whose figure and
//! which unit; Ctrl-C (SIGINT) leaves a finished, readable log.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use smm::log::read_log;
use smm::model_file::load_model;
use smm::summary::Summary;

mod binary;

use binary::{position, position_after, scenario_copy, scratch, smm, text};

/// `scenarios/SCENARIO` with `from` replaced by `to`, copied into `dir`: its path.
fn edited(dir: &Path, scenario: &str, from: &str, to: &str) -> String {
    let name = scenario.trim_end_matches(".toml");
    let path = scenario_copy(dir, name, &[(from, to)], "");
    path.to_string_lossy().into_owned()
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

#[test]
fn smm_alone_prints_its_help_and_writes_nothing() {
    let dir = scratch("cli", "alone");
    let out = Command::new(env!("CARGO_BIN_EXE_smm"))
        .current_dir(&dir)
        .output()
        .unwrap();
    let stdout = text(&out.stdout);
    println!("{stdout}");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(stdout.contains("Usage: smm"), "{stdout}");
    for command in ["run", "check", "summary", "recover"] {
        assert!(
            stdout.lines().any(|l| l.trim_start().starts_with(command)),
            "`{command}` not listed in: {stdout}"
        );
    }
    let written: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert!(written.is_empty(), "{written:?}");
}

#[test]
fn bad_input_is_refused_with_a_located_message() {
    let dir = scratch("cli", "bad");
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

/// The number of significant digits `number` is written with (`1.022e12`: 4, `0.615`: 3).
fn significant_digits(number: &str) -> usize {
    let mantissa = number.split('e').next().unwrap();
    mantissa
        .chars()
        .filter(char::is_ascii_digit)
        .skip_while(|&c| c == '0')
        .count()
}

#[test]
fn check_prints_plain_rounded_words() {
    let mut files: Vec<_> = ["models", "scenarios"]
        .iter()
        .flat_map(|dir| std::fs::read_dir(dir).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let mut singular = Vec::new();
    for file in &files {
        let out = smm(&["check", &file.to_string_lossy()]);
        let stdout = text(&out.stdout);
        println!("{stdout}");
        assert!(out.status.success(), "{}", text(&out.stderr));
        // No Rust debug text (`Rk4 { step: 0.001 }`, `Prismatic`) and no `(s)` for a plural.
        for debug in [
            "{",
            "}",
            "Rk4",
            "DormandPrince",
            "Prismatic",
            "Revolute",
            "(s)",
        ] {
            assert!(
                !stdout.contains(debug),
                "{}: `{debug}` in {stdout}",
                file.display()
            );
        }
        // A count of one takes the singular.
        for noun in ["bodies", "joints", "branches", "disturbances", "barriers"] {
            assert!(!stdout.contains(&format!(" 1 {noun}")), "{stdout}");
            assert!(!stdout.starts_with(&format!("1 {noun}")), "{stdout}");
        }
        singular.extend(
            ["1 branch", "1 disturbance"]
                .into_iter()
                .filter(|s| stdout.contains(&format!("{s};")) || stdout.contains(&format!("{s},"))),
        );
        // Every mass to at most 4 significant digits, the total within rounding of the model's.
        let masses: Vec<&str> = stdout
            .lines()
            .filter_map(|l| l.strip_suffix(" kg"))
            .map(|l| l.rsplit(' ').next().unwrap())
            .collect();
        assert!(!masses.is_empty(), "{stdout}");
        for mass in &masses {
            assert!(significant_digits(mass) <= 4, "{mass} kg in {stdout}");
        }
        let model = if stdout.starts_with("model") {
            load_model(file).unwrap().model
        } else {
            smm::scenario::load_scenario(file).unwrap().model.model
        };
        let total: f64 = masses[0].parse().unwrap();
        let exact = model.total_mass();
        assert!(
            (total - exact).abs() <= 5e-4 * exact,
            "total {total} kg printed for {exact} kg"
        );
    }
    // The bundled files do have a single branch and a single disturbance somewhere.
    assert!(singular.contains(&"1 branch"), "{singular:?}");
    assert!(singular.contains(&"1 disturbance"), "{singular:?}");
}

#[test]
fn summary_labels_say_whose_figure_and_which_unit() {
    let summary = Summary {
        scenario: "s".into(),
        outcome: "completed".into(),
        position_error_max: Some(0.25),
        position_error_final: Some(0.125),
        attitude_error_max: Some(0.5),
        attitude_error_final: Some(0.0625),
        manipulability_min: Some(0.3),
        actuation_max: vec![1.5, 2.5, 3.5],
        ..Summary::default()
    };
    let table = summary.table();
    println!("{table}");
    let row = |value: &str| {
        table
            .lines()
            .find(|l| l.ends_with(value))
            .unwrap_or_else(|| panic!("no row ending `{value}` in {table}"))
    };
    for (value, unit) in [
        ("0.25", "m"),
        ("0.125", "m"),
        ("0.5", "rad"),
        ("0.0625", "rad"),
    ] {
        let line = row(&format!("{value} {unit}"));
        assert!(line.contains("end effector"), "{line}");
    }
    // Actuation is listed per joint coordinate Γ[i], with its units.
    let line = row("Γ[0] 1.5, Γ[1] 2.5, Γ[2] 3.5");
    assert!(
        line.contains("coordinate") && !line.contains("joint "),
        "{line}"
    );
    assert!(line.contains("[N·m or N]"), "{line}");
}

#[test]
fn run_logs_and_summary_reads_it_back() {
    let dir = scratch("cli", "run");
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
    let dir = scratch("cli", "sigint");
    let log = dir.join("interrupted.mcap");
    let child = Command::new(env!("CARGO_BIN_EXE_smm"))
        // 400 s of simulated time (≈ 12 s of wall time): the interrupt lands mid-run.
        .args([
            "run",
            "scenarios/tracking_cbf.toml",
            "--quiet",
            "--duration",
            "400",
            "-o",
        ])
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
    binary::signal(child.id(), "INT");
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
    assert!(summary.simulated_time > 0.0 && summary.simulated_time < 400.0);
}

#[test]
fn a_diverging_run_fails_with_a_finished_log() {
    // The faithful thesis QP breaks down near t = 4.9 s (tests/circle_tracking.rs).
    let dir = scratch("cli", "diverge");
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
