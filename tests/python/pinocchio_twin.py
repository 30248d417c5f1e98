"""Pinocchio twins of smm models, built from the JSON of `examples/dynamics_oracle.rs`, and
the same samples evaluated by our wheel `pydq` (`ours`).

Conventions mapped here (see docs/design.md and the example's docs):

- Body frames sit at the CoM. Body b of our depth-first order is carried by Pinocchio joint
  b + 1 (0 is the universe, 1 the free flyer at the base CoM), so our order, already
  depth-first, is Pinocchio's order of addition.
- A joint's placement in its parent *Pinocchio joint* frame is the parent body's pose in its
  own joint frame (that joint's `pose_child_joint`, identity for the base) composed with the
  joint's `pose_joint_parent`; each body's inertia is attached at `pose_child_joint`.
- Our base dual velocity `ω + ε v` (body axes) is Pinocchio's LOCAL free-flyer `[v; ω]`, and
  its dual acceleration the free flyer's `ddq`. A pydq 8-vector is `[real; dual]`, each
  `[w, x, y, z]`: a pose `q + ε ½ r q`, a velocity or acceleration `ω + ε v`, a wrench `f + ε τ`.
- Joints: R -> RZ, P -> PZ, S -> SphericalZYX with q = [ψ, θ, φ] (our Γ = [φ, θ, ψ] reversed),
  C -> composite RZ + PZ with q = [θ, z] (our Γ order), U -> Translation.
- Our reduced actuation (Table 2.11) is a wrench in joint axes: R τ_z, P f_z, S τ (3),
  C [f_z, τ_z], U f (3). Pinocchio's generalized force is S(q)ᵀ [f; τ], with the joint's own
  motion subspace S(q) — so the S joint's torque is not reinterpreted as Euler-angle forces.

`mistakes` deliberately breaks one mapping, to show the comparison would notice:
"s_angle_order" (S angles not reversed), "c_actuation_order" (C actuation read as [τ_z, f_z]),
"s_torque_as_rates" (S torque passed as Euler-angle generalized forces).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    import pydq

MISTAKES = ("s_angle_order", "c_actuation_order", "s_torque_as_rates")


def se3(pose: dict) -> pin.SE3:
    """Pose `q_{Y/X}` (rotation [w, x, y, z], translation in X axes) as X <- Y."""
    w, x, y, z = pose["rotation"]
    rot = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
    return pin.SE3(rot, np.asarray(pose["translation"], dtype=float))


def _joint_model(kind: str) -> pin.JointModel:
    if kind == "R":
        return pin.JointModelRZ()
    if kind == "P":
        return pin.JointModelPZ()
    if kind == "S":
        return pin.JointModelSphericalZYX()
    if kind == "C":
        composite = pin.JointModelComposite(pin.JointModelRZ())
        composite.addJoint(pin.JointModelPZ())
        return composite
    if kind == "U":
        return pin.JointModelTranslation()
    raise ValueError(f"unknown joint type {kind!r}")


def _inertia(body: dict) -> pin.Inertia:
    return pin.Inertia(float(body["mass"]), np.zeros(3), np.asarray(body["inertia"], dtype=float))


class Twin:
    """A Pinocchio model of one smm model, and the maps between their states and inputs."""

    def __init__(self, model_json: dict):
        self.json = model_json
        self.joints = model_json["joints"]
        bodies = model_json["bodies"]
        model = pin.Model()
        model.gravity = pin.Motion.Zero()
        base = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
        model.appendBodyToJoint(base, _inertia(bodies[0]), pin.SE3.Identity())
        # body index -> (Pinocchio joint carrying it, the body's pose in that joint's frame)
        carrier = {0: (base, pin.SE3.Identity())}
        self.ids = []
        for j, joint in enumerate(self.joints):
            assert joint["child"] == j + 1, "joint j must have child body j + 1"
            parent_id, parent_in_joint = carrier[joint["parent"]]
            placement = parent_in_joint * se3(joint["pose_joint_parent"])
            jid = model.addJoint(parent_id, _joint_model(joint["type"]), placement, joint["name"])
            child_in_joint = se3(joint["pose_child_joint"])
            model.appendBodyToJoint(jid, _inertia(bodies[joint["child"]]), child_in_joint)
            carrier[joint["child"]] = (jid, child_in_joint)
            self.ids.append(jid)
        assert self.ids == list(range(2, len(self.joints) + 2))
        assert model.nv == 6 + model_json["dof"]
        self.model = model
        self.data = model.createData()
        self.carrier = carrier

    # --- state and input maps -------------------------------------------------------------

    def _coords(self, ours: list[float], mistakes: frozenset) -> np.ndarray:
        """Our Γ-ordered per-joint vector (Γ, Γ̇ or Γ̈) in Pinocchio's order, and back."""
        out = np.empty(len(ours))
        for joint in self.joints:
            k, kind = joint["gamma_offset"], joint["type"]
            d = {"R": 1, "P": 1, "S": 3, "C": 2, "U": 3}[kind]
            block = np.asarray(ours[k : k + d], dtype=float)
            if kind == "S" and "s_angle_order" not in mistakes:
                block = block[::-1]
            out[k : k + d] = block
        return out

    def configuration(self, sample: dict, mistakes=frozenset()) -> np.ndarray:
        pose = sample["base_pose"]
        w, x, y, z = pose["rotation"]
        base = np.concatenate([pose["translation"], [x, y, z, w]])
        return np.concatenate([base, self._coords(sample["gamma"], mistakes)])

    def velocity(self, sample: dict, mistakes=frozenset()) -> np.ndarray:
        twist = sample["base_velocity"]
        base = np.concatenate([twist["linear"], twist["angular"]])
        return np.concatenate([base, self._coords(sample["gamma_dot"], mistakes)])

    def torque(self, q: np.ndarray, sample: dict, mistakes=frozenset()) -> np.ndarray:
        """Generalized forces: the base wrench [f; τ], then S(q)ᵀ [f; τ] per joint from our
        reduced actuation in joint axes. Needs Pinocchio's joint data at q (computed here)."""
        pin.forwardKinematics(self.model, self.data, q)
        wrench = sample["base_wrench"]
        tau = [np.concatenate([wrench["force"], wrench["torque"]])]
        act = sample["joint_actuation"]
        for joint, jid in zip(self.joints, self.ids):
            k, kind = joint["gamma_offset"], joint["type"]
            w6 = np.zeros(6)  # [f; τ] in the joint's moving frame
            if kind == "R":
                w6[5] = act[k]
            elif kind == "P":
                w6[2] = act[k]
            elif kind == "S":
                w6[3:] = act[k : k + 3]
            elif kind == "C":
                f_z, t_z = act[k], act[k + 1]
                if "c_actuation_order" in mistakes:
                    f_z, t_z = t_z, f_z
                w6[2], w6[5] = f_z, t_z
            elif kind == "U":
                w6[:3] = act[k : k + 3]
            motion_subspace = np.asarray(self.data.joints[jid].S).reshape(6, -1)
            if kind == "S" and "s_torque_as_rates" in mistakes:
                tau.append(np.asarray(act[k : k + 3], dtype=float)[::-1])
            else:
                tau.append(motion_subspace.T @ w6)
        return np.concatenate(tau)

    def external_forces(self, sample: dict) -> list:
        """Our exogenous body wrenches (about each CoM, body axes) as forces in the frames of
        the Pinocchio joints that carry the bodies."""
        fext = [pin.Force.Zero() for _ in range(self.model.njoints)]
        for b, wrench in enumerate(sample["body_wrenches"], start=1):
            jid, body_in_joint = self.carrier[b]
            force = pin.Force(np.asarray(wrench["force"]), np.asarray(wrench["torque"]))
            fext[jid] = fext[jid] + body_in_joint.act(force)
        return fext

    def aba(self, sample: dict, mistakes=frozenset()):
        """Pinocchio's ABA on our sample: (arm accelerations in our Γ order, base [v̇; ω̇])."""
        mistakes = frozenset(mistakes)
        q = self.configuration(sample, mistakes)
        v = self.velocity(sample, mistakes)
        tau = self.torque(q, sample, mistakes)
        ddq = pin.aba(self.model, self.data, q, v, tau, self.external_forces(sample))
        return self._coords(ddq[6:], mistakes), np.array(ddq[:6])


def ours(model: pydq.Model, sample: dict):
    """Our results through the wheel: (Γ̈, base [v̇; ω̇]) of `model` on `sample`."""
    import pydq  # here, so that the twin alone (benches/pinocchio_aba.py) needs no wheel

    pose = sample["base_pose"]
    twist = sample["base_velocity"]
    x = model.initial_state(
        sample["gamma"],
        sample["gamma_dot"],
        base_pose=pydq.DualQuaternion.from_rotation_translation(
            pose["rotation"], pose["translation"]
        ),
        base_velocity=pydq.DualQuaternion.pure(twist["angular"], twist["linear"]),
    )
    wrenches = np.zeros((model.n_bodies, 8))
    for b, wrench in enumerate(sample["body_wrenches"], start=1):
        wrenches[b] = pydq.DualQuaternion.pure(wrench["force"], wrench["torque"]).to_array()
    base = sample["base_wrench"]
    acc, gamma_ddot = model.joint_accelerations(
        x,
        sample["joint_actuation"],
        wrenches,
        pydq.DualQuaternion.pure(base["force"], base["torque"]),
    )
    return np.asarray(gamma_ddot), np.concatenate([acc[5:8], acc[1:4]])


def relative_errors(twin: Twin, model: pydq.Model, sample: dict, mistakes=frozenset()):
    """Max-abs differences of the arm and base accelerations, each over the norm of
    Pinocchio's vector (returns the raw difference where that norm is zero)."""
    arm_pin, base_pin = twin.aba(sample, mistakes)
    arm_ours, base_ours = ours(model, sample)

    def rel(a, b):
        scale = np.linalg.norm(b)
        diff = np.max(np.abs(a - b)) if a.size else 0.0
        return diff / scale if scale > 0 else diff

    return rel(arm_ours, arm_pin), rel(base_ours, base_pin)
