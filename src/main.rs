//! `smm`: simulation and control of spacecraft-mounted manipulators.
//!
//! Until the scenario runner lands, the binary reports the versions of the crates it is built
//! from.

fn main() {
    println!("smm {}", env!("CARGO_PKG_VERSION"));
    println!("  dq           {}", dq::VERSION);
    println!("  smm-dynamics {}", smm_dynamics::VERSION);
    println!("  smm-control  {}", smm_control::VERSION);
}
