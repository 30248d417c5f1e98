"""Campaign throughput (docs/PERFORMANCE.md, "Campaigns"): runs per second of short
`tracking_cbf` runs, serial in this process, on a local process pool of 1 and 2 workers, and on
a Dask LocalCluster of 2 worker processes; and the overhead of scheduling and serialization,
1 − (the runs' own wall time) / (workers × the campaign's wall time).

    .venv/bin/python benches/campaign_throughput.py [--runs 8] [--duration 10]
"""

import argparse
import concurrent.futures as cf
import time
from pathlib import Path

import pydq

ROOT = Path(__file__).resolve().parents[1]


class Serial(cf.Executor):
    def submit(self, fn, *args, **kwargs):
        f = cf.Future()
        f.set_result(fn(*args, **kwargs))
        return f


def measure(label, campaign, executor, workers):
    start = time.perf_counter()
    rows = campaign.run(executor, progress=False)
    elapsed = time.perf_counter() - start
    assert (rows["outcome"] == "completed").all(), rows[["outcome", "error"]]
    busy = rows["wall_time"].sum()
    print(
        f"| {label} | {workers} | {len(rows)} | {elapsed:.2f} | {len(rows) / elapsed:.2f} "
        f"| {rows['wall_time'].mean():.3f} | {100 * (1 - busy / (workers * elapsed)):.1f} % |"
    )
    return len(rows) / elapsed


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--runs", type=int, default=8)
    p.add_argument("--duration", type=float, default=10.0)
    a = p.parse_args()
    sampler = {"control.tracker.allocation.barriers.w_T.condition.h_min": pydq.log_uniform(1e-3, 1e-2)}
    c = pydq.Campaign.sample(
        ROOT / "scenarios" / "tracking_cbf.toml", sampler, count=a.runs, seed=1,
        set={"duration": a.duration},
    )
    print("| executor | workers | runs | wall time [s] | runs/s | run wall time [s] | overhead |")
    print("|---|---|---|---|---|---|---|")
    serial = measure("serial (this process)", c, Serial(), 1)
    with cf.ProcessPoolExecutor(1) as pool:
        pool.submit(int).result()  # started before the clock
        one = measure("process pool", c, pool, 1)
    with cf.ProcessPoolExecutor(2) as pool:
        list(pool.map(int, range(2)))
        two = measure("process pool", c, pool, 2)
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        dask = None
    else:
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            dask = measure("Dask LocalCluster", c, client.get_executor(), 2)
    # The cost of a run that does nothing: scheduling, pickling the scenario there and the row
    # back, applying the overrides and building the controller.
    tiny = pydq.Campaign.sample(
        ROOT / "scenarios" / "tracking_cbf.toml", sampler, count=40, seed=1,
        set={"duration": 1e-3},
    )
    with cf.ProcessPoolExecutor(1) as pool:
        pool.submit(int).result()
        start = time.perf_counter()
        tiny.run(pool, progress=False)
        per_run = (time.perf_counter() - start) / len(tiny)
    with cf.ProcessPoolExecutor(1) as pool:
        pool.submit(int).result()
        start = time.perf_counter()
        pool.submit(int).result()
        bare = time.perf_counter() - start
    run_time = c.run(Serial(), progress=False)["wall_time"].median()
    print(f"\nfixed cost of one run on a pool: {1e3 * per_run:.1f} ms (a bare task {1e3 * bare:.2f} ms); "
          f"a {a.duration:g} s run takes {run_time:.2f} s: {100 * per_run / run_time:.1f} %")
    print(f"speed-up, 2 pool workers over 1: {two / one:.2f}x; over serial: {two / serial:.2f}x")
    if dask:
        print(f"speed-up, Dask's 2 workers over serial: {dask / serial:.2f}x")


if __name__ == "__main__":
    main()
