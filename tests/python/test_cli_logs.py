"""The CLI's own logs (`smm run … -o run.mcap`) read with the official `mcap` package, every
message validated against the JSON Schema stored in the file (`validate_log` of
`test_mcap_log.py`), for a scenario of each kind: free response, CBF tracking, the maneuver of
Sec. 5.6 and the two-arm spacecraft; and every bundled scenario's `foxglove.*` messages against
Foxglove's official schemas."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import jsonschema
import pytest

from test_mcap_log import FOXGLOVE, validate_log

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
    once = ("/summary", "/scene")
    assert all(n == samples for topic, n in read["counts"].items() if topic not in once)
    assert read["counts"]["/summary"] == 1
    (_, summary), = read["messages"]["/summary"]
    assert summary["outcome"] == "completed"
    assert summary["simulated_time"] == pytest.approx(SECONDS)
    text = (ROOT / "scenarios" / f"{scenario}.toml").read_text()
    assert read["metadata"]["scenario"]["text"] == text


OFFICIAL = {
    "foxglove.FrameTransforms": "FrameTransforms.json",
    "foxglove.SceneUpdate": "SceneUpdate.json",
}
BUNDLED = sorted(p.stem for p in (ROOT / "scenarios").glob("*.toml"))


@pytest.mark.parametrize("scenario", BUNDLED)
def test_every_foxglove_message_of_every_bundled_scenario_is_official(binary, tmp_path, scenario):
    """Each bundled scenario's log (0.5 s of it): every `foxglove.*` message validates against
    Foxglove's official schema of its name (vendored in foxglove_schemas/), the frames form the
    kinematic tree and the scene draws every body in its frame."""
    log = tmp_path / f"{scenario}.mcap"
    run = subprocess.run(
        [str(binary), "run", f"scenarios/{scenario}.toml", "--quiet", "--duration", str(SECONDS), "-o", str(log)],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    read = validate_log(log)
    foxglove = {t: n for t, n in read["names"].items() if n.startswith("foxglove.")}
    assert set(foxglove.values()) == set(OFFICIAL), foxglove
    checked = 0
    for topic, name in foxglove.items():
        official = json.loads((FOXGLOVE / OFFICIAL[name]).read_text())
        validator = jsonschema.validators.validator_for(official)(official)
        for _, message in read["messages"][topic]:
            validator.validate(message)
            checked += 1
    assert checked == read["counts"]["/tf"] + 1
    _, tf = read["messages"]["/tf"][-1]
    parent = {x["child_frame_id"]: x["parent_frame_id"] for x in tf["transforms"]}
    assert list(parent.values()).count("world") == 1
    for frame in parent:
        for _ in range(len(parent) + 1):
            frame = parent.get(frame, frame)
        assert frame == "world"
    [(_, scene)] = read["messages"]["/scene"]
    ids = [e["id"] for e in scene["entities"]]
    assert ids == [x["child_frame_id"] for x in tf["transforms"]][: len(ids)]
    assert all(e["frame_id"] in parent for e in scene["entities"])
    print(scenario, f"{checked} foxglove messages valid, {len(ids)} bodies drawn")


def test_the_foxglove_layout_names_what_the_logs_hold(binary, tmp_path):
    """docs/foxglove/smm-layout.json: its 3D panel follows `world` and shows `/scene`, and every
    plot path is a field of a message of a tracking scenario's log."""
    layout = json.loads((ROOT / "docs" / "foxglove" / "smm-layout.json").read_text())
    panels = layout["configById"]
    three_d = next(v for k, v in panels.items() if k.startswith("3D!"))
    assert three_d["followTfFrame"] == "world" and three_d["topics"]["/scene"]["visible"]
    log = tmp_path / "tracking.mcap"
    run = subprocess.run(
        [str(binary), "run", "scenarios/two_arm_tracking.toml", "--quiet", "--duration", "0.1", "-o", str(log)],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    read = validate_log(log)
    paths = [p["value"] for k, v in panels.items() if k.startswith("Plot!") for p in v["paths"]]
    assert paths
    for path in paths:
        topic, field = path.split(".", 1)
        name, _, index = field.partition("[")
        _, message = read["messages"][topic][0]
        value = message[name]
        if index:
            value = value[int(index.rstrip("]"))]
        assert isinstance(value, (int, float)), path
