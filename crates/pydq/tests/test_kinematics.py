"""pydq.Kinematics: one state's forward kinematics, computed by update(x), read many times. Its
reads are the Model's own at the same state, bit for bit; a failed update keeps the last."""

import copy
import pickle

import numpy as np
import pytest

import pydq

from conftest import ROOT

PANDA = ROOT / "models" / "panda_on_bus.toml"


def moved(model, x, k):
    """x with joint k's coordinate moved by 0.4 and the velocities rebuilt (5.6)."""
    d = model.dof
    gamma = x[8 : 8 + d].copy()
    gamma[k] += 0.4
    return model.initial_state(gamma, x[8 + d + 8 : 8 + d + 8 + d] * 0.0)


def test_reads_are_the_models_at_the_last_update(model, x0):
    kin = pydq.Kinematics(model)
    assert kin.update(x0) is None
    poses = model.body_poses(x0)
    assert np.array_equal(kin.body_poses(), poses)
    for b in range(model.n_bodies):
        assert np.array_equal(kin.pose(b), poses[b])
        assert np.array_equal(kin.jacobian(b), model.jacobian(x0, b))
    assert np.array_equal(kin.pose("wrist_3"), poses[-1])
    assert np.array_equal(kin.x, x0)
    # Another state: every read follows it (nothing kept from the first).
    x1 = moved(model, x0, 3)
    kin.update(x1)
    assert np.array_equal(kin.body_poses(), model.body_poses(x1))
    assert np.array_equal(kin.jacobian("wrist_3"), model.jacobian(x1, "wrist_3"))
    assert not np.allclose(kin.body_poses(), poses)
    # Given at construction, the state is updated at once.
    assert np.array_equal(pydq.Kinematics(model, x1).body_poses(), kin.body_poses())


def test_named_frames_are_their_bodies_poses_times_their_offsets():
    panda = pydq.Model.load(PANDA)
    x = panda.initial_state(np.linspace(-0.6, 0.8, panda.dof), np.linspace(0.2, -0.3, panda.dof))
    kin = pydq.Kinematics(panda, x)
    poses = kin.body_poses()
    # A body's name is the body's own frame (its centre of mass), as everywhere in pydq; the
    # others are frames on their bodies.
    bodies = set(panda.body_names)
    offsets = [(n, b, o) for n, b, o in panda.frames if n not in bodies]
    assert "panda_hand_tcp" in [n for n, _, _ in offsets]
    for name, body, offset in offsets:
        expected = pydq.DualQuaternion(poses[body]) * pydq.DualQuaternion(offset)
        assert np.allclose(kin.pose(name), expected.to_array(), rtol=0, atol=1e-15), name
        assert not np.allclose(kin.pose(name), poses[body]), name
        assert np.array_equal(kin.jacobian(name), panda.jacobian(x, name)), name
    for name in bodies:
        assert np.array_equal(kin.pose(name), poses[panda.body_names.index(name)])


def test_refusals_keep_the_last_state(model, x0):
    kin = pydq.Kinematics(model)
    for read in (kin.body_poses, lambda: kin.pose(0), lambda: kin.jacobian(0)):
        with pytest.raises(pydq.SmmError, match=r"call update\(x\) first"):
            read()
    assert kin.x is None
    kin.update(x0)
    poses = kin.body_poses()
    not_unit = x0.copy()
    not_unit[0] = 2.0
    nan = x0.copy()
    nan[9] = np.nan
    for bad, error in [
        (x0[:-1], ValueError),
        (not_unit, pydq.SmmError),
        (nan, pydq.SmmError),
        ("x", TypeError),
    ]:
        with pytest.raises(error):
            kin.update(bad)
        assert np.array_equal(kin.body_poses(), poses)
        assert np.array_equal(kin.x, x0)
    with pytest.raises(ValueError, match="no body"):
        kin.pose("no_such_body")
    with pytest.raises(ValueError, match="out of range"):
        kin.jacobian(model.n_bodies)


def test_x_is_a_copy(model, x0):
    kin = pydq.Kinematics(model, x0)
    kin.x[10] = 5.0
    assert np.array_equal(kin.x, x0)


def test_pickles_and_copies_with_its_state(model, x0):
    kin = pydq.Kinematics(model, x0)
    for other in (pickle.loads(pickle.dumps(kin)), copy.deepcopy(kin), copy.copy(kin)):
        assert np.array_equal(other.body_poses(), kin.body_poses())
        assert np.array_equal(other.x, x0)
    empty = pickle.loads(pickle.dumps(pydq.Kinematics(model)))
    assert empty.x is None and empty.model.n_bodies == model.n_bodies
