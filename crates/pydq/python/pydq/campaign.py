"""Monte-Carlo campaigns (``docs/campaigns.md``): many runs of scenarios on any
``concurrent.futures.Executor`` (a local process pool by default, Dask through
``Client(...).get_executor()``, Ray through a small wrapper, ``docs/campaigns.md``), one row per
run in a pandas DataFrame.

The runs' parameters are drawn in Rust (``smm::campaign``), from the campaign's seed and each
run's index, so they are the same as ``smm campaign``'s whichever executor, and however many
workers, run them.
"""

import concurrent.futures as cf
import os
import socket
from pathlib import Path

from . import _pydq
from ._pydq import Scenario

__all__ = [
    "Campaign",
    "campaign",
    "choice",
    "grid",
    "log_uniform",
    "normal",
    "uniform",
]


def uniform(low, high):
    """Uniform on ``[low, high)``; arrays of bounds draw an array, per component."""
    return {"distribution": "uniform", "low": low, "high": high}


def normal(mean, std):
    """Normal with ``mean`` and standard deviation ``std`` (numbers or arrays)."""
    return {"distribution": "normal", "mean": mean, "std": std}


def log_uniform(low, high):
    """``exp`` of a uniform on ``[ln low, ln high)``; ``0 < low <= high``."""
    return {"distribution": "log_uniform", "low": low, "high": high}


def choice(values):
    """One of ``values``, each as likely."""
    return {"distribution": "choice", "values": list(values)}


def grid(values):
    """Every one of ``values``: the grid parameters' product is run ``count`` times."""
    return {"distribution": "grid", "values": list(values)}


def _worker():
    """Who runs this: ``host:pid``."""
    return f"{socket.gethostname()}:{os.getpid()}"


def _run_task(task):
    """One run on a worker: its row, with the worker that ran it."""
    scenario, index, seed, overrides, log = task
    row = _pydq._campaign_run(scenario, list(overrides), index, seed, log)
    row["worker"] = _worker()
    return row


def _lost_row(columns, error):
    """The row of a run whose worker was lost every time: its parameters and the error."""
    row = dict(columns)
    row.update({"outcome": "lost", "error": error, "worker": None})
    return row


def _progress(total, enabled):
    """A tqdm bar (a terminal's or a notebook's) of ``total`` runs, if enabled and installed."""
    if not enabled:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm(total=total, unit="run")


def _default_executor():
    """A process pool on the local cores."""
    # The platform's start method (fork on Linux before Python 3.14; spawn on macOS and Windows,
    # where a script must guard its campaign with `if __name__ == "__main__":`).
    return cf.ProcessPoolExecutor()


def _execute(tasks, columns, executor, progress, retries):
    """The rows of ``tasks`` in their order; each task whose worker was lost (its future raised)
    is submitted again, up to ``retries`` times, then becomes a row with outcome ``lost``."""
    own = executor is None
    if own:
        executor = _default_executor()
    bar = _progress(len(tasks), progress)
    rows = [None] * len(tasks)
    pending = list(range(len(tasks)))
    errors = {}
    try:
        for attempt in range(retries + 1):
            if not pending:
                break
            try:
                futures = {executor.submit(_run_task, tasks[k]): k for k in pending}
            except cf.BrokenExecutor:
                # The caller's executor broke during an earlier attempt: a local pool finishes.
                if not own and attempt == 0:
                    raise
                executor.shutdown(wait=False, cancel_futures=True)
                executor, own = _default_executor(), True
                futures = {executor.submit(_run_task, tasks[k]): k for k in pending}
            failed = []
            broken = False
            for future in cf.as_completed(futures):
                k = futures[future]
                try:
                    rows[k] = future.result()
                    if bar is not None:
                        bar.update(1)
                except Exception as e:  # a lost worker, a broken pool: retried
                    errors[k] = f"{type(e).__name__}: {e}"
                    broken = broken or isinstance(e, cf.BrokenExecutor)
                    failed.append(k)
            pending = sorted(failed)
            if broken and own and pending:
                executor.shutdown(wait=False, cancel_futures=True)
                executor = _default_executor()
        for k in pending:
            rows[k] = _lost_row(columns[k], errors[k])
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return rows


def _frame(rows):
    """``rows`` (dicts) as a DataFrame whose columns are in the order they first appear."""
    import pandas as pd

    names = []
    for row in rows:
        for name in row:
            if name not in names:
                names.append(name)
    return pd.DataFrame.from_records(rows, columns=names)


class Campaign:
    """Runs of one base scenario with overrides drawn from a seed: from a campaign file
    (``Campaign.load``, the file ``smm campaign`` runs) or from a sampler (``Campaign.sample``).
    """

    def __init__(self, scenario, runs):
        self.scenario = scenario
        self._runs = runs

    @staticmethod
    def load(path):
        """The campaign file at ``path`` (``docs/campaigns.md``)."""
        scenario, runs = _pydq._campaign_load(os.fspath(path))
        return Campaign(scenario, runs)

    @staticmethod
    def sample(base, sampler=None, count=1, seed=0, set=None):
        """``count`` runs per grid point of ``base`` (a ``Scenario`` or a path), ``set``'s
        overrides then ``sampler``'s (``{"dotted.key": pydq.uniform(...), ...}``) drawn from
        ``seed``."""
        if not isinstance(base, Scenario):
            base = Scenario.load(base)
        # The fixed overrides are the same for every run: refused here rather than in each row.
        base.with_overrides(dict(set or {}))
        runs = _pydq._campaign_runs(dict(set or {}), dict(sampler or {}), int(count), int(seed))
        return Campaign(base, runs)

    def __len__(self):
        return len(self._runs)

    @property
    def parameters(self):
        """One row per run: ``index``, ``seed`` and the overrides' values (arrays as
        ``key[k]``), the first columns of ``run()``'s table."""
        return _frame([columns for (_, _, _, columns) in self._runs])

    def run(self, executor=None, *, log_dir=None, progress=True, retries=2):
        """Every run on ``executor`` (default: a process pool on the local cores): a pandas
        DataFrame, one row per run in index order (``docs/campaigns.md`` lists the columns).
        ``log_dir``: each run's MCAP log as ``log_dir/run_<index>.mcap`` (a folder every worker
        can write; off by default). A run whose worker was lost is run again, up to
        ``retries`` times."""
        if log_dir is not None:
            Path(log_dir).mkdir(parents=True, exist_ok=True)
        tasks = []
        for index, seed, overrides, _ in self._runs:
            log = None if log_dir is None else os.fspath(Path(log_dir) / f"run_{index:05}.mcap")
            tasks.append((self.scenario, index, seed, overrides, log))
        columns = [c for (_, _, _, c) in self._runs]
        return _frame(_execute(tasks, columns, executor, progress, retries))


def campaign(
    scenarios=None,
    *,
    base=None,
    sampler=None,
    count=1,
    seed=0,
    set=None,
    executor=None,
    log_dir=None,
    progress=True,
    retries=2,
):
    """Runs many scenarios on ``executor`` and returns one row per run (a pandas DataFrame).

    Either ``scenarios``, a list of ``Scenario`` values or paths (run as they are, the row's
    ``scenario`` column naming each), or ``base`` with a ``sampler`` of overrides
    (``{"control.tracker.allocation.barriers.w_T.condition.h_min":
    pydq.log_uniform(1e-3, 1e-2), ...}``), fixed overrides ``set``, ``count`` runs per grid
    point and a ``seed``. ``executor``: any ``concurrent.futures.Executor`` (default: a local
    process pool; Dask: ``distributed.Client(...).get_executor()``).
    """
    if (scenarios is None) == (base is None):
        raise TypeError("campaign: give either `scenarios` (a list) or `base` with a `sampler`")
    if base is not None:
        c = Campaign.sample(base, sampler, count, seed, set)
        return c.run(executor, log_dir=log_dir, progress=progress, retries=retries)
    if log_dir is not None:
        Path(log_dir).mkdir(parents=True, exist_ok=True)
    tasks, columns = [], []
    for index, s in enumerate(scenarios):
        if not isinstance(s, Scenario):
            s = Scenario.load(s)
        log = None if log_dir is None else os.fspath(Path(log_dir) / f"run_{index:05}.mcap")
        tasks.append((s, index, 0, [], log))
        columns.append({"index": index, "seed": 0, "scenario": s.name})
    rows = _execute(tasks, columns, executor, progress, retries)
    # The scenario's name after the index and seed.
    rows = [{**c, **row} for row, c in zip(rows, columns)]
    return _frame(rows)
