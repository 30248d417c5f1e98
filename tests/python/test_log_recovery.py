"""Logs of stopped runs, and logs cut short, read back and recovered (`docs/mcap.md`): a real
`smm run` stopped by SIGINT or SIGTERM at seeded random instants leaves a finished log with its
summary that `smm summary`, `pydq.read_mcap` and the official `mcap` package read; one SIGKILLed
at 5 seeded random instants leaves a partial log that `smm summary` and `pydq.read_mcap` read, and
that `smm recover` rewrites into a file the official `mcap` package reads with its CRCs checked
and every message valid against its schema (`validate_log`). The same for a log truncated at
seeded random bytes."""

from __future__ import annotations

import random
import signal
import subprocess
import time
from pathlib import Path

import pydq
import pytest
from mcap.reader import make_reader

from test_mcap_log import validate_log

ROOT = Path(__file__).resolve().parents[2]
# 400 s of tracking_cbf's simulated time (ten times its own, about 12 s of wall time): a signal
# within the first 2.2 s lands mid-run.
LONG_RUN = ("--duration", "400")


def smm(binary: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(binary), *args], cwd=ROOT, capture_output=True, text=True)


def check_recovered(binary: Path, cut: Path, fixed: Path) -> dict:
    """`smm summary` and `pydq.read_mcap` of the cut log, then `smm recover` and the official
    reader of its output; returns what the official reader read."""
    summary = smm(binary, "summary", str(cut))
    assert summary.returncode == 0, summary.stderr
    assert "incomplete log" in summary.stdout, summary.stdout
    run = pydq.read_mcap(cut)
    assert run.complete is False
    # A cut after the /summary message (but before the file's end) keeps the stored summary.
    kept = "recomputed from" not in run.summary["outcome"]
    recover = smm(binary, "recover", str(cut), "-o", str(fixed))
    assert recover.returncode == 0, recover.stderr
    read = validate_log(fixed)
    assert read["summary"] is not None and read["summary"].statistics is not None
    (_, stored), = read["messages"]["/summary"]
    if kept:
        assert stored == run.summary
    else:
        assert stored["outcome"].startswith("recovered from an incomplete log")
    assert read["counts"].get("/joints", 0) == len(run)
    again = pydq.read_mcap(fixed)
    assert again.complete is True and len(again) == len(run)
    with open(fixed, "rb") as f:
        n = sum(1 for _ in make_reader(f, validate_crcs=True).iter_messages())
    assert n == sum(read["counts"].values())
    assert smm(binary, "summary", str(fixed)).returncode == 0
    return read


def test_sigkill_at_random_instants(binary, tmp_path):
    rng = random.Random(20261217)
    for k in range(5):
        log = tmp_path / f"x{k}.mcap"
        delay = 0.2 + 2.0 * rng.random()
        child = subprocess.Popen(
            [str(binary), "run", "scenarios/tracking_cbf.toml", "-q", *LONG_RUN, "-o", str(log)],
            cwd=ROOT,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        start = time.monotonic()
        time.sleep(delay)
        child.send_signal(signal.SIGKILL)
        child.wait(timeout=30)
        killed = time.monotonic() - start
        if child.returncode == 0:
            print(f"kill {k}: the run had completed")
            continue
        assert child.returncode == -signal.SIGKILL
        assert not log.exists(), "a killed run renamed its log"
        partial = tmp_path / f"x{k}.partial-{child.pid}.mcap"
        run = pydq.read_mcap(partial)
        last = float(run.t[-1]) if len(run) else 0.0
        read = check_recovered(binary, partial, tmp_path / f"x{k}.fixed.mcap")
        print(
            f"kill {k} after {killed:.2f} s wall: {len(run)} log instants recovered, the last at "
            f"t = {last:.2f} s; official reader: {sum(read['counts'].values())} messages"
        )


def test_sigint_and_sigterm_at_random_instants_leave_finished_logs(binary, tmp_path):
    rng = random.Random(1217)
    for k, sig in enumerate([signal.SIGINT, signal.SIGTERM] * 2):
        log = tmp_path / f"s{k}.mcap"
        child = subprocess.Popen(
            [str(binary), "run", "scenarios/tracking_cbf.toml", "-q", *LONG_RUN, "-o", str(log)],
            cwd=ROOT,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        time.sleep(0.2 + 1.3 * rng.random())
        child.send_signal(sig)
        _, stderr = child.communicate(timeout=30)
        if child.returncode == 0:
            print(f"{sig.name} {k}: the run had completed")
            continue
        assert child.returncode == 128 + sig, stderr
        printed = smm(binary, "summary", str(log))
        assert printed.returncode == 0, printed.stderr
        assert "interrupted" in printed.stdout and "incomplete" not in printed.stdout
        run = pydq.read_mcap(log)
        assert run.complete is True and run.summary["outcome"] == "interrupted"
        # The summary's time is the last logged instant's: nothing logged was lost.
        assert run.summary["simulated_time"] == pytest.approx(float(run.t[-1]), abs=1e-12)
        read = validate_log(log)
        assert read["counts"].get("/joints", 0) == len(run)
        with open(log, "rb") as f:
            n = sum(1 for _ in make_reader(f, validate_crcs=True).iter_messages())
        assert n == sum(read["counts"].values())
        print(f"{sig.name} {k}: exit {child.returncode}, {len(run)} log instants to t = {run.t[-1]:.2f} s")


def test_truncated_at_random_bytes(binary, tmp_path):
    full = tmp_path / "full.mcap"
    run = smm(binary, "run", "scenarios/tracking_cbf.toml", "-q", "--duration", "4", "-o", str(full))
    assert run.returncode == 0, run.stderr
    data = full.read_bytes()
    whole = pydq.read_mcap(full)
    assert whole.complete is True
    rng = random.Random(7)
    for k in range(8):
        at = rng.randrange(len(data) // 4, len(data))
        cut = tmp_path / f"cut{k}.mcap"
        cut.write_bytes(data[:at])
        read = check_recovered(binary, cut, tmp_path / f"cut{k}.fixed.mcap")
        n = read["counts"].get("/joints", 0)
        part = pydq.read_mcap(cut)
        assert list(part.t) == list(whole.t[:n])
        print(f"cut at byte {at} of {len(data)}: {n} of {len(whole)} log instants recovered")


def test_simulate_out_never_destroys_an_input_and_overwrites_on_request(tmp_path):
    scenario = ROOT / "scenarios" / "tracking_pinv.toml"
    text = scenario.read_text()
    model = (scenario.parent / "../models/ur10e_rail.toml").resolve()
    model_text = model.read_text()
    for target in (scenario, scenario.parent / ".." / "scenarios" / scenario.name, model):
        for overwrite in (True, False):
            with pytest.raises(pydq.SmmError, match="would destroy it"):
                pydq.simulate(scenario, duration=0.05, out=target, overwrite=overwrite)
    assert scenario.read_text() == text and model.read_text() == model_text

    out = tmp_path / "run.mcap"
    out.write_bytes(b"an earlier log")
    with pytest.raises(pydq.SmmError, match="overwrite=True"):
        pydq.simulate(scenario, duration=0.05, out=out, overwrite=False)
    assert out.read_bytes() == b"an earlier log"
    run = pydq.simulate(scenario, duration=0.05, out=out)
    assert run.log == out and run.complete is True
    assert pydq.read_mcap(out).complete is True
    assert not [p for p in tmp_path.iterdir() if "partial" in p.name]


def test_a_diverged_runs_summary_validates_with_its_nulls(binary, tmp_path):
    """Issue 12's diverging free response: its /summary is written, the infinite drift as null
    (valid against the stored schema) and named in `non_finite`. The two-arm spacecraft from
    2 rad/s with RK4 steps of 2 s, as tests/log_recovery.rs: its kinetic energy overflows
    while the state is finite, whatever the last bits of the arithmetic."""
    model = ROOT / "models" / "two_arm_spacecraft.toml"
    scenario = tmp_path / "diverge.toml"
    scenario.write_text(
        f'name = "diverge"\nmodel = "{model}"\nduration = 20.0\n'
        f"[initial]\ngamma_dot = {[2] * 12}\n"
        '[integrator]\nmethod = "rk4"\nstep = 2.0\n[log]\nrate = 0.5\n'
    )
    log = tmp_path / "diverge.mcap"
    run = smm(binary, "run", str(scenario), "-q", "-o", str(log))
    assert run.returncode == 1, run.stderr
    read = validate_log(log)
    (_, summary), = read["messages"]["/summary"]
    assert summary["outcome"].startswith("failed")
    assert summary["energy_drift"] is None
    assert any(f.startswith("energy_drift = ") for f in summary["non_finite"])
    assert pydq.read_mcap(log).summary["non_finite"] == summary["non_finite"]
