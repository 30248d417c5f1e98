//! What the tests that drive the `smm` binary share: running it, scratch folders, edited copies
//! of the bundled scenarios, and the `file:line:column` of a piece of text.
#![allow(dead_code)] // each test binary uses a different part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `smm <args>`, run to its end.
pub fn smm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_smm"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Bytes as text, lossily.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A fresh folder for one test's files, named after the test binary's `group` and the `test`.
pub fn scratch(group: &str, test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smm-{group}-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `scenarios/NAME.toml` with each `(from, to)` of `edits` replaced (each must occur) and
/// `extra` appended, written into `dir` with its model path made absolute.
pub fn scenario_copy(dir: &Path, name: &str, edits: &[(&str, &str)], extra: &str) -> PathBuf {
    let mut text = std::fs::read_to_string(format!("scenarios/{name}.toml")).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "`{from}` not in {name}");
        text = text.replace(from, to);
    }
    let models = std::fs::canonicalize("models").unwrap();
    text = text.replace("../models/", &format!("{}/", models.display()));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text + extra).unwrap();
    path
}

/// `path:line:column` (1-based) of the first `needle` in `path`'s text.
pub fn position(path: &str, needle: &str) -> String {
    position_after(path, needle, 0)
}

/// `path:line:column` of the character `skip` bytes after the first `needle`.
pub fn position_after(path: &str, needle: &str, skip: usize) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let offset = text.find(needle).unwrap() + skip;
    let line = text[..offset].matches('\n').count() + 1;
    let column = text[..offset].rsplit('\n').next().unwrap().chars().count() + 1;
    format!("{path}:{line}:{column}")
}

/// Sends `signal` (`INT`, `TERM`, `KILL`, …) to the process `pid`.
pub fn signal(pid: u32, signal: &str) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &pid.to_string()])
        .status()
        .unwrap();
    assert!(status.success(), "kill -{signal} {pid}");
}
