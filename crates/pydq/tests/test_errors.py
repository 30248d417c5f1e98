"""Every error: Rust errors raise pydq.SmmError (a ValueError) with the Rust message; wrong
shapes raise ValueError, wrong dtypes and types TypeError; nothing crashes."""

import numpy as np
import pytest

import pydq
from conftest import ROOT
from pydq import DualQuaternion, Model, Quaternion


def test_smm_error_is_a_value_error():
    assert issubclass(pydq.SmmError, ValueError)
    assert pydq.SmmError.__module__ == "pydq"


def test_model_file_errors_carry_the_rust_message(tmp_path):
    with pytest.raises(pydq.SmmError, match="no_such_model.toml"):
        Model.load(tmp_path / "no_such_model.toml")
    with pytest.raises(pydq.SmmError, match=r"<string>:1:\d+"):
        Model.from_toml("name = ")
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[[body]]\nname = "base"\nmass = -1\n')
    with pytest.raises(pydq.SmmError, match="bad.toml"):
        Model.load(bad)
    with pytest.raises(TypeError):
        Model.load(3)


def test_state_shapes_and_dtypes(model, x0):
    with pytest.raises(ValueError, match=r"x: expected shape \(79,\), got \(78,\)"):
        model.dynamics(x0[:-1])
    with pytest.raises(ValueError, match="expected shape"):
        model.kinetic_energy(x0.reshape(1, -1))
    with pytest.raises(TypeError, match="float32"):
        model.dynamics(x0.astype(np.float32))
    with pytest.raises(TypeError, match="int64"):
        model.body_poses(np.zeros(79, dtype=np.int64))
    with pytest.raises(TypeError):
        model.dynamics({"x": 1})
    with pytest.raises(TypeError):
        model.dynamics(["a"] * 79)
    with pytest.raises(ValueError, match="tau: expected shape"):
        model.dynamics(x0, np.zeros(3))
    with pytest.raises(ValueError, match=r"wrenches: expected shape \(8, 8\)"):
        model.dynamics(x0, None, np.zeros(8))
    with pytest.raises(ValueError, match="gamma"):
        model.initial_state(np.zeros(2))
    with pytest.raises(ValueError, match="gamma_dot"):
        model.initial_state(np.zeros(7), np.zeros(8))


def test_non_finite_states_raise_smm_error(model, x0):
    x = x0.copy()
    x[10] = np.nan
    with pytest.raises(pydq.SmmError, match=r"x: entry 10 \(C order\) is non-finite \(NaN\)"):
        model.dynamics(x)
    # A strided view takes another read, refused the same way.
    with pytest.raises(pydq.SmmError, match=r"x: entry 10 \(C order\) is non-finite"):
        model.body_poses(np.repeat(x, 2)[::2])
    # A wrong shape is said before a non-finite entry.
    with pytest.raises(ValueError, match=r"x: expected shape \(79,\), got \(78,\)"):
        model.body_poses(x[:-1])
    with pytest.raises(pydq.SmmError, match="non-finite"):
        model.joint_accelerations(x0, np.full(7, np.inf))


def test_bodies(model, x0):
    with pytest.raises(ValueError, match="no body named"):
        model.jacobian(x0, "nope")
    with pytest.raises(ValueError, match="out of range"):
        model.jacobian(x0, 8)
    with pytest.raises(ValueError, match="out of range"):
        model.jacobian(x0, -1)
    with pytest.raises(TypeError):
        model.jacobian(x0, 1.5)


def test_algebra_errors():
    with pytest.raises(ValueError, match=r"expected shape \(4,\)"):
        Quaternion(np.zeros(3))
    with pytest.raises(ValueError, match=r"expected shape \(8,\)"):
        DualQuaternion(np.zeros((2, 4)))
    with pytest.raises(TypeError, match="complex128"):
        DualQuaternion(np.zeros(8, dtype=complex))
    with pytest.raises(TypeError):
        Quaternion("abcd")
    with pytest.raises(ValueError, match="axis"):
        Quaternion.from_axis_angle([0, 0, 0], 1.0)
    with pytest.raises(ValueError, match="frame"):
        DualQuaternion.from_rotation_translation(Quaternion(), [0, 0, 0], frame="world")
    with pytest.raises(ValueError, match="frame"):
        DualQuaternion().translation("world")
    with pytest.raises(pydq.SmmError, match="not a rigid transform"):
        DualQuaternion.from_matrix(2 * np.eye(4))
    with pytest.raises(ValueError, match=r"expected shape \(4, 4\)"):
        DualQuaternion.from_matrix(np.eye(3))
    with pytest.raises(TypeError):
        Quaternion() * "x"
    with pytest.raises(TypeError):
        DualQuaternion() + Quaternion()
    with pytest.raises(TypeError):
        Quaternion() + 1.0


def test_simulate_and_read_mcap_errors(tmp_path):
    with pytest.raises(pydq.SmmError, match="nope.toml"):
        pydq.simulate(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nduration = "long"\n')
    with pytest.raises(pydq.SmmError, match="bad.toml"):
        pydq.simulate(bad)
    scenario = ROOT / "scenarios" / "tracking_pinv.toml"
    for d in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="duration"):
            pydq.simulate(scenario, duration=d)
    with pytest.raises(pydq.SmmError):
        pydq.simulate(scenario, duration=0.01, out=tmp_path / "no_dir" / "x.mcap")
    with pytest.raises(pydq.SmmError):
        pydq.read_mcap(tmp_path / "missing.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(pydq.SmmError):
        pydq.read_mcap(junk)
