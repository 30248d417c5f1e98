"""What the tests of tests/python share: the `smm` binary, built once per session."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BINARY = ROOT / "target" / "release" / "smm"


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
