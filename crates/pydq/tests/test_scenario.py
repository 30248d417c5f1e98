"""pydq.Scenario: a scenario as a value. Files, TOML text and dicts give the same scenario;
overrides by dotted keys (numpy scalars included) give what the file with that value gives, and
are refused as the file would be; a scenario carries its model; simulate takes it."""

import re

import numpy as np
import pytest

import pydq
from conftest import MODEL, ROOT

SCENARIO = ROOT / "scenarios" / "tracking_cbf.toml"


@pytest.fixture(scope="module")
def base():
    return pydq.Scenario.load(SCENARIO)


def test_text_dict_and_file_give_the_same_scenario(base):
    from_text = pydq.Scenario.from_toml(base.to_toml(), base_dir=SCENARIO.parent, origin=str(SCENARIO))
    assert from_text == base
    d = base.to_dict()
    assert d["control"]["tracker"]["allocation"]["barriers"][2]["name"] == "w_T" and d["duration"] == 40.0
    from_dict = pydq.Scenario.from_dict(d, base_dir=SCENARIO.parent)
    assert from_dict.to_dict() == d
    assert from_dict.model.name == "ur10e_rail"
    # The model path is resolved from base_dir: elsewhere it is not found.
    with pytest.raises(pydq.SmmError, match="cannot read"):
        pydq.Scenario.from_dict(d, base_dir=ROOT)


def test_overrides_with_numpy_values_are_the_file_with_those_values(base):
    o = base.with_overrides(
        {
            "duration": np.float64(0.001) * 1000,
            "control.rate": np.int64(500),
            "control.tracker.allocation.barriers.w_T.condition.h_min": np.float64(0.001),
            "control.end_effector_reference.center": np.array([0.4, 1.0, -0.1]),
        }
    )
    text = SCENARIO.read_text().replace("duration = 40.0", "duration = 1.0")
    text = re.sub(r"(?m)^rate = 1000\b", "rate = 500", text)  # [control]'s, not [log]'s 100
    text = re.sub(r"h_min = (?:5e-3|0\.005)\b", "h_min = 0.001", text)  # w_T's
    text = text.replace("center = [0.5, 1.0, -0.08]", "center = [0.4, 1.0, -0.1]")
    edited = pydq.Scenario.from_toml(text, base_dir=SCENARIO.parent)
    assert o.to_dict() == edited.to_dict()
    assert o.duration == 1.0 and o.origin == str(SCENARIO)
    assert o.to_dict()["control"]["tracker"]["allocation"]["barriers"][2]["condition"]["h_min"] == 0.001
    # The base is a value: unchanged.
    assert base.duration == 40.0


def test_bad_overrides_are_refused_as_in_a_file(base):
    with pytest.raises(pydq.SmmError, match=r"unknown field `rat`, expected one of `rate`"):
        base.with_overrides({"control.rat": 5})
    with pytest.raises(pydq.SmmError, match=r"no item `wirst`.*`elbow`, `wrist`, `w_T`"):
        base.with_overrides({"control.tracker.allocation.barriers.wirst.condition.alpha": 1.0})
    with pytest.raises(pydq.SmmError, match=r"override `control.rate = -5`: `rate` must be positive"):
        base.with_overrides({"control.rate": -5})
    with pytest.raises(pydq.SmmError, match=r"invalid type: string \"x\", expected a number"):
        base.with_overrides({"duration": "x"})
    with pytest.raises(TypeError, match="has no TOML value"):
        base.with_overrides({"duration": None})
    with pytest.raises(TypeError, match="expected a dict"):
        base.with_overrides([("duration", 1.0)])


def test_a_scenario_carries_its_model(base):
    model = pydq.Model.load(MODEL)
    text = base.to_toml().replace("../models/ur10e_rail.toml", "nowhere.toml")
    # The model given replaces the file the text names, which is not read.
    s = pydq.Scenario.from_toml(text, model=model).with_overrides({"duration": 0.2})
    assert s.model.name == "ur10e_rail"
    again = base.with_model(model)
    assert again.model.n_bodies == 8


def test_the_initial_state_is_the_runs(base):
    # x(0) = [q_base, Γ, 𝒴]: the first sample of a run has its base pose and Γ; the model
    # builds the same state from [initial]'s values.
    moved = base.with_overrides({"initial.gamma_dot": [0.1, 0, 0.2, 0, 0, 0, -0.1]})
    x0 = moved.initial_state
    run = pydq.simulate(moved, duration=1e-9)
    d = moved.model.dof
    assert np.array_equal(x0[8 : 8 + d], run.gamma[0])
    assert np.array_equal(x0[:8], run.body_poses[0, 0])
    again = moved.model.initial_state(run.gamma[0], [0.1, 0, 0.2, 0, 0, 0, -0.1])
    assert np.allclose(x0, again, rtol=0, atol=1e-15)
    assert not np.allclose(x0, base.initial_state)  # the rates are in it


def test_simulate_takes_a_scenario_or_a_path(base):
    short = base.with_overrides({"duration": 0.3})
    a = pydq.simulate(short)
    b = pydq.simulate(SCENARIO, duration=0.3)
    assert np.array_equal(a.gamma, b.gamma) and len(a) == 31
    assert a.summary["manipulability_min"] == b.summary["manipulability_min"]


def test_a_sweep_of_the_w_t_margin_without_files(base):
    """The sweep of docs/campaigns.md: a larger margin keeps w_T higher."""
    minima = []
    for h_min in [1e-3, 2e-2]:
        overrides = {"duration": 6.0, "control.tracker.allocation.barriers.w_T.condition.h_min": h_min}
        run = pydq.simulate(base.with_overrides(overrides))
        minima.append(dict(run.summary["barrier_min"])["w_T"])
    assert minima[0] != minima[1]


def test_a_perturbed_plant_and_the_nominal_controller(base):
    # The study's ±10 % inertial error: the plant's masses move, the controller's model does not.
    perturbed = base.with_overrides(
        {"plant.perturbation": [{"name": "all", "body": "*", "mass_scale": 1.1}], "duration": 0.05}
    )
    assert perturbed.controller_model.total_mass == base.model.total_mass
    assert np.isclose(perturbed.plant_model.total_mass, 1.1 * base.model.total_mass, rtol=1e-14)
    again = perturbed.with_overrides({"plant.perturbation.all.mass_scale": 1.0})
    assert again.plant_model.total_mass == base.model.total_mass
    run = pydq.simulate(perturbed)
    assert run.complete
    # A zero perturbation runs as none does, to the last bit.
    nominal = pydq.simulate(base.with_overrides({"duration": 0.05}))
    assert np.array_equal(pydq.simulate(again).joint_actuation, nominal.joint_actuation)
    with pytest.raises(pydq.SmmError, match="not positive definite"):
        base.with_overrides(
            {"plant.perturbation": [{"body": "wrist_3", "inertia_add": [[-1, 0, 0], [0, 0, 0], [0, 0, 0]]}]}
        )
    with pytest.raises(pydq.SmmError, match="control.model"):
        base.with_overrides({"control.model": "../models/two_arm_spacecraft.toml"})
