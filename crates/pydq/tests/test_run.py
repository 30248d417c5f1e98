"""pydq.simulate and pydq.read_mcap: the same run as the CLI's, the same log."""

import math
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import pydq
from conftest import ROOT

SCENARIO = ROOT / "scenarios" / "tracking_pinv.toml"


def smm_binary():
    exe = ROOT / "target" / "release" / "smm"
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--release", "--locked", "--bin", "smm"], cwd=ROOT, check=True
        )
    return exe


@pytest.fixture(scope="module")
def cli_log(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "tracking_pinv.mcap"
    subprocess.run(
        [smm_binary(), "run", SCENARIO, "--duration", "1", "--quiet", "-o", out],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    return out


@pytest.fixture(scope="module")
def py_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("py") / "tracking_pinv.mcap"
    return pydq.simulate(SCENARIO, duration=1, out=out), out


def test_simulate_has_every_channel(py_run, model):
    run, _ = py_run
    t = run.t
    assert t.shape == (101,) and t[0] == 0 and t[-1] == pytest.approx(1.0)
    d, n = model.dof, model.n_bodies
    shapes = {
        "gamma": (d,),
        "gamma_dot": (d,),
        "joint_actuation": (d,),
        "base_wrench": (6,),
        "reactions": (model.n_constraints,),
        "body_poses": (n, 8),
        "joint_frame_poses": (n - 1, 8),
        "kinetic_energy": (),
        "dual_momentum": (8,),
        "center_of_mass": (3,),
        "manipulability": (),
        "dual_pose_error": (2, 8),
        "dual_velocity_error": (2, 8),
        "position_error": (2,),
        "attitude_error": (2,),
        "lyapunov": (),
    }
    for name, shape in shapes.items():
        a = getattr(run, name)
        assert a.shape == (len(t),) + shape, name
        assert a.dtype == np.float64 and np.all(np.isfinite(a)), name
        assert run[name] is a
    assert set(run.fields) == set(shapes) and "gamma" in run and "t" in run and len(run) == 101
    s = run.summary
    assert s["outcome"] == "completed" and s["simulated_time"] == pytest.approx(1.0)
    assert s["position_error_final"] == pytest.approx(run.position_error[-1, 1], rel=1e-12)
    assert run.error is None
    with pytest.raises(AttributeError, match="no field"):
        run.barrier_h
    with pytest.raises(KeyError):
        run["nope"]


def test_simulate_agrees_with_the_cli(cli_log, py_run):
    cli = pydq.read_mcap(cli_log)
    run, out = py_run
    ours = pydq.read_mcap(out)
    assert cli.metadata["scenario"]["name"] == "tracking_pinv"
    assert set(cli.fields) == set(run.fields) == set(ours.fields)
    assert np.array_equal(cli.t, run.t)
    for name in cli.fields:
        # JSON round-trips floats exactly; only /tf's poses are rebuilt from r and q, composed
        # up the kinematic tree.
        tol = 1e-14 if name in ("body_poses", "joint_frame_poses") else 0
        assert np.allclose(cli[name], run[name], atol=tol, rtol=0), name
        assert np.array_equal(cli[name], ours[name]), name
    drop = {"wall_time", "real_time_factor"}
    strip = lambda s: {k: v for k, v in s.items() if k not in drop}  # noqa: E731
    assert strip(cli.summary) == strip(run.summary) == strip(ours.summary)


def test_simulate_releases_the_gil():
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    thread = threading.Thread(target=tick)
    thread.start()
    start = time.perf_counter()
    pydq.simulate(SCENARIO, duration=2)
    elapsed = time.perf_counter() - start
    stop.set()
    thread.join()
    during = [t for t in ticks if start < t < start + elapsed]
    # With the GIL held the thread could not tick at all while the run lasts (a Rust call
    # that keeps it never gives it up); released, it ticks every 5 ms, or less often on a
    # loaded machine, where a sleeping thread wakes late: a tenth of that is still far
    # from none.
    assert len(during) >= max(3, int(0.1 * elapsed / 0.005)), (len(during), elapsed)


def test_free_response_summary_has_drifts():
    run = pydq.simulate(ROOT / "scenarios" / "free_response_1.toml", duration=0.5)
    assert run.summary["energy_drift"] is not None and run.summary["energy_drift"] < 1e-6
    e = run.kinetic_energy
    assert abs(e[-1] - e[0]) / e[0] < 1e-6
    assert not math.isnan(run.manipulability[-1])
    assert "position_error" not in run


def test_read_mcap_of_a_log_without_summary(tmp_path, cli_log):
    data = cli_log.read_bytes()
    # The first half of a log: unfinished, read as far as it goes.
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    try:
        run = pydq.read_mcap(cut)
    except pydq.SmmError:
        return  # refusing a truncated file is fine too, as long as it is SmmError
    assert run.summary is None or isinstance(run.summary, dict)
    assert os.path.getsize(cut) < len(data)
