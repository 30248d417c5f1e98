//! `smm campaign`: a campaign file's runs, one CSV or Parquet row each, the same rows whatever the number
//! of threads; a refused run is a row with its error; bad campaign files are refused with
//! their message; an existing table is kept unless `--force`.

use std::path::Path;

use smm::campaign::{Cell, load_campaign, parse_campaign};

mod binary;

use binary::{scratch, smm, text};

/// A campaign of `count` 0.2 s runs of `tracking_cbf` with `parameters`, written into `dir`.
fn campaign_file(dir: &Path, count: usize, parameters: &str) -> String {
    let scenario = std::fs::canonicalize("scenarios/tracking_cbf.toml").unwrap();
    let text = format!(
        "scenario = {:?}\ncount = {count}\nseed = 5\n[set]\nduration = 0.2\n\"log.rate\" = 10\n[parameters]\n{parameters}",
        scenario.display().to_string()
    );
    let path = dir.join("c.toml");
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

/// The CSV's lines with the timing and worker columns blanked.
fn rows_without_timing(csv: &str) -> Vec<Vec<String>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let skip = ["wall_time", "real_time_factor", "worker"];
    lines
        .map(|l| {
            // The rows of these tests have no quoted commas.
            l.split(',')
                .zip(&header)
                .filter(|(_, h)| !skip.contains(h))
                .map(|(v, _)| v.to_owned())
                .collect()
        })
        .collect()
}

#[test]
fn the_rows_do_not_depend_on_the_threads() {
    let dir = scratch("campaign", "threads");
    let file = campaign_file(
        &dir,
        3,
        "\"control.tracker.allocation.barriers.w_T.condition.h_min\" = { distribution = \"log_uniform\", low = 1e-3, high = 1e-2 }\n\
         \"control.tracker.end_effector_gains.k\" = { distribution = \"grid\", values = [3.0, -1.0] }\n",
    );
    let mut tables = Vec::new();
    for jobs in ["1", "2"] {
        let out = dir.join(format!("rows{jobs}.csv"));
        let o = out.to_str().unwrap();
        let run = smm(&["campaign", &file, "-o", o, "--jobs", jobs, "--quiet"]);
        assert_eq!(run.status.code(), Some(0), "{}", text(&run.stderr));
        assert!(
            text(&run.stdout).contains("6 runs (3 completed)"),
            "{}",
            text(&run.stdout)
        );
        tables.push(std::fs::read_to_string(&out).unwrap());
    }
    let header = tables[0].lines().next().unwrap();
    for column in [
        "index,seed,duration,log.rate,control.tracker.allocation.barriers.w_T.condition.h_min,control.tracker.end_effector_gains.k,outcome,error",
        "manipulability_min",
        "barrier_min.w_T",
        "actuation_max.elbow",
        "worker",
    ] {
        assert!(header.contains(column), "{column} not in {header}");
    }
    let (one, two) = (
        rows_without_timing(&tables[0]),
        rows_without_timing(&tables[1]),
    );
    assert_eq!(one.len(), 6);
    assert_eq!(one, two);
    // The grid's second value is refused in every run that has it: rows with the message.
    let refused = tables[0]
        .lines()
        .filter(|l| l.contains(",refused,"))
        .count();
    assert_eq!(refused, 3);
    // The tracker refuses it when it is built: at `[control.tracker]`, with its own message.
    assert!(tables[0].contains(
        "`control.tracker`: end_effector_gains: tracking gains k, p, K̃ and the weight must be positive and finite"
    ));
    // The same table as Parquet (read back by pyarrow in crates/pydq/tests/test_campaign.py).
    let pq = dir.join("rows.parquet");
    let run = smm(&["campaign", &file, "-o", pq.to_str().unwrap(), "--quiet"]);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run.stderr));
    let bytes = std::fs::read(&pq).unwrap();
    assert!(bytes.starts_with(b"PAR1") && bytes.ends_with(b"PAR1"));
    // An existing table is kept.
    let o = dir.join("rows1.csv");
    let again = smm(&["campaign", &file, "-o", o.to_str().unwrap(), "--quiet"]);
    assert_eq!(again.status.code(), Some(2));
    assert!(
        text(&again.stderr).contains("--force"),
        "{}",
        text(&again.stderr)
    );
}

#[test]
fn the_bundled_campaign_reads_and_draws_within_its_bounds() {
    let c = load_campaign(Path::new("campaigns/w_t_margin.toml")).unwrap();
    let runs = c.runs();
    assert_eq!(runs.len(), 100);
    for r in &runs {
        let h = r.overrides[2].value.as_float().unwrap();
        assert!((1e-3..1e-2).contains(&h), "{h}");
        let center = r.overrides[3].value.as_array().unwrap();
        let z = center[2].as_float().unwrap();
        assert!((-0.13..-0.03).contains(&z), "{z}");
    }
    // Every run's overrides are accepted by the scenario.
    for r in runs.iter().take(5) {
        c.scenario.with_overrides(&r.overrides).unwrap();
    }
    // A run's row starts with its parameters.
    let row = smm::campaign::parameter_columns(&runs[0]);
    assert_eq!(row[0], ("index".to_owned(), Cell::Int(0)));
    assert_eq!(row[6].0, "control.end_effector_reference.center[1]");
}

#[test]
fn bad_campaign_files_are_refused() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let head = "scenario = \"scenarios/tracking_cbf.toml\"\n";
    for (text, needle) in [
        ("count = 2\n", "`scenario` must be the path"),
        (
            "scenario = \"scenarios/tracking_cbf.toml\"\ncount = 0\n",
            "`count` must be an integer ≥ 1",
        ),
        (
            "scenario = \"scenarios/tracking_cbf.toml\"\nruns = 3\n",
            "unknown key `runs`",
        ),
        (
            "scenario = \"nowhere.toml\"\n",
            "cannot read the scenario file",
        ),
        (
            &format!("{head}[set]\ncontrol.rat = 1\n"),
            "unknown field `rat`",
        ),
        (
            &format!("{head}[parameters]\nduration = 3\n"),
            "fixed values go in `[set]`",
        ),
        (
            &format!(
                "{head}[parameters]\nduration = {{ distribution = \"uniform\", low = 2, high = 1 }}\n"
            ),
            "`duration`: `low` must not exceed `high`",
        ),
    ] {
        let e = parse_campaign(text, "c.toml", root)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("c.toml: ") && e.contains(needle),
            "{text}: {e}"
        );
    }
    let out = smm(&["campaign", "campaigns/w_t_margin.toml", "-o", "rows.txt"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("`.csv` or `.parquet`"),
        "{}",
        text(&out.stderr)
    );
}

/// SIGINT stops the run under way and starts no other; every run still has its row.
#[test]
fn a_signal_stops_the_campaign_and_keeps_every_row() {
    let dir = scratch("campaign", "signal");
    let file = campaign_file(
        &dir,
        4,
        "\"control.tracker.allocation.barriers.w_T.condition.h_min\" = { distribution = \"uniform\", low = 1e-3, high = 1e-2 }\n",
    );
    // Runs long enough to be caught under way (300 s of simulated time, several seconds of wall
    // time; the signal stops the first).
    let long = std::fs::read_to_string(&file)
        .unwrap()
        .replace("duration = 0.2", "duration = 300.0");
    std::fs::write(&file, long).unwrap();
    let (out, logs) = (dir.join("rows.csv"), dir.join("logs"));
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_smm"))
        .args([
            "campaign",
            &file,
            "-o",
            out.to_str().unwrap(),
            "--jobs",
            "1",
            "--quiet",
        ])
        .arg("--log-dir")
        .arg(&logs)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The first run's log appears once the signal handlers are in place and it runs.
    let start = std::time::Instant::now();
    while std::fs::read_dir(&logs).map_or(true, |d| d.count() == 0) {
        assert!(start.elapsed().as_secs() < 60, "no run started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    binary::signal(child.id(), "INT");
    let result = child.wait_with_output().unwrap();
    assert_eq!(result.status.code(), Some(130), "{}", text(&result.stderr));
    let table = std::fs::read_to_string(&out).unwrap();
    let outcomes: Vec<&str> = table
        .lines()
        .skip(1)
        .map(|l| {
            if l.contains(",interrupted,") {
                "interrupted"
            } else if l.contains(",not run,") {
                "not run"
            } else {
                "other"
            }
        })
        .collect();
    assert_eq!(
        outcomes,
        ["interrupted", "not run", "not run", "not run"],
        "{table}"
    );
}
