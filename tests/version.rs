//! `smm --version` reports the version of every crate the binary is built from.

use std::process::Command;

#[test]
fn binary_reports_crate_versions() {
    let out = Command::new(env!("CARGO_BIN_EXE_smm"))
        .arg("--version")
        .output()
        .expect("the smm binary runs");
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("UTF-8 output");
    let first = text.lines().next().unwrap_or_default();
    assert_eq!(first, format!("smm {}", env!("CARGO_PKG_VERSION")));
    for (name, version) in [
        ("dq", dq::VERSION),
        ("smm-dynamics", smm_dynamics::VERSION),
        ("smm-control", smm_control::VERSION),
    ] {
        assert!(
            text.lines()
                .any(|l| l.split_whitespace().eq([name, version])),
            "no line `{name} {version}` in:\n{text}"
        );
    }
}
