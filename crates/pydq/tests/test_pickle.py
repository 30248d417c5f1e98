"""Every pydq value pickles and deep-copies into an equal value; stateful objects refuse with
a message that says what to pickle instead; a Run carries its names and converts to pandas."""

import copy
import pickle

import numpy as np
import pytest

import pydq
from conftest import MODEL, ROOT

SCENARIO = ROOT / "scenarios" / "tracking_cbf.toml"


def roundtrips(value):
    return [pickle.loads(pickle.dumps(value)), copy.deepcopy(value), copy.copy(value)]


@pytest.fixture(scope="module")
def run():
    return pydq.simulate(SCENARIO, duration=0.2)


def test_algebra_values():
    q = pydq.Quaternion.from_axis_angle([0.0, 0.0, 1.0], 0.3)
    d = pydq.DualQuaternion.from_rotation_translation(q, [1.0, 2.0, 3.0])
    for a, b in [(q, c) for c in roundtrips(q)] + [(d, c) for c in roundtrips(d)]:
        assert a == b and type(a) is type(b)


def test_model_and_scenario(x0):
    model = pydq.Model.load(MODEL)
    for m in roundtrips(model):
        assert repr(m) == repr(model)
        assert np.array_equal(m.body_poses(x0), model.body_poses(x0))
    s = pydq.Scenario.load(SCENARIO).with_overrides({"duration": 0.1})
    for c in roundtrips(s):
        assert c == s and c.duration == 0.1 and c.model.name == "ur10e_rail"


@pytest.mark.parametrize("name", [
    "example-robot-data/panda.urdf", "panda_on_bus.toml", "two_arm_spacecraft_mounted.toml",
])
def test_urdf_and_mounted_models(name):
    """A URDF, and model files that mount URDFs, pickle and come back with the same dynamics."""
    model = pydq.Model.load(ROOT / "models" / name)
    rng = np.random.default_rng(3)
    x = model.initial_state(rng.uniform(-1, 1, model.dof), rng.uniform(-1, 1, model.dof))
    tau = rng.uniform(-1, 1, model.dof)
    for m in roundtrips(model):
        assert repr(m) == repr(model) and m.joint_names == model.joint_names
        assert np.array_equal(m.dynamics(x, tau)[0], model.dynamics(x, tau)[0])


def test_a_pickled_scenario_needs_no_file(tmp_path):
    model_file = tmp_path / "m.toml"
    model_file.write_text(MODEL.read_text())
    text = SCENARIO.read_text().replace("../models/ur10e_rail.toml", "m.toml")
    s = pydq.Scenario.from_toml(text, base_dir=tmp_path)
    data = pickle.dumps(s)
    model_file.unlink()
    back = pickle.loads(data)
    assert back == s and back.model.n_bodies == 8


def test_run_arrays_summary_and_names(run):
    for r in roundtrips(run):
        assert r.fields == run.fields and r.summary == run.summary
        for name in run.fields:
            a, b = run[name], r[name]
            assert (a == b) if isinstance(a, list) else np.array_equal(a, b, equal_nan=True)
        assert r.body_names == run.body_names and r.coordinate_names == run.coordinate_names
    assert run.body_names[0] == "base" and run.body_names[-1] == "wrist_3"
    assert run.coordinate_names == ["rail", "shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"]
    assert run.barrier_names == ["elbow", "wrist", "w_T"]


def test_errors_keep_their_message_and_run(tmp_path):
    try:
        pydq.Scenario.load(SCENARIO).with_overrides({"control.rat": 1})
    except pydq.SmmError as e:
        for c in [pickle.loads(pickle.dumps(e)), copy.deepcopy(e)]:
            assert type(c) is pydq.SmmError and str(c) == str(e) and "unknown field `rat`" in str(c)
    diverging = SCENARIO.read_text().replace("k = 3.0", "k = 1e9").replace("p = 3.0", "p = 1e9")
    (tmp_path / "d.toml").write_text(diverging.replace("../models/", str(ROOT / "models") + "/"))
    with pytest.raises(pydq.SmmError) as info:
        pydq.simulate(tmp_path / "d.toml", duration=2.0)
    back = pickle.loads(pickle.dumps(info.value))
    assert str(back) == str(info.value)
    assert np.array_equal(back.run.gamma, info.value.run.gamma, equal_nan=True)


def test_stateful_objects_refuse_with_what_to_pickle_instead():
    model = pydq.Model.load(MODEL)
    tracker = pydq.PoseTracker(model, "cart", "wrist_3")
    with pytest.raises(TypeError, match="PoseTracker.from_settings"):
        pickle.dumps(tracker)
    with pytest.raises(TypeError, match="PoseTracker.from_settings"):
        copy.deepcopy(tracker)


@pytest.mark.parametrize("make", [
    lambda: pydq.Reference.circle(),
    lambda: pydq.Reference.circle([2.0, 1.0, -0.08]),
    lambda: pydq.Reference.constant(
        pydq.DualQuaternion.from_rotation_translation(
            pydq.Quaternion.from_axis_angle([0, 0, 1], 0.4), [0.3, -0.2, 1.0])),
    lambda: pydq.Reference.point_to_point(
        pydq.DualQuaternion.identity(),
        pydq.DualQuaternion.from_rotation_translation(
            pydq.Quaternion.from_axis_angle([1, 0, 0], 0.7), [1.0, 0.5, 0.0]), 4.0),
], ids=["thesis circle", "circle elsewhere", "constant", "point to point"])
def test_references_pickle_and_copy_as_what_built_them(make):
    ref = make()
    for back in (pickle.loads(pickle.dumps(ref)), copy.deepcopy(ref)):
        assert type(back) is pydq.Reference and back is not ref
        for t in (0.0, 1.3, 2.9, 17.0):
            for a, b in zip(ref.sample(t), back.sample(t)):
                assert np.array_equal(a.to_array(), b.to_array())


def test_run_to_pandas(run):
    df = run.to_pandas()
    assert len(df) == len(run) and np.array_equal(df.index.to_numpy(), run.t)
    assert np.array_equal(df["gamma.elbow"].to_numpy(), run.gamma[:, 3])
    assert np.array_equal(df["barrier_h.w_T"].to_numpy(), run.barrier_h[:, 2])
    # body_poses (T, N, 8): body-major, then the 8 entries.
    assert np.array_equal(df["body_poses.wrist_3[3]"].to_numpy(), run.body_poses[:, 7, 3])
    assert np.array_equal(df["dual_pose_error[1][7]"].to_numpy(), run.dual_pose_error[:, 1, 7])
    assert list(df["qp_status"]) == run.qp_status


def test_a_log_read_back_names_its_bodies_and_joints(tmp_path):
    run = pydq.simulate(SCENARIO, duration=0.05, out=tmp_path / "r.mcap")
    back = pydq.read_mcap(tmp_path / "r.mcap")
    assert back.body_names == run.body_names and back.joint_names == run.joint_names
    assert back.barrier_names == run.barrier_names
    for r in roundtrips(back):
        assert r.metadata == back.metadata and r.complete and r.log == back.log
