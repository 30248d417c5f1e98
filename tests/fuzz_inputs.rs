//! A seeded, bounded mutation fuzzer over the bundled models (`models/*.toml`), the vendored
//! URDFs (`models/example-robot-data/*.urdf`) and scenarios (`scenarios/*.toml`): byte flips, line deletions and duplications, numbers replaced by
//! extreme or ill-typed values, renamed keys, tables swapped with arrays. Each mutated file is
//! read as `smm check` reads it (a URDF by its name, a model if [`smm::model_file::is_model`]
//! says so, else a scenario, never run), in-process under `catch_unwind` on a worker thread with a hang guard;
//! a sample also goes through the `smm check` binary. Every input must be accepted or refused
//! with a message that starts with `file:line:column` inside the file (a file that is not
//! UTF-8 is refused with a message saying so); no panic, no hang.
//!
//! `SMM_FUZZ_CASES` sets the number of inputs (default 2000), `SMM_FUZZ_SEED` the seed. The
//! counts are printed at the end (`cargo test --test fuzz_inputs -- --nocapture`).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use smm::model_file::{PackagePath, is_model, load_model, parse_model, parse_urdf};
use smm::scenario::{load_scenario, parse_scenario};
use smm_testkit::SplitMix64;

/// The hang guard per input: generous, the machine is shared (a parse takes milliseconds).
const HANG_GUARD: Duration = Duration::from_secs(5);

/// One binary run per this many inputs.
const BINARY_EVERY: usize = 50;

/// Values a number is replaced with: the extremes, the non-finite, overflows, other types.
const VALUES: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e400",
    "-1e400",
    "nan",
    "inf",
    "-inf",
    "5e-324",
    "123456789012345678901234",
    "-9223372036854775809",
    "18446744073709551616",
    "\"text\"",
    "true",
    "[]",
    "[1e308, 1e308, 1e308]",
    "{}",
    "{ a = 1 }",
    "1979-05-27T07:32:00Z",
    "07:32:00",
    "1e6",
    "1e15",
    "1e-15",
    "0x7fffffffffffffff",
];

/// Characters a byte is replaced with (besides a random byte, which may break UTF-8).
const BYTES: &[u8] = b"[]{}\"'=,.#\n -+0123456789eE_ax";

/// One bundled file: its path relative to the repository, its kind and its text.
struct Original {
    origin: String,
    text: String,
}

/// How an input fared.
enum Outcome {
    Accepted,
    /// Refused with a located message.
    Refused,
    /// Refused because the bytes are not UTF-8, saying so.
    NotUtf8,
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn originals() -> Vec<Original> {
    let mut files = Vec::new();
    for (dir, ext) in [
        ("models", "toml"),
        ("models/example-robot-data", "urdf"),
        ("scenarios", "toml"),
        ("tests/urdfs", "urdf"),
        ("tests/urdfs/bad", "urdf"),
        ("tests/urdfs/warn", "urdf"),
    ] {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == ext))
            .collect();
        paths.sort();
        for path in paths {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            files.push(Original {
                origin: format!("{dir}/{name}"),
                text: std::fs::read_to_string(&path).unwrap(),
            });
        }
    }
    assert!(files.len() >= 10, "the bundled files are missing");
    files
}

fn pick(rng: &mut SplitMix64, n: usize) -> usize {
    (rng.next_u64() % n as u64) as usize
}

/// The byte spans of the numbers written as values (after `=`, `[` or `,`).
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let starts = (text[i].is_ascii_digit() || text[i] == b'-' || text[i] == b'+')
            && text[..i]
                .iter()
                .rev()
                .find(|c| **c != b' ')
                .is_some_and(|c| matches!(c, b'=' | b'[' | b','));
        if starts {
            let end = (i + 1..text.len())
                .find(|&j| !(text[j].is_ascii_alphanumeric() || b".+-_".contains(&text[j])))
                .unwrap_or(text.len());
            spans.push((i, end));
            i = end;
        } else {
            i += 1;
        }
    }
    spans
}

/// The byte spans of the lines of `text` (without their `\n`).
fn lines(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut start = 0;
    for (i, &c) in text.iter().enumerate() {
        if c == b'\n' {
            spans.push((start, i));
            start = i + 1;
        }
    }
    if start < text.len() {
        spans.push((start, text.len()));
    }
    spans
}

/// The byte span of the key of a `key = value` line, if `line` is one.
fn key_of(text: &[u8], (start, end): (usize, usize)) -> Option<(usize, usize)> {
    let line = &text[start..end];
    let lead = line.iter().take_while(|c| **c == b' ').count();
    let len = line[lead..]
        .iter()
        .take_while(|c| c.is_ascii_alphanumeric() || **c == b'_')
        .count();
    let rest = &line[lead + len..];
    (len > 0 && rest.iter().find(|c| **c != b' ') == Some(&b'='))
        .then_some((start + lead, start + lead + len))
}

/// `text` with one random mutation applied.
fn mutate(text: &mut Vec<u8>, rng: &mut SplitMix64) {
    let all_lines = lines(text);
    let line = |rng: &mut SplitMix64| all_lines[pick(rng, all_lines.len().max(1))];
    match pick(rng, 8) {
        // A byte replaced: by a TOML-significant character, or by any byte.
        0 if !text.is_empty() => {
            let at = pick(rng, text.len());
            text[at] = if pick(rng, 8) == 0 {
                rng.next_u64() as u8
            } else {
                BYTES[pick(rng, BYTES.len())]
            };
        }
        1 if !all_lines.is_empty() => {
            let (start, end) = line(rng);
            text.drain(start..(end + 1).min(text.len()));
        }
        2 if !all_lines.is_empty() => {
            let (start, end) = line(rng);
            let copy: Vec<u8> = text[start..end].iter().copied().chain([b'\n']).collect();
            let (at, _) = line(rng);
            text.splice(at..at, copy);
        }
        // A number replaced by an extreme or ill-typed value.
        3 | 4 => {
            let spans = numbers(text);
            if !spans.is_empty() {
                let (start, end) = spans[pick(rng, spans.len())];
                let value = VALUES[pick(rng, VALUES.len())].as_bytes().to_vec();
                text.splice(start..end, value);
            }
        }
        // A key renamed: to an unknown one, or to another key of the file.
        5 => {
            let keys: Vec<(usize, usize)> =
                all_lines.iter().filter_map(|&l| key_of(text, l)).collect();
            if !keys.is_empty() {
                let (start, end) = keys[pick(rng, keys.len())];
                let new: Vec<u8> = if pick(rng, 2) == 0 {
                    [&text[start..end], b"_x"].concat()
                } else {
                    let (s, e) = keys[pick(rng, keys.len())];
                    text[s..e].to_vec()
                };
                text.splice(start..end, new);
            }
        }
        // A table header turned into an array of tables, or back; or a value into an array
        // or an inline table. (An earlier mutation may have left no line at all.)
        6 | 7 if !all_lines.is_empty() => {
            let (start, end) = line(rng);
            let content = text[start..end].to_vec();
            let new = if content.starts_with(b"[[") {
                content[1..content.len() - 1].to_vec()
            } else if content.starts_with(b"[") {
                [b"[", &content[..], b"]"].concat()
            } else if let Some(eq) = content.iter().position(|c| *c == b'=') {
                let value = &content[eq + 1..];
                match pick(rng, 3) {
                    0 => [&content[..=eq], b" [", value, b"]"].concat(),
                    1 => [&content[..=eq], b" { v = ", value, b" }"].concat(),
                    _ => {
                        // The first element of an array, unwrapped.
                        let inner = value
                            .iter()
                            .position(|c| *c == b'[')
                            .map(|k| &value[k + 1..]);
                        match inner {
                            Some(inner) => [&content[..=eq], b" ", inner].concat(),
                            None => content.clone(),
                        }
                    }
                }
            } else {
                content.clone()
            };
            text.splice(start..end, new);
        }
        _ => {}
    }
}

/// `line:column` of a message that starts with `origin:line:column: `, if it does.
fn located(message: &str, origin: &str) -> Option<(usize, usize)> {
    let rest = message.strip_prefix(origin)?.strip_prefix(':')?;
    let (line, rest) = rest.split_once(':')?;
    let (column, rest) = rest.split_once(':')?;
    rest.starts_with(' ').then_some(())?;
    Some((line.parse().ok()?, column.parse().ok()?))
}

/// Whether a refusal of `text` (named `origin`) is located inside the file it names: `origin`
/// itself, or — for a scenario whose model was refused — a model file on disk.
fn check_located(message: &str, origin: &str, text: &str) -> Result<(), String> {
    let fail = |why: String| Err(format!("{why}: {message}\n--- input:\n{text}"));
    if let Some((line, column)) = located(message, origin) {
        let lines: Vec<&str> = text.split('\n').collect();
        if !(1..=lines.len()).contains(&line) {
            return fail(format!("line {line} is outside the file"));
        }
        let width = lines[line - 1].chars().count();
        if !(1..=width + 1).contains(&column) {
            return fail(format!(
                "column {column} is outside line {line} ({width} characters)"
            ));
        }
        return Ok(());
    }
    // The scenario's model, refused in its own file (the mutation named another file).
    let model = message.split(": ").next().unwrap_or("");
    let mut parts = model.rsplitn(3, ':');
    let (column, line, path) = (parts.next(), parts.next(), parts.next());
    let numeric = |s: Option<&str>| s.is_some_and(|s| s.parse::<usize>().is_ok());
    if numeric(column) && numeric(line) && path.is_some_and(|p| Path::new(p).is_file()) {
        Ok(())
    } else {
        fail("the refusal is not located".to_owned())
    }
}

/// Reads `bytes` as `smm check` does, in-process: the outcome, or why it breaks a property
/// (an unlocated refusal, an accepted file with non-finite figures).
fn read(bytes: &[u8], origin: &str) -> Result<Outcome, String> {
    let Ok(text) = std::str::from_utf8(bytes) else {
        // The parse functions take text; the loaders read files: that refusal has no line.
        let dir = std::env::temp_dir().join(format!("smm_fuzz_utf8_{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let path = dir.join("input.toml");
        std::fs::write(&path, bytes).map_err(|e| e.to_string())?;
        let model = load_model(&path).map(|_| ());
        let scenario = load_scenario(&path).map(|_| ());
        for result in [
            model.map_err(|e| e.to_string()),
            scenario.map_err(|e| e.to_string()),
        ] {
            match result {
                Ok(()) => return Err("non-UTF-8 bytes accepted".to_owned()),
                Err(m) if !m.contains("UTF-8") => {
                    return Err(format!("a non-UTF-8 file refused without saying so: {m}"));
                }
                Err(_) => {}
            }
        }
        return Ok(Outcome::NotUtf8);
    };
    let refusal = if origin.ends_with(".urdf") {
        let dir = root().join("models/example-robot-data");
        match parse_urdf(text, origin, &dir, &PackagePath::default()) {
            Ok(file) if file.model.total_mass().is_finite() => return Ok(Outcome::Accepted),
            Ok(_) => return Err(format!("accepted with an infinite total mass:\n{text}")),
            Err(e) => e.to_string(),
        }
    } else if is_model(text) {
        match parse_model(text, origin) {
            Ok(file) if file.model.total_mass().is_finite() => return Ok(Outcome::Accepted),
            Ok(_) => return Err(format!("accepted with an infinite total mass:\n{text}")),
            Err(e) => e.to_string(),
        }
    } else {
        match parse_scenario(text, origin, &root().join("scenarios")) {
            Ok(s) if s.duration.is_finite() && s.duration > 0.0 => return Ok(Outcome::Accepted),
            Ok(s) => return Err(format!("accepted with duration {}:\n{text}", s.duration)),
            Err(e) => e.to_string(),
        }
    };
    check_located(&refusal, origin, text).map(|()| Outcome::Refused)
}

/// A copy of the repository's `models/` and an empty `scenarios/` beside it, so that a
/// scenario's `../models/…` resolves from a temporary file.
fn binary_sandbox() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smm_fuzz_bin_{}", std::process::id()));
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::create_dir_all(dir.join("scenarios")).unwrap();
    copy_files(&root().join("models"), &dir.join("models"));
    dir
}

/// Copies the files of `from` into `to`, and those of its directories into the same
/// directories of `to`.
fn copy_files(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_files(&path, &target);
        } else {
            std::fs::copy(&path, target).unwrap();
        }
    }
}

/// How `smm check` fared on an input, when it broke a property.
enum BinaryFailure {
    /// Still running after the hang guard (killed).
    Hang,
    /// Exit 101, or a signal.
    Panic(String),
    /// A refusal without a location, or another exit code.
    Broken(String),
}

/// Runs `smm check` on `bytes` written as `sandbox/origin`: it must exit 0 or 2 within the
/// hang guard, a refusal located.
fn check_binary(bytes: &[u8], origin: &str, sandbox: &Path) -> Result<(), BinaryFailure> {
    let path = sandbox.join(origin);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, bytes).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_smm"))
        .arg("check")
        .arg(&path)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > HANG_GUARD {
            let _ = child.kill();
            let _ = child.wait();
            return Err(BinaryFailure::Hang);
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    let text = String::from_utf8_lossy(bytes);
    let message = stderr.trim_end().strip_prefix("error: ").unwrap_or(&stderr);
    match status.code() {
        Some(0) => Ok(()),
        Some(2) if std::str::from_utf8(bytes).is_ok() => {
            check_located(message, &path.display().to_string(), &text)
                .map_err(|why| BinaryFailure::Broken(format!("`smm check`: {why}")))
        }
        Some(2) if message.contains("UTF-8") => Ok(()),
        Some(2) => Err(BinaryFailure::Broken(format!(
            "`smm check` refused a non-UTF-8 file without saying so: {message}"
        ))),
        Some(101) | None => Err(BinaryFailure::Panic(format!(
            "`smm check` ({status}): {stderr}\n--- input:\n{text}"
        ))),
        Some(code) => Err(BinaryFailure::Broken(format!(
            "`smm check` exited with {code}: {stderr}\n--- input:\n{text}"
        ))),
    }
}

#[test]
fn mutated_inputs_are_refused_with_a_location_never_a_panic() {
    let env = |name: &str, default: u64| {
        std::env::var(name)
            .ok()
            .map(|v| {
                v.parse()
                    .unwrap_or_else(|_| panic!("{name} is not a number"))
            })
            .unwrap_or(default)
    };
    let cases = env("SMM_FUZZ_CASES", 2000) as usize;
    let seed = env("SMM_FUZZ_SEED", 0x5EED_F022);
    let originals = originals();
    let mut rng = SplitMix64::new(seed);
    let sandbox = binary_sandbox();

    // The worker reads the inputs one by one; the test waits for each within the hang guard.
    let (to_worker, inputs) = mpsc::channel::<(Vec<u8>, String)>();
    let (to_test, outcomes) = mpsc::channel::<std::thread::Result<Result<Outcome, String>>>();
    let worker = std::thread::spawn(move || {
        for (bytes, origin) in inputs {
            let outcome = catch_unwind(AssertUnwindSafe(|| read(&bytes, &origin)));
            if to_test.send(outcome).is_err() {
                return;
            }
        }
    });

    let (mut accepted, mut refused, mut not_utf8, mut binary_runs) = (0, 0, 0, 0);
    let (mut panics, mut hangs, mut broken) = (Vec::new(), Vec::new(), Vec::new());
    let started = Instant::now();
    for case in 0..cases {
        let original = &originals[pick(&mut rng, originals.len())];
        let mut bytes = original.text.as_bytes().to_vec();
        for _ in 0..=pick(&mut rng, 3) {
            mutate(&mut bytes, &mut rng);
        }
        let shown = String::from_utf8_lossy(&bytes).into_owned();
        to_worker
            .send((bytes.clone(), original.origin.clone()))
            .unwrap();
        match outcomes.recv_timeout(HANG_GUARD) {
            Ok(Ok(Ok(Outcome::Accepted))) => accepted += 1,
            Ok(Ok(Ok(Outcome::Refused))) => refused += 1,
            Ok(Ok(Ok(Outcome::NotUtf8))) => not_utf8 += 1,
            Ok(Ok(Err(why))) => broken.push(why),
            Ok(Err(_)) => panics.push(shown.clone()),
            Err(_) => {
                hangs.push(shown.clone());
                break; // the worker is stuck: no further input can be read
            }
        }
        if case % BINARY_EVERY == 0 {
            binary_runs += 1;
            match check_binary(&bytes, &original.origin, &sandbox) {
                Ok(()) => {}
                Err(BinaryFailure::Hang) => hangs.push(format!("(`smm check`) {shown}")),
                Err(BinaryFailure::Panic(why)) => panics.push(why),
                Err(BinaryFailure::Broken(why)) => broken.push(why),
            }
        }
    }
    drop(to_worker);
    if hangs.is_empty() {
        worker.join().unwrap();
    }
    let _ = std::fs::remove_dir_all(&sandbox);
    let utf8_dir = std::env::temp_dir().join(format!("smm_fuzz_utf8_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(utf8_dir);
    println!(
        "fuzz_inputs: seed {seed:#x}, {cases} inputs from {} files in {:.1} s: {accepted} \
         accepted, {} refused ({not_utf8} as not UTF-8), {} unlocated or wrong, {} panics, {} \
         hangs; {binary_runs} through `smm check`",
        originals.len(),
        started.elapsed().as_secs_f64(),
        refused + not_utf8,
        broken.len(),
        panics.len(),
        hangs.len(),
    );
    assert!(broken.is_empty(), "{}", broken.join("\n=====\n"));
    assert!(
        panics.is_empty(),
        "panics on:\n{}",
        panics.join("\n=====\n")
    );
    assert!(hangs.is_empty(), "hangs on:\n{}", hangs.join("\n=====\n"));
    assert!(
        refused > cases / 4,
        "too few refusals: the mutations do not bite"
    );
    assert!(
        accepted > 0,
        "nothing accepted: the mutations never leave a file valid"
    );
}
