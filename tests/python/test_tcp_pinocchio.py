"""A named frame as the tracker's end effector, against Pinocchio on the public URDFs of
models/example-robot-data/ (the Panda's `panda_hand_tcp`, the UR10's `tool0`, each merged into
its last body by fixed joints): at random states, base moving,

- the tracker's pose of the frame is Pinocchio's frame placement (`data.oMf`): given that
  placement as its reference, its pose errors are zero; given the placement of another frame
  (the Panda's flange `panda_link8`, the UR's `ee_link`), they are the distance and angle
  between the two frames;
- the frame's Jacobian (`Model.jacobian(x, frame)`, what a run's `/manipulability` uses) is
  `getFrameJacobian(..., LOCAL)`'s joint columns, and its manipulability Pinocchio's
  `√det(J Jᵀ)`;

to 1e-10 relative. The state maps and helpers are those of test_urdf_pinocchio.py.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pydq
import pytest

from test_urdf_pinocchio import URDFS, Pair, rel, sample, states

SAMPLES = 100
TOLERANCE = 1e-10
# The tool frame, and another frame on the same body.
FRAMES = {"panda": ("panda_hand_tcp", "panda_link8"), "ur10_robot": ("tool0", "ee_link")}


def placement(model, data, name):
    """Pinocchio's placement of frame `name` as our pose, after `framesForwardKinematics`."""
    oMf = data.oMf[model.getFrameId(name, pin.BODY)]
    quat = pin.Quaternion(oMf.rotation)
    return pydq.DualQuaternion.from_rotation_translation(
        [quat.w, quat.x, quat.y, quat.z], oMf.translation.tolist()
    ), oMf


@pytest.mark.parametrize("name", sorted(FRAMES))
def test_tracked_frame_matches_pinocchio(name):
    pair = Pair(URDFS / f"{name}.urdf")
    ours, model, data = pair.ours, pair.pin, pair.data
    tool, other = FRAMES[name]
    assert ours.frames and tool not in ours.body_names and other not in ours.body_names
    arm = [k for k, t in enumerate(ours.joint_types) if t == "R"]
    rng = np.random.default_rng(3)
    worst = {"pose": 0.0, "other frame": 0.0, "Jacobian": 0.0, "manipulability": 0.0}
    for _ in range(SAMPLES):
        x, q, _ = states(pair, sample(pair, rng, moving=True))
        pin.framesForwardKinematics(model, data, q)
        tool_pose, tool_placement = placement(model, data, tool)
        other_pose, other_placement = placement(model, data, other)
        for reference, key in ((tool_pose, "pose"), (other_pose, "other frame")):
            # The arm's revolute joints drive (the pose errors do not depend on which).
            tracker = pydq.PoseTracker(ours, 0, tool, end_effector_reference=reference, actuated=arm)
            tracker.step(x, 0.0)
            gap = tool_placement.actInv(other_placement) if key == "other frame" else pin.SE3.Identity()
            distance = np.linalg.norm(gap.translation)
            angle = np.linalg.norm(pin.log3(gap.rotation))
            errors = [tracker.position_error[1] - distance, tracker.attitude_error[1] - angle]
            worst[key] = max(worst[key], np.max(np.abs(errors)) / max(1.0, distance))
        pin.computeJointJacobians(model, data, q)
        theirs = pair.joint_columns(
            pin.getFrameJacobian(model, data, model.getFrameId(tool, pin.BODY), pin.LOCAL)
        )
        jac = np.asarray(ours.jacobian(x, tool))
        mine = np.vstack([jac[5:8], jac[1:4]])  # [v; ω], as Pinocchio's
        worst["Jacobian"] = max(worst["Jacobian"], rel(mine, theirs))
        w_pin = np.sqrt(max(np.linalg.det(theirs @ theirs.T), 0.0))
        worst["manipulability"] = max(
            worst["manipulability"], abs(ours.manipulability(x, tool) - w_pin) / max(w_pin, 1e-300)
        )
    print(f"\n{name} {tool}: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    for key, e in worst.items():
        assert e <= TOLERANCE, f"{name}: {key} differs by {e:.1e}"


def test_settings_take_the_frame_by_name():
    pair = Pair(URDFS / "panda.urdf")
    ours = pair.ours
    x, q, _ = states(pair, sample(pair, np.random.default_rng(5), moving=True))
    pin.framesForwardKinematics(pair.pin, pair.data, q)
    flange, _ = placement(pair.pin, pair.data, "panda_link8")
    settings = pydq.tracker_settings()
    settings.update(
        base=0,
        end_effector="panda_hand_tcp",
        actuators=[{"joint": f"panda_joint{k}"} for k in range(1, 8)],
        allocation={"method": "pseudoinverse"},
    )
    by_settings = pydq.PoseTracker.from_settings(ours, settings, end_effector_reference=flange)
    by_name = pydq.PoseTracker(
        ours, 0, "panda_hand_tcp", end_effector_reference=flange, actuated=list(range(7))
    )
    for tracker in (by_settings, by_name):
        tracker.step(x, 0.0)
    # The TCP is 0.1034 m from the flange (panda.urdf's panda_hand_tcp_joint).
    assert abs(by_settings.position_error[1] - 0.1034) < 1e-12
    assert np.array_equal(by_settings.position_error, by_name.position_error)
    assert np.array_equal(by_settings.attitude_error, by_name.attitude_error)
    # A frame sets the offset: giving both is refused; an unknown name lists the frames.
    with pytest.raises(ValueError, match="give one or the other"):
        pydq.PoseTracker.from_settings(ours, {**settings, "end_effector_offset": [1] + [0] * 7})
    with pytest.raises(ValueError, match='no body or frame named "tcp".*panda_hand_tcp'):
        ours.jacobian(x, "tcp")
