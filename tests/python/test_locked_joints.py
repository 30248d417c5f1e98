"""`lock` of a `[[mount]]` (docs/models.md): a locked joint is a constraint Γ_j = v, Γ̇_j = 0 on
the robot that keeps the joint, so the model with joints locked must be the full model
restricted to the remaining coordinates. Checked on the Franka Panda on its bus, with joint 3
and both fingers locked at values off zero (so that the locked pose is composed into the fixed
joint, not just dropped), at random states with the base moving:

- every link frame's pose equals the full model's at the same coordinates with the locked
  ones at their values;
- the joint-space mass matrix (CRBA) is the full one's principal submatrix on the base and the
  remaining joints;
- the nonlinear effects are the full one's rows on them, with the locked rates zero;

each to 1e-12 relative. Two models built apart (one with fixed joints merged into bodies, one
with the joints moving), so the identities fail if the locked pose or the lumped inertia is
wrong; a lock at another value than the full model's is checked to fail them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pydq
import pytest

ROOT = Path(__file__).resolve().parents[2]
URDF = ROOT / "models" / "example-robot-data" / "panda.urdf"
LOCKED = {"panda_joint3": 0.4, "panda_finger_joint1": 0.013, "panda_finger_joint2": 0.031}
SAMPLES = 50


def mounted(tmp_path: Path, lock: str) -> pydq.Model:
    """models/panda_on_bus.toml with `lock` (a TOML inline table, or "") added to its mount."""
    text = (ROOT / "models" / "panda_on_bus.toml").read_text()
    relative = 'urdf = "example-robot-data/panda.urdf"'
    assert relative in text
    text = text.replace(relative, f'urdf = "{URDF.as_posix()}"') + "\n" + lock + "\n"
    path = tmp_path / f"panda_{abs(hash(lock))}.toml"
    path.write_text(text)
    return pydq.Model.load(str(path))


def inline(values: dict) -> str:
    return "lock = { " + ", ".join(f"{k} = {v!r}" for k, v in values.items()) + " }"


def link_poses(model: pydq.Model, x) -> dict:
    """Every URDF link frame's pose (8-vector) at state x: its body's pose times the frame's pose
    in the body. (Bodies differ between the models: a locked joint merges its child link into
    its parent's body, whose frame moves to the lumped centre of mass.)"""
    poses = model.body_poses(x)
    return {name: (pydq.DualQuaternion(poses[body]) * pydq.DualQuaternion(pose)).to_array()
            for name, body, pose in model.frames}


def compare(full: pydq.Model, locked: pydq.Model, values: dict, rng) -> float:
    """The largest relative disagreement of poses, mass matrix and nonlinear effects."""
    kept = [full.joint_names.index(n) for n in locked.joint_names]
    rows = list(range(6)) + [6 + j for j in kept]
    worst = 0.0
    for _ in range(SAMPLES):
        gamma = rng.uniform(-1.0, 1.0, len(kept))
        gamma_dot = rng.uniform(-1.0, 1.0, len(kept))
        twist = rng.uniform(-0.5, 0.5, 8)
        twist[[0, 4]] = 0.0
        g_full = np.zeros(full.dof)
        gd_full = np.zeros(full.dof)
        g_full[kept], gd_full[kept] = gamma, gamma_dot
        for name, v in values.items():
            g_full[full.joint_names.index(name)] = v
        x_full = full.initial_state(g_full, gd_full, base_velocity=twist)
        x = locked.initial_state(gamma, gamma_dot, base_velocity=twist)
        theirs = link_poses(full, x_full)
        for name, ours in link_poses(locked, x).items():
            worst = max(worst, min(np.max(np.abs(ours - theirs[name])), np.max(np.abs(ours + theirs[name]))))
        m_full = full.mass_matrix(x_full)[np.ix_(rows, rows)]
        worst = max(worst, np.max(np.abs(locked.mass_matrix(x) - m_full)) / np.max(np.abs(m_full)))
        n_full = full.nonlinear_effects(x_full)[rows]
        n = locked.nonlinear_effects(x)
        worst = max(worst, np.max(np.abs(n - n_full)) / (1.0 + np.max(np.abs(n_full))))
    return worst


def test_a_locked_joint_is_the_full_model_constrained(tmp_path):
    full = mounted(tmp_path, "")
    locked = mounted(tmp_path, inline(LOCKED))
    assert locked.dof == full.dof - 3
    assert not set(LOCKED) & set(locked.joint_names)
    assert compare(full, locked, LOCKED, np.random.default_rng(3)) < 1e-12


def test_the_comparison_sees_a_wrong_locked_value(tmp_path):
    full = mounted(tmp_path, "")
    locked = mounted(tmp_path, inline(LOCKED))
    wrong = dict(LOCKED, panda_joint3=0.41)
    assert compare(full, locked, wrong, np.random.default_rng(3)) > 1e-4


def test_the_bundled_braked_panda_is_the_panda_locked():
    bundled = pydq.Model.load(str(ROOT / "models" / "panda_braked_on_bus.toml"))
    full = pydq.Model.load(str(ROOT / "models" / "panda_on_bus.toml"))
    values = {"panda_joint3": 0.0, "panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}
    assert compare(full, bundled, values, np.random.default_rng(5)) < 1e-12


@pytest.mark.parametrize(
    "lock, message",
    [
        ("lock = { panda_joint9 = 0.0 }", r"no joint `panda_joint9` to lock \(its movable joints: panda_joint1, "),
        ("lock = { panda_joint4 = 0.5 }", r"joint `panda_joint4`: the locked value 0.5 is outside its limits \[-3.0718, -0.0698\]"),
        ("lock = { panda_hand_joint = 0.0 }", r"joint `panda_hand_joint` is fixed: only revolute, continuous and prismatic"),
        ("lock = { panda_joint1 = nan }", r"joint `panda_joint1`: the locked value NaN is not finite"),
    ],
)
def test_a_bad_lock_is_refused_with_its_reason(tmp_path, lock, message):
    with pytest.raises(ValueError, match=r"mount of .*`lock`: " + message):
        mounted(tmp_path, lock)
