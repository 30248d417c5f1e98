"""pydq.campaign and pydq.Campaign: one row per run whichever executor runs them (serial, a
local process pool, a Dask LocalCluster of 2 worker processes), the same rows for the same
seed; a refused or failed run is a row with its error; a worker killed mid-campaign loses no
row; the CLI and Python draw the same parameters from the same campaign file."""

import concurrent.futures as cf
import os
import signal
import subprocess
import threading

import numpy as np
import pandas as pd
import pytest

import pydq
from conftest import ROOT
from test_run import smm_binary

SCENARIO = ROOT / "scenarios" / "tracking_cbf.toml"
SAMPLER = {
    "control.tracker.allocation.barriers.w_T.condition.h_min": pydq.log_uniform(1e-3, 1e-2),
    "control.end_effector_reference.center": pydq.uniform([0.45, 0.95, -0.13], [0.55, 1.05, -0.03]),
}
# Figures that depend on the machine's load or on who ran the row.
TIMING = ["wall_time", "real_time_factor", "worker", "log"]


class Serial(cf.Executor):
    """Runs each task at once, in the caller's process."""

    def submit(self, fn, *args, **kwargs):
        f = cf.Future()
        f.set_result(fn(*args, **kwargs))
        return f


class KillAfter(cf.Executor):
    """`inner`, with the process `pid()` killed (SIGKILL) once `after` tasks have finished."""

    def __init__(self, inner, after, pid):
        self.inner, self.after, self.pid = inner, after, pid
        self.done, self.killed, self.lock = 0, None, threading.Lock()

    def _finished(self, _):
        with self.lock:
            self.done += 1
            if self.done == self.after and self.killed is None:
                self.killed = self.pid()
                os.kill(self.killed, signal.SIGKILL)

    def submit(self, fn, *args, **kwargs):
        f = self.inner.submit(fn, *args, **kwargs)
        f.add_done_callback(self._finished)
        return f


def sample(count, duration):
    return pydq.Campaign.sample(SCENARIO, SAMPLER, count=count, seed=11, set={"duration": duration, "log.rate": 10})


def same_rows(a, b):
    a, b = a.drop(columns=TIMING), b.drop(columns=TIMING)
    pd.testing.assert_frame_equal(a, b, check_exact=True)


@pytest.fixture(scope="module")
def serial():
    return sample(20, 0.5).run(Serial(), progress=False)


def test_rows_have_the_parameters_the_outcome_and_every_figure(serial):
    assert list(serial["index"]) == list(range(20))
    assert (serial["outcome"] == "completed").all() and serial["error"].isna().all()
    h = serial["control.tracker.allocation.barriers.w_T.condition.h_min"]
    assert ((h >= 1e-3) & (h < 1e-2)).all() and h.nunique() == 20
    assert serial["control.end_effector_reference.center[2]"].between(-0.13, -0.03).all()
    for column in ["manipulability_min", "position_error_max", "attitude_error_final", "barrier_min.w_T",
                   "actuation_max.elbow", "qp_clarabel", "qp_relaxed", "energy_drift", "steps", "seed"]:
        assert column in serial.columns, column
    assert (serial["simulated_time"] == 0.5).all()
    # The figures follow the parameters: different centres give different errors.
    assert serial["position_error_max"].nunique() > 1


def test_the_same_seed_gives_the_same_parameters_a_new_seed_others():
    a, b = sample(5, 0.5).parameters, sample(5, 0.5).parameters
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    c = pydq.Campaign.sample(SCENARIO, SAMPLER, count=5, seed=12).parameters
    h_min = "control.tracker.allocation.barriers.w_T.condition.h_min"
    assert not np.array_equal(a[h_min], c[h_min])


def test_a_local_pool_gives_the_serial_rows(serial, tmp_path):
    with cf.ProcessPoolExecutor(2) as pool:
        rows = sample(20, 0.5).run(pool, progress=False)
    same_rows(rows, serial)
    assert rows["worker"].nunique() == 2
    rows.to_parquet(tmp_path / "rows.parquet")
    same_rows(pd.read_parquet(tmp_path / "rows.parquet"), serial)


def test_failed_and_refused_runs_are_rows(tmp_path):
    sampler = {"control.tracker.end_effector_gains.k": pydq.grid([3.0, -1.0, 1e9])}
    rows = pydq.campaign(base=SCENARIO, sampler=sampler, set={"duration": 1.0}, executor=Serial(),
                         progress=False, log_dir=tmp_path)
    assert list(rows["outcome"].str.split(":").str[0]) == ["completed", "refused", "failed"]
    assert "`control.tracker`: end_effector_gains: tracking gains k, p, K̃ and the weight must be positive" in rows["error"][1]
    assert "diverged" in rows["error"][2] or "failed" in rows["error"][2]
    assert os.path.exists(rows["log"][0]) and rows["log"][0].endswith("run_00000.mcap")


def test_a_list_of_scenarios():
    base = pydq.Scenario.load(SCENARIO)
    scenarios = [base.with_overrides({"duration": d}) for d in (0.1, 0.2)]
    rows = pydq.campaign(scenarios, executor=Serial(), progress=False)
    assert list(rows["simulated_time"]) == [0.1, 0.2] and list(rows["scenario"]) == ["tracking_cbf"] * 2
    assert list(rows.columns[:4]) == ["index", "seed", "scenario", "outcome"]


def test_a_killed_pool_worker_loses_no_row(serial):
    pool = cf.ProcessPoolExecutor(2)
    killer = KillAfter(pool, 3, lambda: next(iter(pool._processes)))
    rows = sample(20, 0.5).run(killer, progress=False)
    assert killer.killed is not None
    assert len(rows) == 20 and (rows["outcome"] == "completed").all()
    same_rows(rows, serial)


class Losing(cf.Executor):
    """Every task's worker is lost."""

    def __init__(self):
        self.submitted = 0

    def submit(self, fn, *args, **kwargs):
        self.submitted += 1
        f = cf.Future()
        f.set_exception(OSError("worker lost"))
        return f


def test_runs_whose_worker_is_always_lost_are_rows_that_say_so():
    losing = Losing()
    rows = sample(3, 0.5).run(losing, progress=False, retries=2)
    assert losing.submitted == 9  # each run tried 1 + 2 times
    assert list(rows["outcome"]) == ["lost"] * 3
    assert (rows["error"] == "OSError: worker lost").all()
    pd.testing.assert_frame_equal(rows[sample(3, 0.5).parameters.columns], sample(3, 0.5).parameters)


def test_the_cli_and_python_draw_the_same_parameters(tmp_path):
    campaign = ROOT / "campaigns" / "w_t_margin.toml"
    text = campaign.read_text().replace("count = 100", "count = 6").replace("duration = 10.0", "duration = 0.2")
    small = tmp_path / "c.toml"
    small.write_text(text.replace('"../scenarios/', f'"{ROOT}/scenarios/'))
    out = tmp_path / "cli.parquet"
    subprocess.run([smm_binary(), "campaign", small, "-o", out, "--quiet", "--jobs", "2"], check=True)
    cli = pd.read_parquet(out)
    csv = tmp_path / "cli.csv"
    subprocess.run([smm_binary(), "campaign", small, "-o", csv, "--quiet", "--jobs", "1"], check=True)
    pd.testing.assert_frame_equal(pd.read_csv(csv)[list(cli.columns[:8])], cli[cli.columns[:8]], check_dtype=False)
    c = pydq.Campaign.load(small)
    params = c.parameters
    pd.testing.assert_frame_equal(cli[params.columns].astype(params.dtypes.to_dict()), params, check_exact=True)
    # And the same figures, bit for bit.
    rows = c.run(Serial(), progress=False)
    figures = [n for n in rows.columns if n not in TIMING and n != "error"]
    pd.testing.assert_frame_equal(cli[figures].astype(rows[figures].dtypes.to_dict()), rows[figures], check_exact=True)


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_dask_gives_the_serial_rows(dask_client, serial):
    rows = sample(20, 0.5).run(dask_client.get_executor(), progress=False)
    same_rows(rows, serial)
    assert rows["worker"].nunique() == 2


def test_a_killed_dask_worker_loses_no_row(dask_client, serial):
    pids = list(dask_client.run(os.getpid).values())
    killer = KillAfter(dask_client.get_executor(), 3, lambda: pids[0])
    rows = sample(20, 0.5).run(killer, progress=False)
    assert killer.killed == pids[0]
    assert len(rows) == 20 and (rows["outcome"] == "completed").all()
    same_rows(rows, serial)


def test_a_run_pickled_on_a_dask_worker_equals_the_local_one(dask_client):
    scenario = pydq.Scenario.load(SCENARIO).with_overrides({"duration": 0.3})
    remote = dask_client.submit(pydq.simulate, scenario, pure=False).result()
    local = pydq.simulate(scenario)
    assert remote.fields == local.fields and remote.body_names == local.body_names
    for name in set(local.fields) - {"qp_solve_time_us"}:  # a time, not a result
        a, b = local[name], remote[name]
        assert (a == b) if isinstance(a, list) else np.array_equal(a, b, equal_nan=True), name
    assert remote.qp_solve_time_us.shape == local.qp_solve_time_us.shape
    strip = lambda s: {k: v for k, v in s.items() if k not in ("wall_time", "real_time_factor")}
    assert strip(remote.summary) == strip(local.summary)
