//! Where a log is written so that no earlier file is destroyed: [`check_output`] refuses an
//! output that is an input of the run or an existing file not to be replaced; the log is
//! written to [`partial_path`] and [`place`]d under its name at the end.

use std::path::{Path, PathBuf};

use super::LogError;

/// Refuses `out` when it is one of `inputs` (`(what, path)`, e.g. `("the run's scenario
/// file", …)`; compared as canonical paths, so `./a/../s.toml` is `s.toml`), a directory or
/// anything else that is not a regular file (`/dev/null`, which the final rename would
/// replace), or an existing file while `replace` is false (`hint` then says how to replace it).
pub fn check_output(
    out: &Path,
    inputs: &[(&str, &Path)],
    replace: bool,
    hint: &str,
) -> Result<(), LogError> {
    let refuse = |why: String| {
        Err(LogError::Output {
            path: out.to_path_buf(),
            why,
        })
    };
    let target = canonical(out);
    for (what, input) in inputs {
        if let (Some(a), Ok(b)) = (&target, input.canonicalize())
            && *a == b
        {
            return refuse(format!(
                "is {what} ({}): writing the log there would destroy it",
                input.display()
            ));
        }
    }
    match std::fs::metadata(out) {
        Ok(m) if m.is_dir() => refuse("is a directory".into()),
        // A device or a pipe (`/dev/null`) would be replaced by the renamed log.
        Ok(m) if !m.is_file() => refuse("is not a regular file".into()),
        Ok(_) if !replace => refuse(format!("exists; {hint}")),
        _ => Ok(()),
    }
}

/// `path` made absolute with its symbolic links resolved, also when the file does not exist
/// yet (its folder is resolved); `None` when its folder does not exist either.
fn canonical(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let name = path.file_name()?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(dir.canonicalize().ok()?.join(name))
}

/// The file a log meant for `path` is written to until it is [`place`]d: in the same folder
/// (so that the final rename stays on one file system), `<stem>.partial-<pid>.mcap`, or
/// `<stem>.partial-<pid>-<n>.mcap` for the first n ≥ 2 not taken. A process killed mid-run
/// leaves its log there, readable ([`super::read_log`]) and recoverable ([`super::recover`]).
pub fn partial_path(path: &Path) -> PathBuf {
    let pid = std::process::id();
    (1u64..)
        .map(|n| match n {
            1 => sibling(path, &format!("partial-{pid}")),
            n => sibling(path, &format!("partial-{pid}-{n}")),
        })
        .find(|p| !p.exists())
        .expect("some name is free")
}

/// `<stem>.<tag>.<extension of path>` (no extension: `<name>.<tag>`) next to `path`.
fn sibling(path: &Path, tag: &str) -> PathBuf {
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    let name = match path.extension() {
        Some(ext) => format!("{stem}.{tag}.{}", ext.to_string_lossy()),
        None => format!("{stem}.{tag}"),
    };
    path.with_file_name(name)
}

/// Renames the finished log `partial` to `out` and returns where it went: `out` itself when
/// `replace` (a completed run) or when nothing is there; else, to keep the earlier file, the
/// first free one of `<stem>.<tag>.mcap`, `<stem>.<tag>-2.mcap`, … next to it (`tag` says
/// why: `interrupted`, `failed`).
pub fn place(partial: &Path, out: &Path, replace: bool, tag: &str) -> Result<PathBuf, LogError> {
    let target = if replace || !out.exists() {
        out.to_path_buf()
    } else {
        (1u64..)
            .map(|n| match n {
                1 => sibling(out, tag),
                n => sibling(out, &format!("{tag}-{n}")),
            })
            .find(|p| !p.exists())
            .expect("some name is free")
    };
    std::fs::rename(partial, &target).map_err(|source| LogError::Io {
        path: target.clone(),
        source,
    })?;
    Ok(target)
}
