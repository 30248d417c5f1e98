"""pydq refuses what the CLI refuses (issue 12, item 11): NaN or non-unit references and states,
degenerate trackers, non-finite inputs and outputs, with pydq.SmmError; a non-number in a
sequence is a TypeError, as float(None) is. No call returns a NaN."""

import math

import numpy as np
import pytest

import pydq
from conftest import ROOT
from pydq import DualQuaternion, Model, PoseTracker, Quaternion, Reference

NAN, INF = float("nan"), float("inf")
BAD = [NAN, INF, -INF]
# smm_dynamics::POSE_TOLERANCE, the tolerance of every pose required to be unit.
POSE_TOLERANCE = 1e-6


def hand_pose(model, x):
    return model.body_poses(x)[model.body_names.index("wrist_3")]


def tracker(model, reference, allocator="pinv"):
    return PoseTracker(model, "cart", "wrist_3", end_effector_reference=reference,
                       allocator=allocator)


# --- The cases the user reported, each failing before the fix --------------------------------


@pytest.mark.parametrize("allocator", ["pinv", "sda", "qp"])
def test_a_reference_callable_returning_nan_is_refused(model, x0, allocator):
    pose = hand_pose(model, x0)
    zero = np.zeros(8)
    for k in range(3):
        parts = [pose.copy(), zero.copy(), zero.copy()]
        parts[k][5] = np.nan
        t = tracker(model, lambda t, parts=parts: tuple(parts), allocator)
        with pytest.raises(pydq.SmmError, match="non-finite"):
            t.step(x0, 0.0)
    # The same callable with finite values gives a finite command.
    good = tracker(model, lambda t: (pose, zero, zero), allocator)
    assert np.all(np.isfinite(good.step(x0, 0.0)))


@pytest.mark.parametrize("scale", [2.0, 1.0 + 10 * POSE_TOLERANCE, 0.5])
def test_a_non_unit_reference_pose_is_refused(model, x0, scale):
    pose = hand_pose(model, x0)
    zero = np.zeros(8)
    t = tracker(model, lambda t: (scale * pose, zero, zero))
    with pytest.raises(pydq.SmmError, match="not unit"):
        t.step(x0, 0.0)
    # Within the tolerance it is accepted.
    close = tracker(model, lambda t: ((1 + POSE_TOLERANCE / 2) * pose, zero, zero))
    assert np.all(np.isfinite(close.step(x0, 0.0)))


def test_a_reference_pose_off_the_unit_set_by_its_dual_part_is_refused(model, x0):
    pose = hand_pose(model, x0)
    skewed = pose.copy()
    skewed[4:] += 0.01 * pose[:4]  # q_r · q_d = 0.01
    zero = np.zeros(8)
    t = tracker(model, lambda t: (skewed, zero, zero))
    with pytest.raises(pydq.SmmError, match="not unit"):
        t.step(x0, 0.0)
    with pytest.raises(pydq.SmmError, match="not unit"):
        Reference.constant(skewed)


@pytest.mark.parametrize("allocator", ["pinv", "sda", "qp"])
def test_degenerate_trackers_are_refused_at_construction(model, allocator):
    with pytest.raises(pydq.SmmError, match="different bodies"):
        PoseTracker(model, "cart", "cart", allocator=allocator)
    with pytest.raises(pydq.SmmError, match="different bodies"):
        PoseTracker(model, 1, "cart", allocator=allocator)
    with pytest.raises(pydq.SmmError, match="at least one actuated input"):
        PoseTracker(model, "cart", "wrist_3", allocator=allocator, actuated=[])
    with pytest.raises(pydq.SmmError, match="twice"):
        PoseTracker(model, "cart", "wrist_3", allocator=allocator, actuated=[0, 1, 1])
    with pytest.raises(pydq.SmmError, match="twice"):
        PoseTracker(model, "cart", "wrist_3", allocator=allocator, base_actuated=[2, 2])
    with pytest.raises(ValueError, match="out of range"):
        PoseTracker(model, "cart", "wrist_3", allocator=allocator, actuated=[-1])
    with pytest.raises(ValueError, match="out of range"):
        PoseTracker(model, "cart", "wrist_3", allocator=allocator, base_actuated=[6])


def test_too_many_inputs_for_the_pseudoinverse_are_refused(model):
    for allocator in ("pinv", "sda"):
        with pytest.raises(pydq.SmmError, match="at most 12"):
            PoseTracker(model, "cart", "wrist_3", allocator=allocator,
                        base_actuated=list(range(6)))
    PoseTracker(model, "cart", "wrist_3", allocator="qp", base_actuated=list(range(6)))


@pytest.mark.parametrize("name, value", [
    ("alpha0", 0.0), ("alpha0", -1.0), ("k_sigma", -1.0), ("p_delta", 0.0),
    ("base_gains", (0.0, 1.0)), ("end_effector_gains", (1.0, -3.0)),
])
def test_non_positive_settings_are_refused(model, name, value):
    for allocator in ("pinv", "sda", "qp"):
        with pytest.raises(pydq.SmmError):
            PoseTracker(model, "cart", "wrist_3", allocator=allocator, **{name: value})


def test_dynamics_refuses_an_input_that_overflows(model, x0):
    with pytest.raises(pydq.SmmError, match="non-finite"):
        model.dynamics(x0, tau=[1e308] * 7)
    with pytest.raises(pydq.SmmError, match="non-finite"):
        model.joint_accelerations(x0, tau=[1e308] * 7)
    # Large but representable inputs still work.
    x_dot, reactions = model.dynamics(x0, tau=[1e3] * 7)
    assert np.all(np.isfinite(x_dot)) and np.all(np.isfinite(reactions))


def test_initial_state_refuses_nan_and_non_unit_base_poses(model):
    gamma = model.reference_gamma
    with pytest.raises(pydq.SmmError, match="gamma: entry 0 .* non-finite"):
        model.initial_state([NAN] * 7)
    with pytest.raises(pydq.SmmError, match="gamma_dot"):
        model.initial_state(gamma, [0, 0, INF, 0, 0, 0, 0])
    with pytest.raises(pydq.SmmError, match="not a unit dual quaternion"):
        model.initial_state(gamma, base_pose=[2, 0, 0, 0, 0, 0, 0, 0])
    with pytest.raises(pydq.SmmError, match="not a unit dual quaternion"):
        model.initial_state(gamma, base_pose=np.zeros(8))
    # Within the tolerance the pose is normalized, as a scenario's is.
    x = model.initial_state(gamma, base_pose=[1 + POSE_TOLERANCE / 2, 0, 0, 0, 0, 0, 0, 0])
    assert np.allclose(x[:8], np.eye(8)[0], atol=1e-15, rtol=0)


def test_states_with_a_non_unit_base_pose_are_refused_where_poses_are_read(model, x0):
    x = x0.copy()
    x[:8] *= 1.5
    for f in (model.body_poses, model.dual_momentum, model.center_of_mass):
        with pytest.raises(pydq.SmmError, match="base pose is not a unit"):
            f(x)
    t = tracker(model, Reference.circle([0.5, 1.0, -0.08]))
    with pytest.raises(pydq.SmmError, match="base pose is not a unit"):
        t.step(x, 0.0)
    # The dynamics take it: an integrator's intermediate stages leave the unit set.
    assert np.all(np.isfinite(model.dynamics(x)[0]))


def test_a_non_number_in_a_sequence_is_a_type_error():
    # TypeError, not SmmError: None is not a number (float(None) is a TypeError too), whereas
    # NaN is a number with a bad value (SmmError, a ValueError).
    for bad in ([1, None, 0, 0], [1, "0", 0, 0], [1, 1j, 0, 0], [1, [0], 0, 0]):
        with pytest.raises(TypeError):
            Quaternion(bad)
    with pytest.raises(TypeError, match="dtype object"):
        DualQuaternion((1, 0, 0, 0, None, 0, 0, 0))
    with pytest.raises(pydq.SmmError, match="non-finite"):
        Quaternion([1, NAN, 0, 0])
    # ints are numbers
    assert Quaternion([1, 0, 0, 0]) == Quaternion.identity()


def test_operations_that_assume_a_unit_input_refuse_others():
    zero = DualQuaternion(np.zeros(8))
    two = DualQuaternion.identity() * 2.0
    pose = DualQuaternion.from_rotation_translation(
        Quaternion.from_axis_angle([0, 0, 1], 0.3), [1, 2, 3])
    for bad in (zero, two):
        with pytest.raises(pydq.SmmError, match="unit dual quaternion"):
            bad.sclerp(pose, 0.5)
        with pytest.raises(pydq.SmmError, match="unit dual quaternion"):
            pose.sclerp(bad, 0.5)
        with pytest.raises(pydq.SmmError, match="unit dual quaternion"):
            DualQuaternion.identity().sclerp(bad, 0.0)
        for method in ("log", "rotation", "translation", "to_matrix"):
            with pytest.raises(pydq.SmmError, match="unit dual quaternion"):
                getattr(bad, method)()
        with pytest.raises(pydq.SmmError, match="unit dual quaternion"):
            bad.powf(0.5)
        with pytest.raises(pydq.SmmError, match="unit dual quaternion"):
            bad.transform_point([1, 0, 0])
    with pytest.raises(pydq.SmmError, match="zero real part"):
        zero.normalize()
    q2 = Quaternion([2, 0, 0, 0])
    for method in ("log", "to_matrix"):
        with pytest.raises(pydq.SmmError, match="unit quaternion"):
            getattr(q2, method)()
    with pytest.raises(pydq.SmmError, match="unit quaternion"):
        q2.rotate([1, 0, 0])
    with pytest.raises(pydq.SmmError, match="unit quaternion"):
        DualQuaternion.from_rotation_translation(q2, [0, 0, 0])
    with pytest.raises(pydq.SmmError, match="zero quaternion"):
        Quaternion(np.zeros(4)).normalize()
    with pytest.raises(ZeroDivisionError):
        Quaternion() / 0.0
    with pytest.raises(ZeroDivisionError):
        DualQuaternion() / 0
    # What needs no unit input takes any finite one.
    assert two.norm() == 2.0 and two.conj() == two and two.normalize() == DualQuaternion()
    assert q2.normalize() == Quaternion()
    # Unit inputs within the tolerance keep working.
    near = pose * (1 + POSE_TOLERANCE / 2)
    assert np.all(np.isfinite(near.sclerp(pose, 0.5).to_array()))


# --- Every numeric argument of every public function, given NaN, +inf and -inf ---------------


def with_bad(values, index, bad):
    """`values` as a float array with entry `index` (a flat index) replaced by `bad`."""
    a = np.array(values, dtype=float)
    a.flat[index] = bad
    return a


def state_cases():
    """Calls taking a state, a joint vector or wrenches, built from the thesis's state."""

    def x_bad(m, x, b, k=10):
        return with_bad(x, k, b)

    g = lambda m: m.reference_gamma  # noqa: E731
    d = lambda m: np.zeros(m.dof)  # noqa: E731
    w = lambda m: np.zeros((m.n_bodies, 8))  # noqa: E731
    cases = {
        "initial_state(gamma)": lambda m, x, b: m.initial_state(with_bad(g(m), 2, b)),
        "initial_state(gamma_dot)": lambda m, x, b: m.initial_state(g(m), with_bad(d(m), 1, b)),
        "initial_state(base_pose)": lambda m, x, b: m.initial_state(
            g(m), base_pose=with_bad(np.eye(8)[0], 5, b)),
        "initial_state(base_velocity)": lambda m, x, b: m.initial_state(
            g(m), base_velocity=with_bad(np.zeros(8), 2, b)),
    }
    for name in ("dynamics", "joint_accelerations"):
        cases[f"{name}(x)"] = lambda m, x, b, name=name: getattr(m, name)(x_bad(m, x, b))
        cases[f"{name}(x: base pose)"] = (
            lambda m, x, b, name=name: getattr(m, name)(x_bad(m, x, b, 0)))
        cases[f"{name}(x: body velocity)"] = (
            lambda m, x, b, name=name: getattr(m, name)(x_bad(m, x, b, len(x) - 1)))
        cases[f"{name}(tau)"] = (
            lambda m, x, b, name=name: getattr(m, name)(x, with_bad(d(m), 3, b)))
        cases[f"{name}(wrenches)"] = (
            lambda m, x, b, name=name: getattr(m, name)(x, None, with_bad(w(m), 13, b)))
        cases[f"{name}(base_wrench)"] = (
            lambda m, x, b, name=name: getattr(m, name)(x, base_wrench=with_bad(np.zeros(8), 6, b)))
    for name in ("body_poses", "kinetic_energy", "dual_momentum", "center_of_mass",
                 "manipulability"):
        cases[f"{name}(x)"] = lambda m, x, b, name=name: getattr(m, name)(x_bad(m, x, b))
    cases["jacobian(x)"] = lambda m, x, b: m.jacobian(x_bad(m, x, b), "wrist_3")
    cases["Kinematics(model, x)"] = lambda m, x, b: pydq.Kinematics(m, x_bad(m, x, b))
    cases["Kinematics(…).update(x)"] = lambda m, x, b: pydq.Kinematics(m).update(x_bad(m, x, b))
    cases["Kinematics(…).update(x: base pose)"] = (
        lambda m, x, b: pydq.Kinematics(m).update(x_bad(m, x, b, 0)))
    cases["inverse_dynamics(x)"] = lambda m, x, b: m.inverse_dynamics(x_bad(m, x, b), d(m))
    cases["inverse_dynamics(gamma_ddot)"] = (
        lambda m, x, b: m.inverse_dynamics(x, with_bad(d(m), 2, b)))
    cases["inverse_dynamics(base_acceleration)"] = (
        lambda m, x, b: m.inverse_dynamics(x, d(m), with_bad(np.zeros(8), 5, b)))
    cases["inverse_dynamics(wrenches)"] = (
        lambda m, x, b: m.inverse_dynamics(x, d(m), wrenches=with_bad(w(m), 9, b)))
    for name in ("mass_matrix", "nonlinear_effects", "generalized_forces", "momentum_matrix",
                 "generalized_jacobian"):
        cases[f"{name}(x)"] = lambda m, x, b, name=name: getattr(m, name)(x_bad(m, x, b))
    cases["momentum_matrix(x: base pose)"] = lambda m, x, b: m.momentum_matrix(x_bad(m, x, b, 0))
    cases["generalized_jacobian(x: base pose)"] = (
        lambda m, x, b: m.generalized_jacobian(x_bad(m, x, b, 0)))
    cases["nonlinear_effects(wrenches)"] = (
        lambda m, x, b: m.nonlinear_effects(x, with_bad(w(m), 13, b)))
    cases["generalized_forces(tau)"] = lambda m, x, b: m.generalized_forces(x, with_bad(d(m), 1, b))
    cases["generalized_forces(base_wrench)"] = (
        lambda m, x, b: m.generalized_forces(x, base_wrench=with_bad(np.zeros(8), 7, b)))
    cases["manipulability(x, body)"] = lambda m, x, b: m.manipulability(x_bad(m, x, b), 3)
    return cases


def algebra_cases():
    q, p = Quaternion(), DualQuaternion()
    e4, e8 = np.eye(4)[0], np.eye(8)[0]
    z3 = np.zeros(3)
    cases = {
        "Quaternion(q)": lambda b: Quaternion(with_bad(e4, 1, b)),
        "Quaternion(list)": lambda b: Quaternion([1.0, b, 0.0, 0.0]),
        "Quaternion.pure(v)": lambda b: Quaternion.pure(with_bad(z3, 0, b)),
        "Quaternion.from_axis_angle(axis)": lambda b: Quaternion.from_axis_angle(
            with_bad([0, 0, 1], 0, b), 1.0),
        "Quaternion.from_axis_angle(angle)": lambda b: Quaternion.from_axis_angle([0, 0, 1], b),
        "Quaternion.dot(other)": lambda b: q.dot(with_bad(e4, 3, b)),
        "Quaternion.cross(other)": lambda b: q.cross(with_bad(e4, 2, b)),
        "Quaternion.rotate(v)": lambda b: q.rotate(with_bad(z3, 1, b)),
        "Quaternion * number": lambda b: q * b,
        "number * Quaternion": lambda b: b * q,
        "Quaternion / number": lambda b: q / b,
        "DualQuaternion(q)": lambda b: DualQuaternion(with_bad(e8, 7, b)),
        "DualQuaternion.from_parts(real)": lambda b: DualQuaternion.from_parts(
            with_bad(e4, 0, b), np.zeros(4)),
        "DualQuaternion.from_parts(dual)": lambda b: DualQuaternion.from_parts(
            e4, with_bad(np.zeros(4), 2, b)),
        "DualQuaternion.pure(real)": lambda b: DualQuaternion.pure(with_bad(z3, 0, b), z3),
        "DualQuaternion.pure(dual)": lambda b: DualQuaternion.pure(z3, with_bad(z3, 2, b)),
        "DualQuaternion.from_rotation_translation(rotation)":
            lambda b: DualQuaternion.from_rotation_translation(with_bad(e4, 0, b), z3),
        "DualQuaternion.from_rotation_translation(translation)":
            lambda b: DualQuaternion.from_rotation_translation(q, with_bad(z3, 1, b)),
        "DualQuaternion.from_rotation_translation(translation, local)":
            lambda b: DualQuaternion.from_rotation_translation(q, with_bad(z3, 1, b), "local"),
        "DualQuaternion.from_matrix(m)": lambda b: DualQuaternion.from_matrix(
            with_bad(np.eye(4), 3, b)),
        "DualQuaternion.transform_point(p)": lambda b: p.transform_point(with_bad(z3, 2, b)),
        "DualQuaternion.dot(other)": lambda b: p.dot(with_bad(e8, 4, b)),
        "DualQuaternion.cross(other)": lambda b: p.cross(with_bad(e8, 5, b)),
        "DualQuaternion.circle(other)": lambda b: p.circle(with_bad(e8, 1, b)),
        "DualQuaternion.powf(tau)": lambda b: p.powf(b),
        "DualQuaternion.sclerp(other)": lambda b: p.sclerp(with_bad(e8, 0, b), 0.5),
        "DualQuaternion.sclerp(tau)": lambda b: p.sclerp(p, b),
        "DualQuaternion * number": lambda b: p * b,
        "number * DualQuaternion": lambda b: b * p,
        "DualQuaternion / number": lambda b: p / b,
        "Reference.constant(pose)": lambda b: Reference.constant(with_bad(e8, 6, b)),
        "Reference.circle(center)": lambda b: Reference.circle(with_bad(z3, 0, b)),
        "Reference.point_to_point(start)": lambda b: Reference.point_to_point(
            with_bad(e8, 2, b), p, 1.0),
        "Reference.point_to_point(end)": lambda b: Reference.point_to_point(
            p, with_bad(e8, 4, b), 1.0),
        "Reference.point_to_point(duration)": lambda b: Reference.point_to_point(p, p, b),
        "Reference.sample(t)": lambda b: Reference.circle().sample(b),
    }
    return cases


def tracker_cases():
    circle = Reference.circle([0.5, 1.0, -0.08])

    def new(m, **kw):
        return PoseTracker(m, "cart", "wrist_3", end_effector_reference=circle, **kw)

    cases = {}
    for allocator in ("pinv", "sda", "qp"):
        a = {"allocator": allocator}
        cases.update({
            f"PoseTracker[{allocator}](base_reference)": lambda m, x, b, a=a: PoseTracker(
                m, "cart", "wrist_3", base_reference=with_bad(np.eye(8)[0], 3, b), **a),
            f"PoseTracker[{allocator}](end_effector_reference)": lambda m, x, b, a=a: PoseTracker(
                m, "cart", "wrist_3", end_effector_reference=with_bad(np.eye(8)[0], 0, b), **a),
            f"PoseTracker[{allocator}](base_gains k)":
                lambda m, x, b, a=a: new(m, base_gains=(b, 1.0), **a),
            f"PoseTracker[{allocator}](base_gains p)":
                lambda m, x, b, a=a: new(m, base_gains=(1.0, b), **a),
            f"PoseTracker[{allocator}](end_effector_gains k)":
                lambda m, x, b, a=a: new(m, end_effector_gains=(b, 3.0), **a),
            f"PoseTracker[{allocator}](end_effector_gains p)":
                lambda m, x, b, a=a: new(m, end_effector_gains=(3.0, b), **a),
            f"PoseTracker[{allocator}](alpha0)": lambda m, x, b, a=a: new(m, alpha0=b, **a),
            f"PoseTracker[{allocator}](k_sigma)": lambda m, x, b, a=a: new(m, k_sigma=b, **a),
            f"PoseTracker[{allocator}](p_delta)": lambda m, x, b, a=a: new(m, p_delta=b, **a),
            f"PoseTracker[{allocator}].step(x)":
                lambda m, x, b, a=a: new(m, **a).step(with_bad(x, 12, b), 0.0),
            f"PoseTracker[{allocator}].step(x: base pose)":
                lambda m, x, b, a=a: new(m, **a).step(with_bad(x, 1, b), 0.0),
            f"PoseTracker[{allocator}].step(t)": lambda m, x, b, a=a: new(m, **a).step(x, b),
        })
        for k, part in enumerate(("pose", "velocity", "acceleration")):
            def call(m, x, b, a=a, k=k):
                pose = hand_pose(m, x)
                parts = [pose, np.zeros(8), np.zeros(8)]
                parts[k] = with_bad(parts[k], 4, b)
                return PoseTracker(m, "cart", "wrist_3",
                                   end_effector_reference=lambda t: tuple(parts), **a).step(x, 0.0)
            cases[f"PoseTracker[{allocator}].step(callable {part})"] = call

    def from_settings(m, edit):
        settings = pydq.tracker_settings()
        edit(settings)
        return PoseTracker.from_settings(m, settings, end_effector_reference=circle)

    def set_p_delta(s, b):
        s["allocation"]["p_delta"] = b

    def set_k(s, b):
        s["base_gains"]["k"] = b

    def set_barrier_gamma(s, b):
        s["allocation"]["barriers"][1]["condition"]["gamma"] = b

    for key, edit in (("p_delta", set_p_delta), ("base_gains k", set_k),
                      ("barrier gamma", set_barrier_gamma)):
        cases[f"PoseTracker.from_settings({key})"] = (
            lambda m, x, b, edit=edit: from_settings(m, lambda s: edit(s, b)))
    return cases


def module_cases():
    """The module's functions (their errors are ValueErrors of their own)."""
    scenario = ROOT / "scenarios" / "tracking_pinv.toml"

    def sample(distribution):
        return pydq.Campaign.sample(scenario, {"duration": distribution})

    return {
        "simulate(duration)": lambda b: pydq.simulate(scenario, duration=b),
        "Scenario(…).with_overrides(duration)": (
            lambda b: pydq.Scenario.load(scenario).with_overrides({"duration": b})),
        "campaign(set duration)": lambda b: pydq.campaign(base=scenario, set={"duration": b}),
        "Campaign(…).sample(uniform(low))": lambda b: sample(pydq.uniform(b, 1.0)),
        "log_uniform(high)": lambda b: sample(pydq.log_uniform(1.0, b)),
        "normal(std)": lambda b: sample(pydq.normal(1.0, b)),
    }


STATE_CASES, ALGEBRA_CASES = state_cases(), algebra_cases()
TRACKER_CASES, MODULE_CASES = tracker_cases(), module_cases()
ALL_CASES = [STATE_CASES, ALGEBRA_CASES, TRACKER_CASES, MODULE_CASES]


def assert_refused(call):
    """`call()` raises SmmError; were it to return, the result is shown (it would hold NaN)."""
    with pytest.raises(pydq.SmmError, match="finite|not unit|not a unit"):
        result = call()
        pytest.fail(f"returned {result!r}")


@pytest.mark.parametrize("bad", BAD, ids=str)
@pytest.mark.parametrize("name", list(STATE_CASES))
def test_every_state_argument_refuses_non_finite_values(model, x0, name, bad):
    assert_refused(lambda: STATE_CASES[name](model, x0, bad))


@pytest.mark.parametrize("bad", BAD, ids=str)
@pytest.mark.parametrize("name", list(ALGEBRA_CASES))
def test_every_algebra_argument_refuses_non_finite_values(name, bad):
    assert_refused(lambda: ALGEBRA_CASES[name](bad))


@pytest.mark.parametrize("bad", BAD, ids=str)
@pytest.mark.parametrize("name", list(TRACKER_CASES))
def test_every_tracker_argument_refuses_non_finite_values(model, x0, name, bad):
    assert_refused(lambda: TRACKER_CASES[name](model, x0, bad))


@pytest.mark.parametrize("bad", BAD, ids=str)
@pytest.mark.parametrize("name", list(MODULE_CASES))
def test_every_module_function_refuses_non_finite_values(name, bad):
    with pytest.raises(ValueError, match="duration"):
        MODULE_CASES[name](bad)


# The public callables that take no number (nor array), so are not in the sweep.
TAKES_NO_NUMBER = {
    pydq: {"read_mcap", "Model", "Quaternion", "DualQuaternion", "Reference", "PoseTracker",
           "Run", "SmmError", "tracker_settings", "choice", "grid"},
    Model: {"load", "from_toml"},
    Quaternion: {"identity", "to_array", "to_matrix", "left_matrix", "right_matrix", "conj",
                 "norm", "normalize", "exp", "log"},
    DualQuaternion: {"identity", "rotation", "translation", "to_array", "to_matrix",
                     "left_matrix", "right_matrix", "cross_matrix", "conj", "swap", "vector",
                     "norm", "normalize", "exp", "log"},
    Reference: set(),
    PoseTracker: {"input"},
    # A frame is a body's index or a name.
    pydq.Kinematics: {"body_poses", "pose", "jacobian"},
}


def test_the_sweep_covers_every_public_callable_with_a_numeric_argument():
    """Every public function and method is in the sweep above or listed as taking no number:
    a new one fails here until it is classified."""
    names = " ".join(name for cases in ALL_CASES for name in cases)
    for owner, exempt in TAKES_NO_NUMBER.items():
        public = {n for n in dir(owner) if not n.startswith("_") and callable(getattr(owner, n))}
        for name in sorted(public - exempt):
            assert f"{name}(" in names, f"{getattr(owner, '__name__', owner)}.{name}"
    # Operators and constructors are swept too.
    for op in ("Quaternion(", "DualQuaternion(", "PoseTracker[pinv](", "* number",
               "number *", "/ number"):
        assert op in names, op


# --- Finite inputs whose result overflows: an error, never a non-finite result ---------------

BIG = 1e308


def overflow_cases():
    q = Quaternion([BIG, BIG, 0, 0])
    p = DualQuaternion(np.full(8, BIG))
    return {
        "Quaternion.norm": lambda m, x: q.norm(),
        "Quaternion.dot": lambda m, x: q.dot(q),
        "Quaternion.cross": lambda m, x: Quaternion([0, BIG, BIG, 0]).cross([0, 0, BIG, BIG]),
        "Quaternion * number": lambda m, x: q * BIG,
        "Quaternion * Quaternion": lambda m, x: q * q,
        "Quaternion + Quaternion": lambda m, x: q + q,
        "Quaternion / number": lambda m, x: q / 1e-300,
        "Quaternion.normalize (tiny)": lambda m, x: Quaternion([5e-324, 0, 0, 0]).normalize(),
        "DualQuaternion.norm": lambda m, x: p.norm(),
        "DualQuaternion.dot": lambda m, x: p.dot(p),
        "DualQuaternion.cross": lambda m, x: p.cross(-p * 0.5 + p.swap()),
        "DualQuaternion.circle": lambda m, x: p.circle(p),
        "DualQuaternion.exp": lambda m, x: p.exp(),
        "DualQuaternion * DualQuaternion": lambda m, x: p * p,
        "DualQuaternion - DualQuaternion": lambda m, x: p - (-p),
        "DualQuaternion.from_rotation_translation": lambda m, x: (
            DualQuaternion.from_rotation_translation(Quaternion(), [BIG, BIG, BIG])
            .transform_point([BIG, BIG, BIG])),
        "Model.dynamics(tau)": lambda m, x: m.dynamics(x, tau=[BIG] * m.dof),
        "Model.dynamics(wrenches)": lambda m, x: m.dynamics(
            x, wrenches=np.full((m.n_bodies, 8), BIG)),
        "Model.joint_accelerations(base_wrench)": lambda m, x: m.joint_accelerations(
            x, base_wrench=np.full(8, BIG)),
        "Model.initial_state(gamma_dot)": lambda m, x: m.initial_state(
            m.reference_gamma, [BIG] * m.dof),
        "Model.kinetic_energy": lambda m, x: m.kinetic_energy(
            np.concatenate([x[:8 + m.dof], np.full(8 * m.n_bodies, 1e200)])),
        "Model.dual_momentum": lambda m, x: m.dual_momentum(
            np.concatenate([x[:8 + m.dof], np.full(8 * m.n_bodies, BIG)])),
        "Model.body_poses": lambda m, x: m.body_poses(
            np.concatenate([x[:8], np.full(m.dof, BIG), x[8 + m.dof:]])),
        "Kinematics.body_poses": lambda m, x: pydq.Kinematics(
            m, np.concatenate([x[:8], np.full(m.dof, BIG), x[8 + m.dof:]])).body_poses(),
        "Kinematics.pose": lambda m, x: pydq.Kinematics(
            m, np.concatenate([x[:8], np.full(m.dof, BIG), x[8 + m.dof:]])).pose("wrist_3"),
        "PoseTracker.step (reference acceleration)": lambda m, x: tracker(
            m, lambda t: (hand_pose(m, x), np.zeros(8), np.full(8, BIG))).step(x, 0.0),
    }


OVERFLOW_CASES = overflow_cases()


def all_finite(result):
    if isinstance(result, (Quaternion, DualQuaternion)):
        return bool(np.all(np.isfinite(np.asarray(result))))
    if isinstance(result, tuple):
        return all(all_finite(r) for r in result)
    return bool(np.all(np.isfinite(np.asarray(result, dtype=float))))


@pytest.mark.parametrize("name", list(OVERFLOW_CASES))
def test_results_that_overflow_are_refused(model, x0, name):
    try:
        result = OVERFLOW_CASES[name](model, x0)
    except pydq.SmmError as e:
        assert "non-finite" in str(e) or "not a unit" in str(e), e
    else:
        assert all_finite(result), f"{name} returned {result!r}"


def test_refusals_keep_the_objects_usable(model, x0):
    """After a refused step, the same tracker steps on with good inputs."""
    good = hand_pose(model, x0)
    answers = iter([(good * math.nan, np.zeros(8), np.zeros(8))])
    t = tracker(model, lambda t: next(answers, (good, np.zeros(8), np.zeros(8))))
    with pytest.raises(pydq.SmmError):
        t.step(x0, 0.0)
    u = t.step(x0, 0.0)
    assert np.all(np.isfinite(u)) and np.all(np.isfinite(t.input()[0]))
