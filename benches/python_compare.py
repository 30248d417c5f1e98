"""pydq beside Pinocchio and DQ Robotics, all called from Python, timed in one run.

    cargo build --release --example dynamics_oracle     # the twin's model and state
    .venv/bin/pip install -r benches/python-requirements.txt
    .venv/bin/python benches/python_compare.py [--target 0.05] [--repeats 15]

Pinocchio (`pin`) runs on the Pinocchio twin of `models/ur10e_rail.toml` that
`tests/python/test_pinocchio_oracle.py` checks (`tests/python/pinocchio_twin.py`: free flyer
of 1.02e12 kg + rail + UR10e, zero gravity), on one random consistent state from
`examples/dynamics_oracle` (seed 1); pydq runs on the same model in the same state, and the
script first checks that both give the same arm accelerations, end-effector pose and
end-effector angular Jacobian. DQ Robotics (`dqrobotics`, where it imports) runs on a UR10e
as a 6-DOF standard-DH `DQ_SerialManipulatorDH` — a different model from our 7-DOF rail +
arm, so those rows compare the cost of comparable calls, not the same computation.

Every time is the median over `--repeats` runs of the mean time per call in a run of n calls
(n chosen so that one run takes about `--target` seconds), as `timeit` does, in µs. Each
library is called as a user would call it, so each row carries that library's Python call
overhead; the floor rows (an empty Python function, a trivial numpy op, each library's
cheapest call) show how large it is. Installs nothing; not run in CI (this shared 2-core
machine drifts ±30 % between runs: compare the ratios of one run).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

import pydq

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import pinocchio_twin as pt  # noqa: E402

try:
    import dqrobotics
    from dqrobotics import DQ
    from dqrobotics.robot_modeling import DQ_SerialManipulatorDH
except ImportError as err:  # the prerelease may not install everywhere
    dqrobotics = None
    DQ_IMPORT_ERROR = str(err)

MODEL = ROOT / "models" / "ur10e_rail.toml"
SECOND_MODEL = ROOT / "models" / "two_arm_spacecraft.toml"
ORACLE = ROOT / "target" / "release" / "examples" / "dynamics_oracle"

# UR10e, standard DH (Universal Robots' published parameters): d, a, alpha; all revolute.
UR10E_DH_D = [0.1807, 0.0, 0.0, 0.17415, 0.11985, 0.11655]
UR10E_DH_A = [0.0, -0.6127, -0.57155, 0.0, 0.0, 0.0]
UR10E_DH_ALPHA = [math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0]


def timer_factory(target: float, repeats: int):
    def median_us(fn) -> float:
        """Median over `repeats` runs of the mean time per call [µs]."""
        timer = timeit.Timer(fn)
        n = 1
        while True:  # calibrate like timeit.autorange, to about `target` seconds per run
            t = timer.timeit(n)
            if t >= target / 5:
                n = max(1, int(n * target / t))
                break
            n *= 4
        return 1e6 * statistics.median(t / n for t in timer.repeat(repeat=repeats, number=n))

    return median_us


def oracle_sample(model: Path = MODEL) -> dict:
    if not ORACLE.exists():
        sys.exit(f"{ORACLE} is missing: cargo build --release --example dynamics_oracle")
    out = subprocess.run(
        [str(ORACLE), str(model), "--samples", "1", "--seed", "1"],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


def our_state(model: pydq.Model, sample: dict):
    pose, twist, wrench = sample["base_pose"], sample["base_velocity"], sample["base_wrench"]
    base_pose = pydq.DualQuaternion.from_rotation_translation(
        pose["rotation"], pose["translation"]
    )
    base_velocity = pydq.DualQuaternion.pure(twist["angular"], twist["linear"])
    x = model.initial_state(
        np.asarray(sample["gamma"], float),
        np.asarray(sample["gamma_dot"], float),
        base_pose=base_pose,
        base_velocity=base_velocity,
    )
    tau = np.asarray(sample["joint_actuation"], float)
    base_wrench = pydq.DualQuaternion.pure(wrench["force"], wrench["torque"])
    return x, tau, base_wrench


def check_same_problem(twin, model, x, tau, base_wrench, q, v, tau_pin, last_jid, last_body):
    """Both libraries must answer the same on this state, or the timings compare nothing."""
    pm, pd = twin.model, twin.data
    ddq = pin.aba(pm, pd, q, v, tau_pin)
    _, gamma_ddot = model.joint_accelerations(x, tau, base_wrench=base_wrench)
    arm = np.max(np.abs(gamma_ddot - ddq[6:])) / np.linalg.norm(ddq[6:])

    pin.forwardKinematics(pm, pd, q)
    _, body_in_joint = twin.carrier[last_body]
    ee_pin = pd.oMi[last_jid] * body_in_joint
    ee_ours = pydq.DualQuaternion(model.body_poses(x)[last_body])
    pos = np.max(np.abs(ee_ours.translation() - ee_pin.translation))
    rot = np.max(np.abs(ee_ours.rotation().to_matrix() - ee_pin.rotation))

    # Angular rows: our body Jacobian (relative to the base, body axes, rows 1..3 = ω) against
    # Pinocchio's LOCAL Jacobian of the last joint, arm columns, rotated into body axes.
    pin.computeJointJacobians(pm, pd, q)
    jac_pin = pin.getJointJacobian(pm, pd, last_jid, pin.ReferenceFrame.LOCAL)
    ang_pin = body_in_joint.rotation.T @ jac_pin[3:, 6:]
    ang_ours = model.jacobian(x, last_body)[1:4]
    ang = np.max(np.abs(ang_ours - ang_pin))
    print(
        f"check: arm accelerations rel. diff {arm:.1e}, end-effector position {pos:.1e} m, "
        f"rotation {rot:.1e}, angular Jacobian {ang:.1e}"
    )
    if not (arm < 1e-8 and pos < 1e-9 and rot < 1e-9 and ang < 1e-9):
        sys.exit("the two models disagree: the timings would not compare the same problem")


def fmt(us: float | None) -> str:
    if us is None:
        return "—"
    return f"{us:.3f}" if us < 1 else f"{us:.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", type=float, default=0.05, help="seconds per timed run")
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    median_us = timer_factory(args.target, args.repeats)
    load_start = os.getloadavg()

    data = oracle_sample()
    twin = pt.Twin(data["model"])
    sample = data["samples"][0]
    q, v = twin.configuration(sample), twin.velocity(sample)
    tau_pin = twin.torque(q, sample)
    a_pin = np.zeros(twin.model.nv)
    pm, pd = twin.model, twin.data

    model = pydq.Model.load(MODEL)
    x, tau, base_wrench = our_state(model, sample)
    last_body = model.n_bodies - 1
    last_jid = twin.ids[-1]
    check_same_problem(twin, model, x, tau, base_wrench, q, v, tau_pin, last_jid, last_body)

    rows = []  # (group, operation, ours µs or None, theirs label, theirs µs or None)

    def empty():
        pass

    a3, b3 = np.ones(3), np.full(3, 2.0)
    floor_py = median_us(empty)
    floor_np = median_us(lambda: np.add(a3, b3))
    floor_ours = median_us(pydq.DualQuaternion.identity)
    floor_pin = median_us(pin.Motion.Zero)
    ke = model.kinetic_energy
    floor_state = median_us(lambda: ke(x))
    rows += [
        ("floor", "empty Python function `f()`", floor_py, "(same)", floor_py),
        ("floor", "numpy `np.add` of two 3-vectors", floor_np, "(same)", floor_np),
        ("floor", "`DualQuaternion.identity()`", floor_ours, "`pin.Motion.Zero()`", floor_pin),
        ("floor", "`kinetic_energy(x)` (reads the 79-float state)", floor_state, "", None),
    ]

    jl = model.joint_accelerations
    dyn = model.dynamics
    aba = median_us(lambda: pin.aba(pm, pd, q, v, tau_pin))
    rows.append(
        (
            "pin",
            "forward dynamics, `ur10e_rail`: `joint_accelerations` (Γ̈, base ω̇)",
            median_us(lambda: jl(x, tau, base_wrench=base_wrench)),
            "`pin.aba`",
            aba,
        )
    )
    rows.append(
        (
            "pin",
            "forward dynamics, `ur10e_rail`: `dynamics` (ẋ, reactions)",
            median_us(lambda: dyn(x, tau, base_wrench=base_wrench)),
            "`pin.aba`",
            aba,
        )
    )
    gamma_ddot = np.zeros(model.dof)
    inv = model.inverse_dynamics
    rows.append(
        (
            "pin",
            "inverse dynamics: `inverse_dynamics(x, Γ̈)` (τ, base wrench)",
            median_us(lambda: inv(x, gamma_ddot)),
            "`pin.rnea`",
            median_us(lambda: pin.rnea(pm, pd, q, v, a_pin)),
        )
    )
    mm, nle, mom = model.mass_matrix, model.nonlinear_effects, model.momentum_matrix
    rows.append(
        (
            "pin",
            "mass matrix: `mass_matrix(x)` (13 × 13)",
            median_us(lambda: mm(x)),
            "`pin.crba` (upper triangle)",
            median_us(lambda: pin.crba(pm, pd, q)),
        )
    )
    rows.append(
        (
            "pin",
            "nonlinear effects: `nonlinear_effects(x)` (13)",
            median_us(lambda: nle(x)),
            "`pin.nonLinearEffects`",
            median_us(lambda: pin.nonLinearEffects(pm, pd, q, v)),
        )
    )
    rows.append(
        (
            "pin",
            "momentum map: `momentum_matrix(x)` (6 × 13)",
            median_us(lambda: mom(x)),
            "`pin.computeCentroidalMap`",
            median_us(lambda: pin.computeCentroidalMap(pm, pd, q)),
        )
    )
    # The second model: the two-arm spacecraft (12 joints, two branches).
    data2 = oracle_sample(SECOND_MODEL)
    twin2 = pt.Twin(data2["model"])
    sample2 = data2["samples"][0]
    q2, v2 = twin2.configuration(sample2), twin2.velocity(sample2)
    tau_pin2 = twin2.torque(q2, sample2)
    model2 = pydq.Model.load(SECOND_MODEL)
    x2, tau2, base_wrench2 = our_state(model2, sample2)
    ddq2 = pin.aba(twin2.model, twin2.data, q2, v2, tau_pin2)
    _, gamma_ddot2 = model2.joint_accelerations(x2, tau2, base_wrench=base_wrench2)
    arm2 = np.max(np.abs(gamma_ddot2 - twin2._coords(ddq2[6:], frozenset())))
    print(f"check: two_arm_spacecraft arm accelerations rel. diff "
          f"{arm2 / np.linalg.norm(ddq2[6:]):.1e}")
    if not arm2 < 1e-8 * np.linalg.norm(ddq2[6:]):
        sys.exit("the two models disagree: the timings would not compare the same problem")
    jl2 = model2.joint_accelerations
    rows.append(
        (
            "pin",
            "forward dynamics, `two_arm_spacecraft`: `joint_accelerations`",
            median_us(lambda: jl2(x2, tau2, base_wrench=base_wrench2)),
            "`pin.aba`",
            median_us(lambda: pin.aba(twin2.model, twin2.data, q2, v2, tau_pin2)),
        )
    )
    bp = model.body_poses
    fk = median_us(lambda: pin.forwardKinematics(pm, pd, q))
    ours_fk = median_us(lambda: bp(x))
    rows.append(
        ("pin", "forward kinematics: `body_poses` (N × 8)", ours_fk, "`pin.forwardKinematics(q)`", fk)
    )
    # Both sides' forward kinematics into a workspace kept by the caller, nothing returned;
    # timed back to back (Pinocchio's again), as this machine's speed drifts within a run.
    kin = pydq.Kinematics(model)
    update = kin.update
    rows.append(
        (
            "pin",
            "forward kinematics into a workspace: `Kinematics.update(x)`",
            median_us(lambda: update(x)),
            "`pin.forwardKinematics(q)` (into `data`)",
            median_us(lambda: pin.forwardKinematics(pm, pd, q)),
        )
    )
    assert np.array_equal(kin.body_poses(), bp(x)), "Kinematics reads what body_poses computes"
    # The same output on both sides: every body's pose in one array (Pinocchio's placements
    # as [x, y, z, qx, qy, qz, qw] rows, N × 7).
    joints = range(1, pm.njoints)

    def pin_fk_poses():
        pin.forwardKinematics(pm, pd, q)
        return np.array([pin.SE3ToXYZQUAT(pd.oMi[j]) for j in joints])

    rows.append(
        (
            "pin",
            "forward kinematics with the poses out: `body_poses` (N × 8)",
            ours_fk,
            "`forwardKinematics` + every `data.oMi` as `SE3ToXYZQUAT` (N × 7)",
            median_us(pin_fk_poses),
        )
    )
    jac = model.jacobian
    ours_jac = median_us(lambda: jac(x, last_body))
    local = pin.ReferenceFrame.LOCAL

    def pin_jacobians():
        pin.computeJointJacobians(pm, pd, q)
        return pin.getJointJacobian(pm, pd, last_jid, local)

    rows.append(
        (
            "pin",
            "end-effector Jacobian: `jacobian(x, 7)` (8 × 7)",
            ours_jac,
            "`computeJointJacobians` + `getJointJacobian` (6 × 13)",
            median_us(pin_jacobians),
        )
    )
    rows.append(
        (
            "pin",
            "end-effector Jacobian: `jacobian(x, 7)` (8 × 7)",
            ours_jac,
            "`computeJointJacobian(q, joint)` (6 × 13)",
            median_us(lambda: pin.computeJointJacobian(pm, pd, q, last_jid)),
        )
    )

    if dqrobotics is not None:
        rng = np.random.default_rng(1)

        def unit_pose():
            r = rng.normal(size=4)
            r /= np.linalg.norm(r)
            return pydq.DualQuaternion.from_rotation_translation(r, rng.normal(size=3))

        pa, pb = unit_pose(), unit_pose()
        da, db = DQ(pa.to_array()), DQ(pb.to_array())
        assert np.allclose((da * db).vec8(), (pa * pb).to_array(), atol=1e-14)
        rows.append(
            (
                "dqr",
                "DQ product `a * b` (`pydq.DualQuaternion`)",
                median_us(lambda: pa * pb),
                "`DQ * DQ`",
                median_us(lambda: da * db),
            )
        )
        dh = np.array(
            [[0.0] * 6, UR10E_DH_D, UR10E_DH_A, UR10E_DH_ALPHA, [0.0] * 6], dtype=float
        )  # rows θ, d, a, α, joint type (0: revolute)
        ur = DQ_SerialManipulatorDH(dh)
        q6 = np.asarray(sample["gamma"][1:7], float)  # our arm angles, as a plausible pose
        rows.append(
            (
                "dqr",
                "forward kinematics: `body_poses` (7-DOF rail + UR10e, 8 bodies)",
                ours_fk,
                "`fkm(q)` (6-DOF DH UR10e)",
                median_us(lambda: ur.fkm(q6)),
            )
        )
        rows.append(
            (
                "dqr",
                "Jacobian: `jacobian(x, 7)` (7-DOF, 8 × 7)",
                ours_jac,
                "`pose_jacobian(q)` (6-DOF DH, 8 × 6)",
                median_us(lambda: ur.pose_jacobian(q6)),
            )
        )
        dq_version = dqrobotics_version()
    else:
        dq_version = f"not available ({DQ_IMPORT_ERROR})"

    load_end = os.getloadavg()
    print()
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, pydq {pydq.__version__}, "
        f"pin {pin.__version__}, dqrobotics {dq_version}"
    )
    print(
        f"median of {args.repeats} runs of ~{args.target} s each; load average "
        f"{load_start[0]:.2f} at start, {load_end[0]:.2f} at end"
    )
    print()
    print("| | ours (pydq) | µs | theirs | µs | ours / theirs |")
    print("| --- | --- | ---: | --- | ---: | ---: |")
    names = {"floor": "floor", "pin": "Pinocchio", "dqr": "DQ Robotics"}
    for group, op, ours_us, theirs, theirs_us in rows:
        ratio = f"{ours_us / theirs_us:.2f}" if ours_us is not None and theirs_us else "—"
        if theirs == "(same)":
            ratio = "—"
        print(
            f"| {names[group]} | {op} | {fmt(ours_us)} | {theirs} | {fmt(theirs_us)} | {ratio} |"
        )
    if dqrobotics is None:
        print(f"| DQ Robotics | not available: {dq_version} | — | — | — | — |")


def dqrobotics_version() -> str:
    try:
        from importlib.metadata import version

        return version("dqrobotics")
    except Exception:  # noqa: BLE001
        return "unknown"


if __name__ == "__main__":
    main()
