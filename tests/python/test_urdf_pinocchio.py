"""The URDF importer against Pinocchio's own URDF parser, on public URDFs nobody on this
project wrote (models/example-robot-data/: a UR10, the Franka Panda with its prismatic fingers
on ±Y, and Baxter, two arms and a head in one tree).

Our side: `pydq.Model.load(urdf)`. Pinocchio's: `pin.buildModelFromUrdf(urdf,
pin.JointModelFreeFlyer())`, gravity zero, mimic joints independent (its default, and ours).

Conventions mapped here:
- Our base body frame sits at the root's lumped centre of mass with the root link's axes; its
  frame `root link` (`Model.frames`) gives the root link's pose in it, `T_{o_1,L}`. Pinocchio's
  free flyer is the root link frame, so `q_base = T_{I,o_1} T_{o_1,L}` and its local twist
  `[v; ω]` is ours moved by the constant adjoint of `T_{L,o_1}`, as is the base acceleration.
- Joints are matched by name (Pinocchio orders a link's children by joint name, we by file
  order). A continuous joint has `nq = 2` in Pinocchio (cos, sin).
- A link's pose is its frame's: our body pose composed with the frame's pose in the body.
- The tool frame's Jacobian: ours is the body Jacobian of the frame's body (body axes, at the
  CoM, `ω + ε v`) moved to the frame; Pinocchio's is `getFrameJacobian(..., LOCAL)`'s joint
  columns `[v; ω]`.

At 1000 random states with the base at rest and 1000 with it moving, the joint and base
accelerations under random torques, the kinetic energy, every link's pose and the tool frames'
Jacobians agree to 1e-10 relative (`max |ours − Pinocchio| / ‖Pinocchio‖`). A second test
turns one finger axis of the Panda around in our copy only and checks that the comparison
then fails by far: the agreement is not an artefact of a lenient check.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin
import pydq
import pytest

ROOT = Path(__file__).resolve().parents[2]
URDFS = ROOT / "models" / "example-robot-data"
TOOLS = {
    "ur10_robot": ["tool0"],
    "panda": ["panda_hand_tcp"],
    "baxter": ["left_gripper", "right_gripper"],
}
SAMPLES = 1000
TOLERANCE = 1e-10


def quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def pose_of(dq8) -> tuple[np.ndarray, np.ndarray]:
    """(R, p) of a pose 8-vector `r + ε ½ p r` ([w, x, y, z] each)."""
    r, d = np.asarray(dq8[:4]), np.asarray(dq8[4:])
    p = 2.0 * quat_mul(d, r * np.array([1.0, -1.0, -1.0, -1.0]))[1:]
    rot = pin.Quaternion(r[0], r[1], r[2], r[3]).normalized().toRotationMatrix()
    return rot, p


def compose(a, b):
    return a[0] @ b[0], a[0] @ b[1] + a[1]


def inverse(a):
    return a[0].T, -a[0].T @ a[1]


def adjoint(pose, omega, v):
    """A twist (ω, v) given in frame B at B's origin, in frame A at A's origin, for the pose
    (R, p) of B in A."""
    rot, p = pose
    w = rot @ omega
    return w, rot @ v + np.cross(p, w)


def rel(ours, theirs) -> float:
    ours, theirs = np.ravel(ours), np.ravel(theirs)
    scale = np.linalg.norm(theirs)
    diff = np.max(np.abs(ours - theirs)) if ours.size else 0.0
    return diff / scale if scale > 0 else diff


class Pair:
    """Our model and Pinocchio's of one URDF, and the map between their states."""

    def __init__(self, path: Path, ours=None, theirs=None, root_link=None):
        """The pair of the URDF at `path`, or of the models `ours` and `theirs` (Pinocchio's)
        whose root link `root_link` is on our base body."""
        self.ours = ours or pydq.Model.load(path)
        self.pin = theirs or pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        self.pin.gravity = pin.Motion.Zero()
        self.data = self.pin.createData()
        self.frames = {name: (body, pose_of(pose)) for name, body, pose in self.ours.frames}
        root = root_link or self.ours.body_names[0]
        body, self.root_in_base = self.frames[root]
        assert body == 0
        self.base_in_root = inverse(self.root_in_base)
        names = self.ours.joint_names
        assert sorted(names) == sorted(self.pin.names[2:]), "the same joints"
        self.joints = [self.pin.joints[self.pin.getJointId(n)] for n in names]
        self.links = [f.name for f in self.pin.frames if f.type == pin.FrameType.BODY]
        assert set(self.links) == set(self.frames), "every link is one of our frames"

    def q(self, base, gamma):
        rot, p = compose(base, self.root_in_base)
        quat = pin.Quaternion(rot)
        q = np.zeros(self.pin.nq)
        q[:3] = p
        q[3:7] = [quat.x, quat.y, quat.z, quat.w]
        for joint, g in zip(self.joints, gamma):
            if joint.nq == 1:
                q[joint.idx_q] = g
            elif joint.nq == 2:  # continuous: (cos, sin); a mimic joint has none
                q[joint.idx_q : joint.idx_q + 2] = [np.cos(g), np.sin(g)]
        return q

    def v(self, omega, vel, rates):
        w, lin = adjoint(self.base_in_root, omega, vel)
        out = np.zeros(self.pin.nv)
        out[:3], out[3:6] = lin, w
        for joint, r in zip(self.joints, rates):
            if joint.nv == 1:  # a mimic joint has none
                out[joint.idx_v] = r
        return out

    def joint_columns(self, matrix):
        return matrix[:, [j.idx_v for j in self.joints]]


def sample(pair: Pair, rng, moving: bool):
    d = pair.ours.dof
    rotation = rng.normal(size=4)
    rotation /= np.linalg.norm(rotation)
    translation = rng.uniform(-2.0, 2.0, 3)
    speed = 1.0 if moving else 0.0
    return {
        "rotation": rotation,
        "translation": translation,
        "omega": speed * rng.uniform(-1.0, 1.0, 3),
        "v": speed * rng.uniform(-1.0, 1.0, 3),
        "gamma": rng.uniform(-1.2, 1.2, d),
        "gamma_dot": rng.uniform(-1.0, 1.0, d),
        "tau": rng.uniform(-10.0, 10.0, d),
    }


def states(pair: Pair, s):
    """The state of one sample: ours `x`, Pinocchio's `q`, `v`."""
    base_dq = pydq.DualQuaternion.from_rotation_translation(
        s["rotation"].tolist(), s["translation"].tolist()
    )
    x = pair.ours.initial_state(
        s["gamma"].tolist(),
        s["gamma_dot"].tolist(),
        base_pose=base_dq,
        base_velocity=pydq.DualQuaternion.pure(s["omega"].tolist(), s["v"].tolist()),
    )
    base = pose_of(base_dq.to_array())
    return x, pair.q(base, s["gamma"]), pair.v(s["omega"], s["v"], s["gamma_dot"])


def link_pose_gap(pair, x, q) -> float:
    """The relative difference of every link's pose (rotation matrix and position)."""
    model, data = pair.pin, pair.data
    pin.framesForwardKinematics(model, data, q)
    poses = pair.ours.body_poses(x)
    mine, theirs = [], []
    for link in pair.links:
        body, in_body = pair.frames[link]
        rot, p = compose(pose_of(poses[body]), in_body)
        placement = data.oMf[model.getFrameId(link, pin.BODY)]
        mine.append(np.concatenate([rot.ravel(), p]))
        theirs.append(np.concatenate([placement.rotation.ravel(), placement.translation]))
    return rel(np.array(mine), np.array(theirs))


def errors(pair: Pair, s) -> dict:
    """The relative errors of one sample, per quantity."""
    ours, model, data = pair.ours, pair.pin, pair.data
    x, q, v = states(pair, s)
    tau = np.zeros(model.nv)
    for joint, t in zip(pair.joints, s["tau"]):
        tau[joint.idx_v] = t
    out = {}
    # Accelerations.
    acc, gamma_ddot = ours.joint_accelerations(x, s["tau"].tolist())
    ddq = pin.aba(model, data, q, v, tau)
    out["joint accelerations"] = rel(gamma_ddot, ddq[[j.idx_v for j in pair.joints]])
    w_dot, v_dot = adjoint(pair.base_in_root, np.asarray(acc[1:4]), np.asarray(acc[5:8]))
    out["base acceleration"] = rel(np.concatenate([v_dot, w_dot]), ddq[:6])
    # Kinetic energy.
    out["kinetic energy"] = rel(ours.kinetic_energy(x), pin.computeKineticEnergy(model, data, q, v))
    out["link poses"] = link_pose_gap(pair, x, q)
    # Tool frames' Jacobians (joint columns, [v; ω] in the frame's axes at its origin).
    pin.computeJointJacobians(model, data, q)
    worst = 0.0
    for tool in pair.tools:
        body, in_body = pair.frames[tool]
        jac = np.asarray(ours.jacobian(x, body))
        frame_from_body = inverse(in_body)
        cols = [adjoint(frame_from_body, jac[1:4, c], jac[5:8, c]) for c in range(jac.shape[1])]
        mine = np.array([np.concatenate([lin, ang]) for ang, lin in cols]).T
        theirs = pin.getFrameJacobian(model, data, model.getFrameId(tool, pin.BODY), pin.LOCAL)
        worst = max(worst, rel(mine, pair.joint_columns(theirs)))
    out["tool Jacobian"] = worst
    return out


@pytest.fixture(scope="module")
def pairs():
    cache = {}

    def get(name, path=None):
        if name not in cache or path is not None:
            pair = Pair(path or URDFS / f"{name}.urdf")
            pair.tools = TOOLS[name]
            if path is not None:
                return pair
            cache[name] = pair
        return cache[name]

    return get


def worst_errors(pair: Pair, samples: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    worst: dict = {}
    for k in range(samples):
        for moving in (False, True):
            for key, e in errors(pair, sample(pair, rng, moving)).items():
                worst[key] = max(worst.get(key, 0.0), e)
    return worst


EXPORTED = [m for m in sorted((ROOT / "models").glob("*.toml")) if m.stem != "scu_chain"]


@pytest.mark.parametrize("model", EXPORTED, ids=[m.stem for m in EXPORTED])
def test_exported_models_match_pinocchio(binary, tmp_path, model):
    """`smm export` of each bundled model (but scu_chain, whose S, C and U joints become
    chains with other coordinates), opened by Pinocchio: the same comparison, 100 states each
    way. With tests/export.rs (the export read back is our model) this is our model in
    Pinocchio."""
    out = tmp_path / f"{model.stem}.urdf"
    subprocess.run(
        [str(binary), "export", str(model), "-o", str(out)], check=True, capture_output=True
    )
    pair = Pair(out)
    pair.tools = [pair.ours.body_names[-1]]
    worst = worst_errors(pair, 100, 13)
    print(f"\n{model.stem} exported: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    for key, e in worst.items():
        assert e <= TOLERANCE, f"{model.stem}: {key} differs by {e:.1e} relative"


@pytest.mark.parametrize("name", sorted(TOOLS))
def test_urdf_dynamics_and_kinematics_match_pinocchio(pairs, name):
    pair = pairs(name)
    worst = worst_errors(pair, SAMPLES, 11)
    print(f"\n{name}: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    for key, e in worst.items():
        assert e <= TOLERANCE, f"{name}: {key} differs by {e:.1e} relative"


def test_robots_have_what_the_comparison_needs(pairs):
    panda = pairs("panda")
    fingers = [n for n, t in zip(panda.ours.joint_names, panda.ours.joint_types) if t == "P"]
    assert fingers == ["panda_finger_joint1", "panda_finger_joint2"]
    assert any("mimics" in w for w in panda.ours.warnings)
    baxter = pairs("baxter")
    # Two arms in one tree: both grippers hang from the base through separate branches.
    left, right = (baxter.frames[t][0] for t in TOOLS["baxter"])
    assert left != right and left > 0 and right > 0


def test_comparison_detects_a_turned_finger_axis(pairs, tmp_path):
    text = (URDFS / "panda.urdf").read_text()
    turned = text.replace('<axis xyz="0 -1 0"/>', '<axis xyz="0 1 0"/>')
    assert turned != text
    ours_path = tmp_path / "panda.urdf"
    ours_path.write_text(turned)
    pair = pairs("panda")
    wrong = Pair(ours_path)
    wrong.tools = TOOLS["panda"]
    wrong.pin, wrong.data = pair.pin, pair.data  # Pinocchio keeps the true axis
    wrong.joints = [pair.pin.joints[pair.pin.getJointId(n)] for n in wrong.ours.joint_names]
    worst = worst_errors(wrong, 20, 5)
    assert worst["link poses"] > 1e4 * TOLERANCE
    assert worst["joint accelerations"] > 1e4 * TOLERANCE
