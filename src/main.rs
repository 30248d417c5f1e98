//! `smm`: simulation and control of spacecraft-mounted manipulators, from the command line.
//!
//! - `smm run [SCENARIO.toml] [-o run.mcap [--force]] [--quiet] [--duration S] [--set KEY=VALUE]…`:
//!   simulates (with the scenario's values overridden by `--set`), logs to MCAP, prints the
//!   summary. Without `SCENARIO.toml`, the bundled default scenario
//!   (`scenarios/tracking_cbf.toml` of the working directory, else of the source tree it was
//!   built from: the thesis's circle with the recommended CLF-CBF-QP), logged to
//!   `runs/tracking_cbf.mcap` unless `-o` is given (a completed run replaces that log).
//! - `smm campaign CAMPAIGN.toml -o results.parquet|.csv [--jobs N] [--log-dir DIR]`: every run of a
//!   campaign (docs/campaigns.md) on the local cores, one row per run.
//! - `smm check FILE.toml`: validates a scenario or a model and prints its topology.
//! - `smm summary run.mcap`: the summary stored in a log (recomputed if the log was cut short).
//! - `smm recover CUT.mcap -o FIXED.mcap [--force]`: a log cut short rewritten into a finished one.
//! - `smm` alone prints the help.
//!
//! Exit codes: 0 done, 1 the run failed (diverged, a controller or log error, a full disk),
//! 2 bad input, 128 + the signal when a signal stopped the run (130 SIGINT, 143 SIGTERM, 129
//! SIGHUP; the log is finished and readable). A closed standard output (`smm … | head`) ends
//! the output quietly.

use std::fmt::Display;
use std::io::{ErrorKind, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use smm::log::{LogError, read_summary};
use smm::model_file::{PackagePath, load_model_with};
use smm::run::{LogTarget, simulate_logged};
use smm::scenario::{Override, load_scenario};
use smm::signals::Signals;
use smm::text::{count, rounded};
use smm::topology::describe;

#[derive(Parser)]
#[command(
    name = "smm",
    version,
    about = "Simulation and control of spacecraft-mounted manipulators"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Simulates a scenario, logs it to MCAP and prints its summary.
    Run {
        /// The scenario file (docs/scenarios.md); the bundled scenarios/tracking_cbf.toml if
        /// not given.
        scenario: Option<PathBuf>,
        /// The MCAP log to write (docs/mcap.md); none if not given, runs/tracking_cbf.mcap
        /// (replaced) for the bundled scenario.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// No progress bar.
        #[arg(short, long)]
        quiet: bool,
        /// Simulate this long [s] instead of the scenario's duration.
        #[arg(long, allow_hyphen_values = true)]
        duration: Option<f64>,
        /// Replace an existing file at `-o` (a completed run only; docs/mcap.md).
        #[arg(long)]
        force: bool,
        /// Override a value of the scenario by its dotted key, as a TOML value:
        /// `--set control.rate=500 --set
        /// control.tracker.allocation.barriers.w_T.condition.h_min=1e-2` (docs/scenarios.md).
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = Override::parse)]
        set: Vec<Override>,
    },
    /// Runs a campaign file's runs on the local cores and writes one row per run (CSV or
    /// Parquet).
    Campaign {
        /// The campaign file (docs/campaigns.md).
        campaign: PathBuf,
        /// The table to write: `.csv` or `.parquet`.
        #[arg(short, long)]
        output: PathBuf,
        /// Threads (default: the machine's cores).
        #[arg(short, long)]
        jobs: Option<usize>,
        /// Write each run's MCAP log into this folder (`run_00000.mcap`, …).
        #[arg(long)]
        log_dir: Option<PathBuf>,
        /// No progress bar.
        #[arg(short, long)]
        quiet: bool,
        /// Replace an existing file at `-o`.
        #[arg(long)]
        force: bool,
    },
    /// Validates a scenario or a model file and prints its topology.
    Check {
        /// A scenario or a model file (a model TOML or a URDF).
        file: PathBuf,
        /// A directory where a URDF's `package://NAME/...` meshes are looked up (as
        /// DIR/NAME/...), before those of SMM_PACKAGE_PATH; may be repeated.
        #[arg(long, value_name = "DIR")]
        package_path: Vec<PathBuf>,
    },
    /// Writes a model (a model TOML or a URDF) as a URDF whose root link is the free-floating
    /// base (docs/models.md, "Export").
    Export {
        /// The model file.
        model: PathBuf,
        /// The URDF to write.
        #[arg(short, long)]
        output: PathBuf,
        /// Replace an existing file at `-o`.
        #[arg(long)]
        force: bool,
    },
    /// Prints the summary stored in a run's MCAP log (recomputed if the log was cut short).
    Summary {
        /// The log.
        log: PathBuf,
    },
    /// Rewrites a log cut short (a killed run, a full disk) into a finished, indexed MCAP file.
    Recover {
        /// The log cut short.
        log: PathBuf,
        /// The file to write.
        #[arg(short, long)]
        output: PathBuf,
        /// Replace an existing file at `-o`.
        #[arg(long)]
        force: bool,
    },
}

/// A failure, with the exit code it maps to.
struct Failure {
    code: u8,
    message: String,
}

fn bad_input(message: impl ToString) -> Failure {
    Failure {
        code: 2,
        message: message.to_string(),
    }
}

fn failed(message: impl ToString) -> Failure {
    Failure {
        code: 1,
        message: message.to_string(),
    }
}

/// Writes `text` to standard output. A closed pipe (`smm … | head`) is not an error: the rest
/// of the output is dropped quietly. Any other error (a full disk) is a failure.
fn print(text: impl Display) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match write!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() != ErrorKind::BrokenPipe => {
            Err(failed(format!("writing to standard output: {e}")))
        }
        _ => Ok(()),
    }
}

fn main() -> ExitCode {
    // `smm --version`: this crate's version and those of the crates it is built from.
    let long_version = format!(
        "{}\ndq           {}\nsmm-dynamics {}\nsmm-control  {}",
        env!("CARGO_PKG_VERSION"),
        dq::VERSION,
        smm_dynamics::VERSION,
        smm_control::VERSION
    );
    let mut command = Cli::command().long_version(String::leak(long_version) as &str);
    let matches = command.get_matches_mut();
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let result = match cli.command {
        Some(Command::Run {
            scenario,
            output,
            quiet,
            duration,
            force,
            set,
        }) => {
            let how = How {
                force,
                quiet,
                duration,
                set,
            };
            match scenario {
                Some(scenario) => run(&scenario, output.as_deref(), &how),
                None => run_bundled(output.as_deref(), how),
            }
        }
        Some(Command::Campaign {
            campaign,
            output,
            jobs,
            log_dir,
            quiet,
            force,
        }) => run_campaign(&campaign, &output, jobs, log_dir.as_deref(), quiet, force),
        Some(Command::Check { file, package_path }) => check(&file, &package_path),
        Some(Command::Export {
            model,
            output,
            force,
        }) => export(&model, &output, force),
        Some(Command::Summary { log }) => summary(&log),
        Some(Command::Recover { log, output, force }) => recover(&log, &output, force),
        // `smm` alone: the help, on standard output, as `smm --help` prints it.
        None => print(command.render_long_help()).map(|()| 0),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            // Nothing is left to tell if standard error cannot be written.
            let _ = writeln!(std::io::stderr(), "error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

/// `smm run` without a scenario: the bundled one (in the working directory, a checkout, else
/// where the binary was built from), logged to `output` or else to `runs/tracking_cbf.mcap`,
/// which a completed run replaces.
fn run_bundled(output: Option<&Path>, how: How) -> Result<u8, Failure> {
    let bundled = Path::new("scenarios/tracking_cbf.toml");
    let scenario = if bundled.exists() {
        bundled.to_path_buf()
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(bundled)
    };
    match output {
        Some(output) => run(&scenario, Some(output), &how),
        None => {
            std::fs::create_dir_all("runs").map_err(|e| failed(format!("runs/: {e}")))?;
            let output = Path::new("runs/tracking_cbf.mcap");
            run(&scenario, Some(output), &How { force: true, ..how })
        }
    }
}

/// How `smm run` runs: its options but the scenario and the log.
struct How {
    /// `--force`.
    force: bool,
    /// `--quiet`.
    quiet: bool,
    /// `--duration`.
    duration: Option<f64>,
    /// `--set`, in order.
    set: Vec<Override>,
}

/// `smm run`: 0 when the run completed, 128 + the signal when one stopped it.
fn run(path: &Path, output: Option<&Path>, how: &How) -> Result<u8, Failure> {
    let &How {
        force,
        quiet,
        duration,
        ..
    } = how;
    let scenario = load_scenario(path).map_err(bad_input)?;
    let mut scenario = scenario.with_overrides(&how.set).map_err(bad_input)?;
    if let Some(d) = duration {
        scenario
            .set_duration(d)
            .map_err(|e| bad_input(format!("--{e}")))?;
    }
    let signals = Signals::install().map_err(|e| failed(format!("signal handlers: {e}")))?;
    // Drawn on standard error, so only when standard error is a terminal.
    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{spinner} {msg} [{bar:40}] {percent:>3}% {elapsed_precise} (ETA {eta})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(scenario.name.clone());
        bar
    };
    let target = output.map(|path| LogTarget {
        path,
        replace: force,
        hint: "pass --force to replace it",
    });
    let logged = simulate_logged(
        &scenario,
        target,
        signals.flag(),
        &mut |_| Ok(()),
        &mut |fraction| bar.set_position((fraction * 1000.0) as u64),
    )
    .map_err(|e| match e {
        LogError::Output { .. } => bad_input(e),
        e => failed(e),
    })?;
    let out = logged.output;
    bar.finish_and_clear();
    if let Some(p) = &logged.log {
        print(format_args!("log: {}\n", p.display()))?;
    }
    print(out.summary.table())?;
    match out.error {
        Some(e) => Err(failed(e)),
        None if out.summary.outcome == "interrupted" => Ok(signals.exit_code().unwrap_or(130)),
        None => Ok(0),
    }
}

/// `smm campaign`: every run of the campaign, one row each, written to `output` (exit 0 even
/// if some runs failed: their rows say so). A signal stops the runs under way and starts no
/// other; the table is still written (exit 128 + the signal).
fn run_campaign(
    path: &Path,
    output: &Path,
    jobs: Option<usize>,
    log_dir: Option<&Path>,
    quiet: bool,
    force: bool,
) -> Result<u8, Failure> {
    let campaign = smm::campaign::load_campaign(path).map_err(bad_input)?;
    let parquet = match output.extension().and_then(|e| e.to_str()) {
        Some("csv") => false,
        Some("parquet") => true,
        _ => {
            return Err(bad_input(format!(
                "{}: the table is written as CSV or Parquet: name it `.csv` or `.parquet`",
                output.display()
            )));
        }
    };
    if output.exists() && !force {
        return Err(bad_input(format!(
            "{}: the file exists; pass --force to replace it",
            output.display()
        )));
    }
    if let Some(dir) = log_dir {
        std::fs::create_dir_all(dir).map_err(|e| bad_input(format!("{}: {e}", dir.display())))?;
    }
    let runs = campaign.runs();
    let signals = Signals::install().map_err(|e| failed(format!("signal handlers: {e}")))?;
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar =
            ProgressBar::with_draw_target(Some(runs.len() as u64), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} runs {elapsed_precise} (ETA {eta})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(campaign.scenario.name.clone());
        bar
    };
    let rows = smm::campaign::run_local(
        &campaign.scenario,
        &runs,
        jobs,
        log_dir,
        signals.flag(),
        &|n| bar.set_position(n as u64),
    );
    bar.finish_and_clear();
    let mut bytes = Vec::new();
    let written = if parquet {
        smm::campaign::table::write_parquet(&rows, &mut bytes).map_err(|e| e.to_string())
    } else {
        smm::campaign::table::write_csv(&rows, &mut bytes).map_err(|e| e.to_string())
    };
    written
        .and_then(|()| std::fs::write(output, bytes).map_err(|e| e.to_string()))
        .map_err(|e| failed(format!("{}: {e}", output.display())))?;
    let completed = rows
        .iter()
        .filter(|r| {
            r.iter().any(|(n, c)| {
                n == "outcome" && *c == smm::campaign::Cell::Text(Some("completed".into()))
            })
        })
        .count();
    print(format_args!(
        "{}: {} runs ({completed} completed) on {jobs} threads\n",
        output.display(),
        rows.len()
    ))?;
    Ok(signals.exit_code().unwrap_or(0))
}

/// `smm check`: a URDF, or a model file with `[[body]]` tables; anything else is read as a
/// scenario. A model's warnings go to standard error.
fn check(path: &Path, package_path: &[PathBuf]) -> Result<u8, Failure> {
    let text =
        std::fs::read_to_string(path).map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
    if smm::model_file::is_urdf(path, &text) || smm::model_file::is_model(&text) {
        let packages = PackagePath::from_env().with(package_path);
        let file = load_model_with(path, &packages).map_err(bad_input)?;
        for warning in &file.warnings {
            eprintln!("warning: {warning}");
        }
        print(format_args!("model `{}`: valid\n", file.name))?;
        print(describe(&file.model))?;
    } else {
        let s = load_scenario(path).map_err(bad_input)?;
        let mut text = format!("scenario `{}`: valid\n", s.name);
        text += &format!(
            "  duration {} s, {}\n",
            rounded(s.duration),
            integrator_name(&s.integrator)
        );
        text += &match &s.control {
            Some(c) => format!(
                "  control at {} Hz: {}\n",
                rounded(c.rate),
                controller_name(&c.controller)
            ),
            None => "  no control (free response)\n".to_owned(),
        };
        text += &format!(
            "  {}, log at {} Hz\n",
            count(s.disturbances.len(), "disturbance", "disturbances"),
            rounded(s.log.rate)
        );
        let e = s.estimate();
        let control_steps = match s.control {
            Some(_) => format!(", {:.3e} control steps", e.control_steps),
            None => String::new(),
        };
        text += &format!(
            "  estimated: {}{:.3e} integration steps (limit {:.3e}){control_steps}, {:.3e} log \
             messages (limit {:.3e})\n",
            if e.steps_exact { "" } else { "at least " },
            e.steps,
            s.limits.steps,
            e.log_messages,
            s.limits.log_messages
        );
        text += &format!("model `{}`:\n", s.model.name);
        text += &describe(&s.model.model);
        print(text)?;
    }
    Ok(0)
}

/// The integrator and its settings, in words.
fn integrator_name(i: &smm::scenario::Integrator) -> String {
    use smm::scenario::Integrator;
    match i {
        Integrator::Rk4 { step } => format!("RK4 with a fixed step of {} s", rounded(*step)),
        Integrator::DormandPrince { rtol, atol } => format!(
            "Dormand–Prince 5(4), adaptive, rtol {}, atol {}",
            rounded(*rtol),
            rounded(*atol)
        ),
    }
}

/// The controller and its allocation, in words.
fn controller_name(c: &smm::scenario::Controller) -> String {
    use smm::scenario::Controller;
    use smm_control::settings::AllocationSettings as Allocation;
    let allocation = |a: &Allocation| match a {
        Allocation::Pseudoinverse => "pseudoinverse".to_owned(),
        Allocation::Sda { .. } => "SDA".to_owned(),
        Allocation::Qp(qp) => {
            format!(
                "CLF-CBF-QP with {}",
                count(qp.barriers.len(), "barrier", "barriers")
            )
        }
    };
    match c {
        Controller::JointStabilization { .. } => "joint stabilization".into(),
        Controller::Tracking(t) => format!("pose tracking, {}", allocation(&t.tracker.allocation)),
        Controller::RelocateAndTrack { tracking, .. } => {
            format!(
                "relocate and track, {}",
                allocation(&tracking.tracker.allocation)
            )
        }
    }
}

/// `smm summary`: the summary a log holds, or for a log cut short, that it is incomplete and
/// the summary recomputed from what was recovered (exit 0 either way).
fn summary(path: &Path) -> Result<u8, Failure> {
    let (contents, summary, _) = read_summary(path).map_err(bad_input)?;
    if let Some(cut) = &contents.cut {
        print(format_args!("{}: incomplete log: {cut}\n", path.display()))?;
    }
    print(summary.table())?;
    Ok(0)
}

/// `smm recover`: the log rewritten into a finished file; what was recovered.
/// `smm export`: the model at `path` written to `output` as URDF (not over an existing file
/// unless `force`).
fn export(path: &Path, output: &Path, force: bool) -> Result<u8, Failure> {
    let file = smm::model_file::load_model(path).map_err(bad_input)?;
    if output.exists() && !force {
        return Err(bad_input(format!(
            "{}: exists; pass --force to replace it",
            output.display()
        )));
    }
    std::fs::write(output, smm::model_file::to_urdf(&file))
        .map_err(|e| failed(format!("{}: {e}", output.display())))?;
    print(format_args!(
        "model `{}` written to {} ({} links, {} moving joints)\n",
        file.name,
        output.display(),
        file.model.n_bodies(),
        file.model.n_joints()
    ))?;
    Ok(0)
}

fn recover(log: &Path, output: &Path, force: bool) -> Result<u8, Failure> {
    let r = smm::log::recover(log, output, force).map_err(|e| match e {
        LogError::Output { .. } | LogError::Unreadable { .. } | LogError::Io { .. } => bad_input(e),
        e => failed(e),
    })?;
    print(r.report(log, output))?;
    Ok(0)
}
