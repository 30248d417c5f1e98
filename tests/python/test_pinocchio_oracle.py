"""Our forward dynamics against Pinocchio's ABA, an independent rigid-body library.

`examples/dynamics_oracle.rs` prints a model, random consistent states and inputs, and our
accelerations; `pinocchio_twin.Twin` builds the same model in Pinocchio and runs `pin.aba` on
the same states. Every model in models/ is checked, and random trees with every joint type
(branched, declared out of depth-first order, with exogenous body wrenches).

Tolerances: 1e-8 for both, relative as `max |ours − Pinocchio| / ‖Pinocchio‖`, taken over the
arm-acceleration vector `Γ̈` and over the base dual acceleration `[v̇; ω̇]` separately. Both
libraries solve the same well-posed problem in double precision by O(N) recursions (ABA; our
leaves-first tree elimination), whose rounding grows with the spread of masses and lengths, not
with the condition number of the whole mass matrix (≈ 4e15 on the 1e12 kg rail base). Measured
over 1000 samples per model: arm ≤ 2e-13, base ≤ 6e-13. 1e-8 leaves four orders of headroom and
sits five orders below the smallest error a wrong convention produced (3e-3, sensitivity test).
The base's scale is set by its wrench and velocity-product terms; on the 1e12 kg rail base the
arm's reaction is ~1e-11 of it, so there the arm check is the one that tests the coupling.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import pinocchio_twin as pt

ROOT = Path(__file__).resolve().parents[2]
BINARY = ROOT / "target" / "release" / "examples" / "dynamics_oracle"
MODELS = sorted((ROOT / "models").glob("*.toml"))
RANDOM_TREES = [(12, 5), (8, 11), (20, 2)]  # (bodies, seed)
SAMPLES = 40
TOLERANCE_ARM = 1e-8
TOLERANCE_BASE = 1e-8


@pytest.fixture(scope="session")
def oracle():
    """Builds the example once per session, then runs it (results cached by arguments)."""
    build = subprocess.run(
        ["cargo", "build", "--release", "--locked", "--example", "dynamics_oracle"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    if build.returncode != 0:
        pytest.fail(f"cargo build of the example failed:\n{build.stderr}", pytrace=False)
    cache = {}

    def run(*args: str) -> dict:
        if args not in cache:
            out = subprocess.run(
                [str(BINARY), *args], cwd=ROOT, check=True, capture_output=True, text=True
            )
            cache[args] = json.loads(out.stdout)
        return cache[args]

    return run


def model_args(source) -> tuple[str, ...]:
    if isinstance(source, Path):
        return (str(source),)
    bodies, seed = source
    return ("--random-tree", str(bodies), "--seed", str(seed))


SOURCES = [pytest.param(m, id=m.stem) for m in MODELS] + [
    pytest.param(t, id=f"random-tree-{t[0]}-seed-{t[1]}") for t in RANDOM_TREES
]


def max_errors(twin: pt.Twin, samples: list, mistakes=frozenset()):
    errors = np.array([pt.relative_errors(twin, s, mistakes) for s in samples])
    return errors.max(axis=0)


def test_there_are_models_to_check():
    assert MODELS, "models/ holds no *.toml model"


@pytest.mark.parametrize("source", SOURCES)
def test_accelerations_match_pinocchio(oracle, source):
    data = oracle(*model_args(source), "--samples", str(SAMPLES), "--seed", "7")
    twin = pt.Twin(data["model"])
    arm, base = max_errors(twin, data["samples"])
    print(f"\n{data['name']}: max relative error arm {arm:.1e}, base {base:.1e}")
    assert arm <= TOLERANCE_ARM
    assert base <= TOLERANCE_BASE


@pytest.mark.parametrize("source", SOURCES)
def test_rest_without_input_does_not_accelerate(oracle, source):
    data = oracle(*model_args(source), "--samples", "5", "--seed", "3", "--rest")
    twin = pt.Twin(data["model"])
    for sample in data["samples"]:
        assert not any(sample["gamma_dot"]) and not any(sample["joint_actuation"])
        arm_pin, base_pin = twin.aba(sample)
        arm_ours, base_ours = pt.ours(sample)
        for a in (arm_pin, base_pin, arm_ours, base_ours):
            assert np.all(np.abs(a) <= 1e-12)


def _kinds(data: dict) -> set[str]:
    return {j["type"] for j in data["model"]["joints"]}


NEEDS = {"s_angle_order": "S", "s_torque_as_rates": "S", "c_actuation_order": "C"}


@pytest.mark.parametrize("mistake", pt.MISTAKES)
@pytest.mark.parametrize("source", SOURCES)
def test_comparison_detects_a_wrong_convention(oracle, source, mistake):
    """The same comparison, with one convention of the mapping deliberately wrong, must fail
    by far: the agreement above is not an artefact of a lenient check."""
    data = oracle(*model_args(source), "--samples", str(SAMPLES), "--seed", "7")
    if NEEDS[mistake] not in _kinds(data):
        pytest.skip(f"no {NEEDS[mistake]} joint in {data['name']}")
    twin = pt.Twin(data["model"])
    arm, base = max_errors(twin, data["samples"], {mistake})
    print(f"\n{data['name']} with {mistake}: arm {arm:.1e}, base {base:.1e}")
    assert max(arm / TOLERANCE_ARM, base / TOLERANCE_BASE) > 1e4
