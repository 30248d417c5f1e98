"""Mimic joints enforced as couplings, against Pinocchio's own mimic joints.

Ours: the public Panda and Baxter URDFs (models/example-robot-data/) mounted with
`mimic = "coupled"` on a bus body of a model file written here, so that every `<mimic>` is a
coupling `Γ_f = m Γ_l + o` held by the dynamics (`smm_dynamics::coupling`). Pinocchio's:
`pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer(), mimic=True)`, whose mimic joints have
no coordinate of their own, with the bus's inertia added to the root link's body (the mount
is at the identity, so the bus's centre of mass is the root link's origin, its axes the root
link's). Pinocchio's ABA does not take mimic joints; its mass matrix and nonlinear effects do,
so its accelerations are `M⁻¹ (τ − c)` with the follower's torque moved onto its leader
(`τ_l + m τ_f`, the power of the pair).

At 300 random states (half with the base moving), the joint and base accelerations under random
torques, the kinetic energy (`½ vᵀ M v` with Pinocchio's mass matrix, as its own kinetic energy
does not take mimic joints) and every link's pose agree to 1e-10 relative; the followers'
coordinates and accelerations are their leaders' through the coupling. The same comparison
against the independent-joint model fails by far: the agreement is the coupling's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pydq
import pytest
from test_urdf_pinocchio import Pair, adjoint, link_pose_gap, pose_of, rel, sample

ROOT = Path(__file__).resolve().parents[2]
URDFS = ROOT / "models" / "example-robot-data"
BUS_MASS = 40.0
BUS_INERTIA = np.diag([4.0, 5.0, 6.0])
SAMPLES = 150
TOLERANCE = 1e-10
ROOT_LINKS = {"panda": "panda_link0", "baxter": "base"}


def model_file(tmp_path: Path, robot: str, mimic: str) -> Path:
    path = tmp_path / f"{robot}_{mimic}.toml"
    inertia = ", ".join(f"[{', '.join(str(x) for x in row)}]" for row in BUS_INERTIA)
    path.write_text(
        f'name = "{robot}_{mimic}"\n\n[[body]]\nname = "bus"\nmass = {BUS_MASS}\n'
        f"inertia = [{inertia}]\n\n[[mount]]\n"
        f'urdf = "{URDFS / f"{robot}.urdf"}"\nbody = "bus"\nmimic = "{mimic}"\n'
    )
    return path


class MimicPair(Pair):
    """Our coupled model and Pinocchio's mimic model of one URDF on the bus, and the map
    between their states (`Pair`'s, which skips the mimic joints' coordinates)."""

    def __init__(self, tmp_path: Path, robot: str, mimic: str = "coupled"):
        urdf = URDFS / f"{robot}.urdf"
        theirs = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer(), mimic=True)
        theirs.inertias[1] = theirs.inertias[1] + pin.Inertia(BUS_MASS, np.zeros(3), BUS_INERTIA)
        ours = pydq.Model.load(model_file(tmp_path, robot, mimic))
        super().__init__(urdf, ours, theirs, ROOT_LINKS[robot])
        names = self.ours.joint_names
        # Pinocchio's mimic joints: (our coordinate of the follower, of its leader, multiplier).
        self.mimics = []
        for k, (name, joint) in enumerate(zip(names, self.joints)):
            if joint.nq == 0:
                m = self.pin.mimicking_joints, self.pin.mimicked_joints
                index = list(m[0]).index(self.pin.getJointId(name))
                leader = self.pin.names[m[1][index]]
                self.mimics.append((k, names.index(leader)))


def errors(pair: MimicPair, s, couplings) -> dict:
    ours, model, data = pair.ours, pair.pin, pair.data
    # Ours sets each follower from its leader; Pinocchio has no follower coordinate.
    for follower, leader, multiplier, offset in couplings:
        f, lead = ours.joint_names.index(follower), ours.joint_names.index(leader)
        s["gamma"][f] = multiplier * s["gamma"][lead] + offset
        s["gamma_dot"][f] = multiplier * s["gamma_dot"][lead]
    base_dq = pydq.DualQuaternion.from_rotation_translation(
        s["rotation"].tolist(), s["translation"].tolist()
    )
    x = ours.initial_state(
        s["gamma"].tolist(),
        s["gamma_dot"].tolist(),
        base_pose=base_dq,
        base_velocity=pydq.DualQuaternion.pure(s["omega"].tolist(), s["v"].tolist()),
    )
    q = pair.q(pose_of(base_dq.to_array()), s["gamma"])
    v = pair.v(s["omega"], s["v"], s["gamma_dot"])
    tau = np.zeros(model.nv)
    for joint, t in zip(pair.joints, s["tau"]):
        if joint.nv == 1:
            tau[joint.idx_v] += t
    for follower, leader, multiplier, _ in couplings:
        f = ours.joint_names.index(follower)
        tau[pair.joints[ours.joint_names.index(leader)].idx_v] += multiplier * s["tau"][f]
    out = {}
    acc, gamma_ddot = ours.joint_accelerations(x, s["tau"].tolist())
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    ddq = np.linalg.solve(mass, tau - pin.nonLinearEffects(model, data, q, v))
    kept = [k for k, j in enumerate(pair.joints) if j.nv == 1]
    out["joint accelerations"] = rel(
        np.asarray(gamma_ddot)[kept], ddq[[pair.joints[k].idx_v for k in kept]]
    )
    w_dot, v_dot = adjoint(pair.base_in_root, np.asarray(acc[1:4]), np.asarray(acc[5:8]))
    out["base acceleration"] = rel(np.concatenate([v_dot, w_dot]), ddq[:6])
    # Pinocchio's kinetic energy does not take mimic joints; its mass matrix does.
    out["kinetic energy"] = rel(ours.kinetic_energy(x), 0.5 * v @ mass @ v)
    out["link poses"] = link_pose_gap(pair, x, q)
    # The followers move with their leaders.
    worst = 0.0
    for follower, leader, multiplier, _ in couplings:
        f, lead = ours.joint_names.index(follower), ours.joint_names.index(leader)
        scale = max(abs(gamma_ddot[lead]), 1.0)
        worst = max(worst, abs(gamma_ddot[f] - multiplier * gamma_ddot[lead]) / scale)
    out["follower accelerations"] = worst
    return out


def worst_errors(pair: MimicPair, couplings, samples: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    worst: dict = {}
    for _ in range(samples):
        for moving in (False, True):
            for key, e in errors(pair, sample(pair, rng, moving), couplings).items():
                worst[key] = max(worst.get(key, 0.0), e)
    return worst


@pytest.mark.parametrize("robot", sorted(ROOT_LINKS))
def test_coupled_mimic_joints_match_pinocchio(tmp_path, robot):
    pair = MimicPair(tmp_path, robot)
    couplings = pair.ours.couplings
    # Every <mimic> of the URDF is a coupling, and Pinocchio sees the same ones.
    assert len(couplings) == len(pair.mimics) > 0
    names = pair.ours.joint_names
    assert sorted((names.index(f), names.index(lead)) for f, lead, _, _ in couplings) == sorted(
        pair.mimics
    )
    assert not any("mimics" in w for w in pair.ours.warnings)
    worst = worst_errors(pair, couplings, SAMPLES, 23)
    print(f"\n{robot} (coupled): " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    for key, e in worst.items():
        assert e <= TOLERANCE, f"{robot}: {key} differs by {e:.1e} relative"


def test_the_independent_model_disagrees_with_pinocchios_mimic_model(tmp_path):
    coupled = MimicPair(tmp_path, "panda")
    independent = MimicPair(tmp_path, "panda", mimic="independent")
    assert independent.ours.couplings == []
    assert any("mimics" in w for w in independent.ours.warnings)
    # The same states, with the follower set from its leader, but no coupling force.
    worst = worst_errors(independent, coupled.ours.couplings, 10, 5)
    assert worst["joint accelerations"] > 1e4 * TOLERANCE
    assert worst["follower accelerations"] > 1e4 * TOLERANCE


def test_a_mimic_choice_other_than_independent_or_coupled_is_refused(tmp_path):
    path = model_file(tmp_path, "panda", "enforced")
    with pytest.raises(Exception, match=r'"independent".*"coupled"'):
        pydq.Model.load(path)
