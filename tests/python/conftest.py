"""What the tests of tests/python share: the `smm` binary, built once per session, and the
Pinocchio oracle's models (`oracle`)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BINARY = ROOT / "target" / "release" / "smm"
ORACLE = ROOT / "target" / "release" / "examples" / "dynamics_oracle"
MODELS = sorted((ROOT / "models").glob("*.toml"))
RANDOM_TREES = [(12, 5), (8, 11), (20, 2)]  # (bodies, seed)


@pytest.fixture(scope="session")
def binary() -> Path:
    build = subprocess.run(
        ["cargo", "build", "--release", "--locked", "--bin", "smm"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    if build.returncode != 0:
        pytest.fail(f"cargo build of smm failed:\n{build.stderr}", pytrace=False)
    return BINARY


@pytest.fixture(scope="session")
def oracle():
    """Builds the example once per session; `oracle(source)` is (its JSON, our `pydq.Model`,
    the Pinocchio twin), cached by source."""
    import pinocchio_twin as pt  # here, so that the tests without Pinocchio need no Pinocchio
    import pydq

    build = subprocess.run(
        ["cargo", "build", "--release", "--locked", "--example", "dynamics_oracle"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    if build.returncode != 0:
        pytest.fail(f"cargo build of the example failed:\n{build.stderr}", pytrace=False)
    cache = {}

    def run(source):
        if source not in cache:
            if isinstance(source, Path):
                args = (str(source),)
            else:
                bodies, seed = source
                args = ("--random-tree", str(bodies), "--seed", str(seed))
            out = subprocess.run(
                [str(ORACLE), *args], cwd=ROOT, check=True, capture_output=True, text=True
            )
            data = json.loads(out.stdout)
            if isinstance(source, Path):
                model = pydq.Model.load(source)
            else:
                model = pydq.Model.from_toml(data["toml"], data["name"])
            described = data["model"]
            # The twin is built from the example's description, the dynamics come from the
            # wheel: both must be the same model, in the same body and joint order.
            assert model.name == data["name"]
            assert model.dof == described["dof"]
            assert model.body_names == [b["name"] for b in described["bodies"]]
            assert model.joint_names == [j["name"] for j in described["joints"]]
            assert model.joint_types == [j["type"] for j in described["joints"]]
            cache[source] = (data, model, pt.Twin(described))
        return cache[source]

    return run
