"""The CLI's own logs (`smm run … -o run.mcap`) read with the official `mcap` package, every
message validated against the JSON Schema stored in the file (`validate_log` of
`test_mcap_log.py`), for a scenario of each kind: free response, CBF tracking, the maneuver of
Sec. 5.6 and the two-arm spacecraft."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from test_mcap_log import validate_log

ROOT = Path(__file__).resolve().parents[2]
SECONDS = 0.5

EXPECTED = {
    "free_response_1": {"/joints", "/actuation", "/reactions", "/energy", "/manipulability", "/tf", "/summary"},
    "tracking_cbf": {"/tracking", "/barriers", "/qp"},
    "relocate_and_track_cbf": {"/phase"},
    "two_arm_tracking": {"/tracking"},
    "panda_bus_tracking": {"/tracking", "/barriers", "/qp"},
}


@pytest.mark.parametrize("scenario", sorted(EXPECTED))
def test_cli_log_validates(binary, tmp_path, scenario):
    log = tmp_path / f"{scenario}.mcap"
    run = subprocess.run(
        [str(binary), "run", f"scenarios/{scenario}.toml", "--quiet", "--duration", str(SECONDS), "-o", str(log)],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    read = validate_log(log)
    print(scenario, dict(read["counts"]))
    assert EXPECTED[scenario] <= set(read["counts"]), set(read["counts"])
    assert read["names"]["/tf"] == "foxglove.FrameTransforms"
    samples = read["counts"]["/joints"]
    assert all(n == samples for topic, n in read["counts"].items() if topic != "/summary")
    assert read["counts"]["/summary"] == 1
    (_, summary), = read["messages"]["/summary"]
    assert summary["outcome"] == "completed"
    assert summary["simulated_time"] == pytest.approx(SECONDS)
    text = (ROOT / "scenarios" / f"{scenario}.toml").read_text()
    assert read["metadata"]["scenario"]["text"] == text
