//! A campaign run on this machine's cores (`smm campaign`): threads take the next run until
//! none is left; the rows come back in the runs' order, each naming the thread that ran it.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::row::{Cell, Row, run_one};
use super::sample::RunSpec;
use crate::scenario::Scenario;

/// The rows of `runs` on `base`, run by `jobs` threads (at least 1), each run logged to
/// `log_dir/run_<index>.mcap` if given; `done` is called with the number of runs finished
/// after each one. Once `interrupt` is set, the runs under way stop and the others are not
/// started: every run still has its row ([`run_one`]).
pub fn run_local(
    base: &Scenario,
    runs: &[RunSpec],
    jobs: usize,
    log_dir: Option<&Path>,
    interrupt: &AtomicBool,
    done: &(dyn Fn(usize) + Sync),
) -> Vec<Row> {
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<Row>>> = Mutex::new(vec![None; runs.len()]);
    std::thread::scope(|scope| {
        for worker in 0..jobs.max(1).min(runs.len().max(1)) {
            let (next, finished, rows) = (&next, &finished, &rows);
            scope.spawn(move || {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(spec) = runs.get(k) else { break };
                    let log = log_dir.map(|d| d.join(format!("run_{:05}.mcap", spec.index)));
                    let mut row = run_one(base, spec, log.as_deref(), interrupt);
                    row.push((
                        "worker".into(),
                        Cell::Text(Some(format!("thread-{worker}"))),
                    ));
                    rows.lock().unwrap_or_else(|e| e.into_inner())[k] = Some(row);
                    done(finished.fetch_add(1, Ordering::Relaxed) + 1);
                }
            });
        }
    });
    rows.into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .flatten()
        .collect()
}
