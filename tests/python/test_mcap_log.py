"""The MCAP run log read with the official `mcap` package (PyPI), every message validated
against the JSON Schema stored in the file.

`examples/write_sample_log.rs` writes a short synthetic log of the thesis's UR10e (real forward
kinematics, every channel filled); this test reads it with `make_reader(validate_crcs=True)`,
checks each stored schema is a valid JSON Schema with a description on every field (of the
`smm.*` schemas: the official Foxglove ones leave some undescribed), validates every message
with `jsonschema`, checks that the `/tf` schema is Foxglove's official `FrameTransforms.json`
(vendored in `foxglove_schemas/`), and checks the metadata and the summary section.
`validate_log` is written to be reused on the CLI's own logs.
"""

from __future__ import annotations

import json
import subprocess
from collections import Counter
from pathlib import Path

import jsonschema
import pytest
from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parents[2]
FOXGLOVE = Path(__file__).resolve().parent / "foxglove_schemas"
BINARY = ROOT / "target" / "release" / "examples" / "write_sample_log"
SECONDS, RATE = 2.0, 50.0
SAMPLES = int(SECONDS * RATE)
TOPICS = [
    "/joints", "/actuation", "/reactions", "/tracking", "/energy", "/manipulability",
    "/barriers", "/qp", "/phase", "/tf", "/summary", "/scene",
]
ONCE = ("/summary", "/scene")


@pytest.fixture(scope="session")
def sample_log(tmp_path_factory) -> Path:
    """Builds the example once, then writes the log."""
    build = subprocess.run(
        ["cargo", "build", "--release", "--locked", "--example", "write_sample_log"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    if build.returncode != 0:
        pytest.fail(f"cargo build of the example failed:\n{build.stderr}", pytrace=False)
    path = tmp_path_factory.mktemp("mcap") / "sample.mcap"
    run = subprocess.run(
        [str(BINARY), str(path), str(SECONDS), str(RATE)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    print(run.stdout.strip())
    return path


def undescribed(schema: dict, where: str = "") -> list[str]:
    """Fields of `schema` (nested properties and array items) without a description."""
    missing = []
    for name, prop in schema.get("properties", {}).items():
        if not prop.get("description"):
            missing.append(f"{where}.{name}")
        missing += undescribed(prop, f"{where}.{name}")
    items = schema.get("items")
    if isinstance(items, dict):
        missing += undescribed(items, f"{where}[]")
    return missing


def validate_log(path: Path) -> dict:
    """Reads `path` with the official reader (CRCs checked) and validates every message against
    its channel's stored schema. Returns what was read: schemas by topic, message counts by
    topic, the decoded messages by topic, the metadata and the MCAP summary."""
    schemas: dict[str, dict] = {}
    names: dict[str, str] = {}
    validators: dict[int, jsonschema.protocols.Validator] = {}
    counts: Counter[str] = Counter()
    messages: dict[str, list] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for schema, channel, message in reader.iter_messages():
            assert schema is not None, channel.topic
            assert schema.encoding == "jsonschema", channel.topic
            assert channel.message_encoding == "json", channel.topic
            if channel.id not in validators:
                doc = json.loads(schema.data)
                cls = jsonschema.validators.validator_for(doc)
                cls.check_schema(doc)
                if not schema.name.startswith("foxglove."):
                    assert undescribed(doc) == [], (channel.topic, undescribed(doc))
                validators[channel.id] = cls(doc)
                schemas[channel.topic] = doc
                names[channel.topic] = schema.name
            value = json.loads(message.data)
            validators[channel.id].validate(value)
            assert message.log_time == message.publish_time
            counts[channel.topic] += 1
            messages.setdefault(channel.topic, []).append((message.log_time, value))
    return {
        "schemas": schemas,
        "names": names,
        "counts": counts,
        "messages": messages,
        "metadata": metadata,
        "summary": summary,
    }


def test_every_message_validates_against_its_schema(sample_log):
    read = validate_log(sample_log)
    print({topic: n for topic, n in read["counts"].items()})
    assert sorted(read["counts"]) == sorted(TOPICS)
    for topic in TOPICS:
        assert read["counts"][topic] == (1 if topic in ONCE else SAMPLES), topic
    for topic, schema in read["schemas"].items():
        if read["names"][topic].startswith("smm."):
            assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema", topic
        else:
            assert "$schema" not in schema, topic  # as Foxglove's own


def test_frames_schema_is_foxglove_official_one(sample_log):
    """The logged `foxglove.FrameTransforms` schema equals the official file (as JSON values,
    key order aside), its items the official `FrameTransform.json` (but for the file's
    `$comment`), and every `/tf` message validates against the official file itself."""
    read = validate_log(sample_log)
    official = json.loads((FOXGLOVE / "FrameTransforms.json").read_text())
    assert read["schemas"]["/tf"] == official
    item = json.loads((FOXGLOVE / "FrameTransform.json").read_text())
    del item["$comment"]
    assert read["schemas"]["/tf"]["properties"]["transforms"]["items"] == item
    cls = jsonschema.validators.validator_for(official)
    cls.check_schema(official)
    validator = cls(official)
    for _, tf in read["messages"]["/tf"]:
        validator.validate(tf)
    assert len(read["messages"]["/tf"]) == SAMPLES


def test_frames_are_foxglove_frame_transforms(sample_log):
    read = validate_log(sample_log)
    assert read["names"]["/tf"] == "foxglove.FrameTransforms"
    assert read["names"]["/summary"] == "smm.Summary"
    log_time, tf = read["messages"]["/tf"][-1]
    frames = [x["child_frame_id"] for x in tf["transforms"]]
    assert frames[:3] == ["base", "cart", "shoulder"]
    assert "rail" in frames and "wrist_3" in frames
    # The kinematic tree: the base in world, the rail's joint frame in the base, the cart in the
    # rail's frame; every chain of parents ends at world.
    parent = {x["child_frame_id"]: x["parent_frame_id"] for x in tf["transforms"]}
    assert [parent["base"], parent["rail"], parent["cart"]] == ["world", "base", "rail"]
    for frame in parent:
        for _ in range(len(parent) + 1):
            frame = parent.get(frame, frame)
        assert frame == "world"
    stamp = tf["transforms"][0]["timestamp"]
    assert stamp["sec"] * 10**9 + stamp["nsec"] == log_time
    for x in tf["transforms"]:
        q = x["rotation"]
        assert abs(q["x"] ** 2 + q["y"] ** 2 + q["z"] ** 2 + q["w"] ** 2 - 1.0) < 1e-12


def test_scene_is_foxglove_official_scene_update(sample_log):
    """`/scene`: one `foxglove.SceneUpdate` at t = 0, its schema the official
    `SceneUpdate.json`, an entity per body in that body's `/tf` frame (frame-locked), each with
    its equivalent-inertia box."""
    read = validate_log(sample_log)
    official = json.loads((FOXGLOVE / "SceneUpdate.json").read_text())
    assert read["schemas"]["/scene"] == official
    assert read["names"]["/scene"] == "foxglove.SceneUpdate"
    [(log_time, scene)] = read["messages"]["/scene"]
    assert log_time == 0
    jsonschema.validators.validator_for(official)(official).validate(scene)
    _, tf = read["messages"]["/tf"][0]
    bodies = ["base", "cart", "shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3"]
    assert [e["id"] for e in scene["entities"]] == bodies
    assert [e["frame_id"] for e in scene["entities"]] == bodies
    frames = {x["child_frame_id"] for x in tf["transforms"]}
    for e in scene["entities"]:
        assert e["frame_locked"] and e["frame_id"] in frames
        assert len(e["cubes"]) == 1 and all(v > 0 for v in e["cubes"][0]["size"].values())


def test_metadata_and_summary_section(sample_log):
    read = validate_log(sample_log)
    meta = read["metadata"]
    assert set(meta) == {"scenario", "smm"}
    assert meta["scenario"]["name"] == "synthetic"
    assert set(meta["scenario"]) == {"name", "origin", "text"}
    assert "ur10e_rail" in meta["scenario"]["text"]
    assert meta["smm"]["version"]

    summary = read["summary"]
    assert summary is not None and summary.statistics is not None
    stats = summary.statistics
    assert stats.message_count == 10 * SAMPLES + 2  # and /summary, /scene
    assert stats.metadata_count == 2
    assert stats.chunk_count >= 1
    topics = {c.topic for c in summary.channels.values()}
    assert topics == set(TOPICS)
    assert {s.name for s in summary.schemas.values()} >= {"foxglove.FrameTransforms", "smm.Joints"}
    assert len(summary.chunk_indexes) == stats.chunk_count
    by_topic = {summary.channels[i].topic: n for i, n in stats.channel_message_counts.items()}
    assert by_topic == dict(read["counts"])

    (_, run), = read["messages"]["/summary"]
    assert run["scenario"] == "synthetic" and run["outcome"] == "completed"
    assert run["simulated_time"] == pytest.approx(SECONDS - 1 / RATE)
