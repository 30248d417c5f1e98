"""The quick singularity study (`./scripts/study --quick`, docs/study.md): 54 sampled tasks × 10
allocators through pydq.campaign, its report and figures written into a temporary folder. What
it must show whatever the numbers: every planned run is a row, each task run by every allocator
from the same start; the sampled-data margin holds at every control instant of every run of a
margin-tuned QP (the script's exit code, and the rows checked here again); the monitors agree
with the barriers on the same function; every block of the report is filled."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "study_lib.py"), "--quick", "--out", str(out), "--no-progress"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    return out, done


def test_the_quick_study_runs_every_task_with_every_allocator(quick):
    out, done = quick
    assert done.returncode == 0, done.stdout + done.stderr
    rows = pd.read_parquet(out / "rows.parquet")
    sys.path.insert(0, str(ROOT / "scripts"))
    import study_lib

    assert rows["task"].nunique() == 54
    expected = {name: sorted(study_lib.variants(robot)) for name, robot in study_lib.ROBOTS.items()}
    assert len(rows) == 18 * sum(len(v) for v in expected.values())
    per_task = rows.groupby("task").agg(robot=("robot", "first"), variants=("variant", sorted))
    assert all(v == expected[r] for r, v in zip(per_task["robot"], per_task["variants"]))
    # Every run ran: none lost, refused or not run; a failure is a row that says why.
    assert set(rows["outcome"].str.split(":").str[0]) <= {"completed", "failed"}
    assert rows.loc[rows["outcome"] != "completed", "error"].notna().all()
    # Every task starts where its barriers hold with room (the planner's rule), so each margin
    # binds only after the start.
    for robot, g in rows.groupby("robot"):
        assert (g["monitor_min.wrist"] > 0).all(), robot


def test_the_sampled_margin_holds_at_every_control_instant(quick):
    out, _ = quick
    rows = pd.read_parquet(out / "rows.parquet")
    sys.path.insert(0, str(ROOT / "scripts"))
    import study_lib

    margin = rows[rows["variant"].str.startswith("margin")]
    margins = sum(v.startswith("margin") for r in study_lib.ROBOTS.values() for v in study_lib.variants(r))
    assert len(margin) == 18 * margins
    # What `sampled_exponential` guarantees: a completed run whose controller has the plant's model,
    # or is told the bound of the plant's error (`model_error`, under the inertial error).
    margin = margin[margin["outcome"] == "completed"]
    assert len(margin) > 250
    # The joint barriers are the distance |Γ − kπ| from the singular angles, h_min = θ.
    theta = margin["variant"].str.extract(r"margin ([0-9.]+)")[0].astype(float)
    for barrier in ("elbow", "wrist"):
        assert (margin[f"barrier_min.{barrier}"] >= theta).all(), barrier
    assert (margin["barrier_min.w_T"] >= study_lib.W_T_MIN).all()
    # Arm A's barriers, on the two-arm spacecraft only.
    arm_a = margin[margin["robot"] == "two_arm_spacecraft"]
    assert len(arm_a) > 45
    for barrier in ("elbow_a", "wrist_a"):
        assert (arm_a[f"barrier_min.{barrier}"] >= theta[arm_a.index]).all(), barrier
    assert (arm_a["barrier_min.w_T_a"] >= study_lib.W_T_MIN).all()


def test_monitors_agree_with_the_barriers_on_the_same_joint(quick):
    # The margin-tuned QPs' wrist barrier is the distance d = |Γ − kπ| of the wrist from its
    # singular angles, the wrist monitor sin²Γ = sin²d, computed apart: sin² of the barrier's
    # minimum over every control instant is at most the monitor's over the log instants, and
    # close to it (the log is every 10th control instant). d ≤ π/2, where sin² is increasing.
    out, _ = quick
    rows = pd.read_parquet(out / "rows.parquet")
    margin = rows[rows["variant"].str.startswith("margin") & (rows["outcome"] == "completed")]
    through_barrier = np.sin(margin["barrier_min.wrist"]) ** 2
    assert (through_barrier <= margin["monitor_min.wrist"] + 1e-15).all()
    assert ((margin["monitor_min.wrist"] - through_barrier) < 1e-3).all()


def test_the_report_and_figures_are_written(quick):
    out, _ = quick
    text = (out / "study.md").read_text()
    for block in ("setup", "success", "acquisition", "conditions", "failures", "sampled"):
        body = text.split(f"<!-- study:{block} -->\n")[1].split(f"<!-- /study:{block} -->")[0]
        assert body.strip(), block
    for robot in ("ur10e_rail", "two_arm_spacecraft", "panda_braked_on_bus"):
        assert f"| {robot} | QP (recommended) |" in text
    for figure in ("study_manipulability.png", "study_pareto.png"):
        assert (out / figure).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
