//! `smm`: simulation and control of spacecraft-mounted manipulators.
//!
//! Until the scenario runner lands, the binary reports the versions of the crates it is built
//! from and runs the thesis's free-response experiment (Sec. 5.3.2) on the bundled UR10e model.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use smm::free_response::{TABLE_5_10, TABLE_5_11, free_response, thesis_state};
use smm::model_file::load_model;

fn main() -> ExitCode {
    println!("smm {}", env!("CARGO_PKG_VERSION"));
    println!("  dq           {}", dq::VERSION);
    println!("  smm-dynamics {}", smm_dynamics::VERSION);
    println!("  smm-control  {}", smm_control::VERSION);
    match run_free_response() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// The free response of Tables 5.10 and 5.11 over 20 s, with what it conserved.
fn run_free_response() -> Result<(), String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/ur10e_rail.toml");
    let file = load_model(&path).map_err(|e| e.to_string())?;
    let gamma0 = file
        .reference_gamma
        .ok_or_else(|| format!("{}: no [reference] configuration", path.display()))?;
    let duration = 20.0;
    println!(
        "\nFree response of {} (thesis Sec. 5.3.2): {duration} s, Dormand-Prince, rtol 1e-12",
        file.name
    );
    println!(
        "{:<12} {:>12} {:>10} {:>10} {:>12} {:>10} {:>7} {:>8}",
        "rates", "E0 [J]", "|dE|/E0", "|dH|/|H0|", "CoM off [m]", "residual", "steps", "wall [s]"
    );
    for (name, rates) in [("Table 5.10", TABLE_5_10), ("Table 5.11", TABLE_5_11)] {
        let start = Instant::now();
        let state = thesis_state(&file.model, gamma0.as_slice(), &rates);
        let r = free_response(&file.model, state, duration).map_err(|e| e.to_string())?;
        println!(
            "{name:<12} {:>12.9} {:>10.1e} {:>10.1e} {:>12.1e} {:>10.1e} {:>7} {:>8.2}",
            r.energy,
            r.energy_drift,
            r.momentum_drift,
            r.com_off_line,
            r.max_residual,
            r.stats.accepted,
            start.elapsed().as_secs_f64()
        );
    }
    println!("(the thesis reports an energy variation \"in the order of 10^-5\")");
    Ok(())
}
