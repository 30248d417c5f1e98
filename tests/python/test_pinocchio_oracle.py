"""Our forward dynamics, through the wheel `pydq`, against Pinocchio's ABA, an independent
rigid-body library.

`examples/dynamics_oracle.rs` describes each model as the Pinocchio twin needs it (masses,
body-axes inertias, joint poses in our depth-first order); `pinocchio_twin.Twin` builds the same
model in Pinocchio. Our side is the wheel: each model file is loaded with `pydq.Model.load`, each
random tree (every joint type, branched, declared out of depth-first order), drawn by the
example as a model file, with `pydq.Model.from_toml`. Random consistent states and inputs (with
exogenous body wrenches) are drawn here with a seeded numpy generator; `pydq`'s
`joint_accelerations` and `pin.aba` evaluate them. Every model in models/ is checked.

Tolerances: 1e-8 for both, relative as `max |ours − Pinocchio| / ‖Pinocchio‖`, taken over the
arm-acceleration vector `Γ̈` and over the base dual acceleration `[v̇; ω̇]` separately. Both
libraries solve the same well-posed problem in double precision by O(N) recursions (ABA; our
articulated-body algorithm), whose rounding grows with the spread of masses and lengths, not
with the condition number of the whole mass matrix (≈ 4e15 on the 1e12 kg rail base). Measured
over 1000 samples per model: arm ≤ 3e-13, base ≤ 6e-13. 1e-8 leaves four orders of headroom and
sits five orders below the smallest error a wrong convention produced (2e-3, sensitivity test).
The base's scale is set by its wrench and velocity-product terms; on the 1e12 kg rail base the
arm's reaction is ~1e-11 of it, so there the arm check is the one that tests the coupling.
"""

from __future__ import annotations

import numpy as np
import pydq
import pytest

import pinocchio_twin as pt
from conftest import MODELS, RANDOM_TREES

SAMPLES = 40
TOLERANCE_ARM = 1e-8
TOLERANCE_BASE = 1e-8


def random_samples(model: pydq.Model, count: int, seed: int, rest: bool = False) -> list:
    """`count` random states and inputs: base pose (uniform attitude, position in ±2 m) and
    base dual velocity in ±1, `Γ` in ±1.2 (the S joints' pitch stays 0.37 rad away from gimbal
    lock), `Γ̇` in ±1, joint actuation (Table 2.11 order, joint axes) and base wrench in ±10,
    exogenous wrenches on bodies 1.. in ±2. `rest` zeroes velocities, actuation and wrenches,
    so both libraries must answer zero accelerations."""
    rng = np.random.default_rng(seed)
    scale = 0.0 if rest else 1.0
    d, n = model.dof, model.n_bodies

    def sym(a, size=3):
        return (a * rng.uniform(-1.0, 1.0, size)).tolist()

    samples = []
    for _ in range(count):
        rotation = rng.normal(size=4)  # uniform on the unit sphere of quaternions
        samples.append(
            {
                "base_pose": {
                    "rotation": (rotation / np.linalg.norm(rotation)).tolist(),
                    "translation": sym(2.0),
                },
                "base_velocity": {"angular": sym(scale), "linear": sym(scale)},
                "gamma": sym(1.2, d),
                "gamma_dot": sym(scale, d),
                "joint_actuation": sym(10.0 * scale, d),
                "base_wrench": {"force": sym(10.0 * scale), "torque": sym(10.0 * scale)},
                "body_wrenches": [
                    {"force": sym(2.0 * scale), "torque": sym(2.0 * scale)} for _ in range(n - 1)
                ],
            }
        )
    return samples


SOURCES = [pytest.param(m, id=m.stem) for m in MODELS] + [
    pytest.param(t, id=f"random-tree-{t[0]}-seed-{t[1]}") for t in RANDOM_TREES
]


def max_errors(twin: pt.Twin, model: pydq.Model, samples: list, mistakes=frozenset()):
    errors = np.array([pt.relative_errors(twin, model, s, mistakes) for s in samples])
    return errors.max(axis=0)


def test_there_are_models_to_check():
    assert MODELS, "models/ holds no *.toml model"


def test_random_trees_have_every_joint_type(oracle):
    for tree in RANDOM_TREES:
        _, model, _ = oracle(tree)
        assert set(model.joint_types) == set("RPSCU")


@pytest.mark.parametrize("source", SOURCES)
def test_accelerations_match_pinocchio(oracle, source):
    data, model, twin = oracle(source)
    arm, base = max_errors(twin, model, random_samples(model, SAMPLES, 7))
    print(f"\n{data['name']}: max relative error arm {arm:.1e}, base {base:.1e}")
    assert arm <= TOLERANCE_ARM
    assert base <= TOLERANCE_BASE


@pytest.mark.parametrize("source", SOURCES)
def test_rest_without_input_does_not_accelerate(oracle, source):
    _, model, twin = oracle(source)
    for sample in random_samples(model, 5, 3, rest=True):
        assert not any(sample["gamma_dot"]) and not any(sample["joint_actuation"])
        arm_pin, base_pin = twin.aba(sample)
        arm_ours, base_ours = pt.ours(model, sample)
        for a in (arm_pin, base_pin, arm_ours, base_ours):
            assert np.all(np.abs(a) <= 1e-12)


NEEDS = {"s_angle_order": "S", "s_torque_as_rates": "S", "c_actuation_order": "C"}


@pytest.mark.parametrize("mistake", pt.MISTAKES)
@pytest.mark.parametrize("source", SOURCES)
def test_comparison_detects_a_wrong_convention(oracle, source, mistake):
    """The same comparison, with one convention of the mapping deliberately wrong, must fail
    by far: the agreement above is not an artefact of a lenient check."""
    data, model, twin = oracle(source)
    if NEEDS[mistake] not in model.joint_types:
        pytest.skip(f"no {NEEDS[mistake]} joint in {data['name']}")
    arm, base = max_errors(twin, model, random_samples(model, SAMPLES, 7), {mistake})
    print(f"\n{data['name']} with {mistake}: arm {arm:.1e}, base {base:.1e}")
    assert max(arm / TOLERANCE_ARM, base / TOLERANCE_BASE) > 1e4
