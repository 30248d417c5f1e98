"""pydq.tasks on the three robots of the study (the UR10e on its rail, the free-floating two-arm
spacecraft, the Panda on a free-flying bus): every configuration's σ, recomputed here from a
finite-difference Jacobian of the forward kinematics, is at least min_sigma and Γ is inside the
ranges; the IK's points are on the circle or segment by forward kinematics; a run of the
overridden scenario starts with no tracking error; the same seed gives the same tasks; tasks
pickle; bad arguments are refused."""

import math
import pickle

import numpy as np
import pytest

import pydq
from pydq import DualQuaternion, tasks
from conftest import ROOT

SEED = 2026
MIN_SIGMA = 0.05  # the default


def _scenario(name):
    return pydq.Scenario.load(ROOT / "scenarios" / f"{name}.toml")


def _limits(name):
    """The Panda's URDF ranges of joints 1, 2, 4, 5, 6, 7 (panda_on_bus.toml's model)."""
    limits = _scenario(name).model.joint_limits
    return [(limits[j][0], limits[j][1]) for j in (0, 1, 3, 4, 5, 6)]


# Each robot as the test knows it from its files: Γ(0), the coordinates sampled by default (the
# actuated ones with a range) with their ranges, and the coordinates that move each tracked frame.
PI = (-math.pi, math.pi)
ROBOTS = {
    "tracking_cbf": dict(
        gamma0=[0.0, math.pi / 2, math.radians(100), math.radians(120), 0.0, math.pi / 2, 0.0],
        sampled=dict(zip(range(1, 7), [PI] * 6)),  # the rail: no limits, kept
        moves={"wrist_3": list(range(1, 7))},  # the cart: moved by the rail only
        end_effector="wrist_3",
    ),
    "two_arm_tracking": dict(
        gamma0=list(np.radians([0, -30, 90, -60, 45, 0] * 2)),
        sampled=dict(zip(range(12), [PI] * 12)),
        moves={"arm_a_wrist_3": list(range(6)), "arm_b_wrist_3": list(range(6, 12))},
        end_effector="arm_b_wrist_3",
    ),
    "panda_bus_tracking": dict(
        gamma0=[0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398, 0.02, 0.02],
        sampled=dict(zip((0, 1, 3, 4, 5, 6), _limits("panda_bus_tracking"))),
        moves={"panda_hand_tcp": [0, 1, 3, 4, 5, 6]},  # the bus: held by thrusters
        end_effector="panda_hand_tcp",
    ),
}


def _pose(model, gamma, frame):
    """The inertial pose of ``frame`` (a body or a named frame), base at the origin (as in the
    three scenarios)."""
    poses = model.body_poses(model.initial_state(np.asarray(gamma, dtype=float)))
    if frame in model.body_names:
        return DualQuaternion(poses[model.body_names.index(frame)])
    _, body, offset = next(f for f in model.frames if f[0] == frame)
    return DualQuaternion(poses[body]) * DualQuaternion(offset)


def _angle(q):
    """The rotation angle of the unit quaternion ``q`` (array, [w, x, y, z])."""
    return 2.0 * math.atan2(np.linalg.norm(q[1:]), abs(q[0]))


def _sigma(model, gamma, moves, h=1e-6):
    """The smallest singular value over the frames of ``moves`` of the Jacobian of [ω; ṙ]
    (inertial axes) on the coordinates that move each, by central differences of the poses."""
    smallest = math.inf
    for frame, columns in moves.items():
        q0 = _pose(model, gamma, frame)
        jac = np.zeros((6, len(columns)))
        for k, c in enumerate(columns):
            up, down = np.array(gamma, dtype=float), np.array(gamma, dtype=float)
            up[c] += h
            down[c] -= h
            qu, qd = _pose(model, up, frame), _pose(model, down, frame)
            dr = (qu.rotation().to_array() - qd.rotation().to_array()) / (2 * h)
            omega = 2.0 * (pydq.Quaternion(dr) * q0.rotation().conj()).to_array()[1:]
            jac[:, k] = np.concatenate([omega, (qu.translation() - qd.translation()) / (2 * h)])
        smallest = min(smallest, np.linalg.svd(jac, compute_uv=False)[-1])
    return smallest


def _rotation_z_to(n):
    """The shortest rotation taking ẑ to the unit vector n (Rodrigues), as a matrix."""
    a = np.cross([0.0, 0.0, 1.0], n)
    c = n[2]
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + k + k @ k / (1.0 + c)


def _gamma(task):
    return np.array(task.overrides["initial.gamma"])


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    name = request.param
    return name, _scenario(name), ROBOTS[name]


@pytest.fixture(scope="module")
def drawn(robot):
    name, scenario, _ = robot
    return {
        "configurations": tasks.configurations(scenario, 4, SEED),
        "circles": tasks.circles(scenario, 2, SEED),
        "point_to_point": tasks.point_to_point(scenario, 2, SEED),
    }


def _check_configuration(model, spec, task, sampled, moves):
    gamma = _gamma(task)
    assert len(gamma) == model.dof
    for c, g in enumerate(gamma):
        if c in sampled:
            lo, hi = sampled[c]
            assert lo <= g <= hi
        else:
            assert g == pytest.approx(spec["gamma0"][c], abs=1e-12)
    sigma = _sigma(model, gamma, moves)
    assert sigma >= MIN_SIGMA - 1e-8
    assert task.parameters["sigma_0"] == pytest.approx(sigma, rel=1e-6)


def test_configurations_are_inside_the_ranges_and_away_from_singularities(robot, drawn):
    _, scenario, spec = robot
    for kind in drawn:
        for task in drawn[kind]:
            _check_configuration(scenario.model, spec, task, spec["sampled"], spec["moves"])


def test_a_caller_range_samples_an_unlimited_rail_and_tracks_the_cart():
    scenario = _scenario("tracking_cbf")
    spec = ROBOTS["tracking_cbf"]
    names = scenario.model.joint_names
    ranges = {"rail": (-0.3, 0.3), "elbow": (0.5, 2.5)}
    drawn = tasks.configurations(scenario, 4, SEED, joints=names, ranges=ranges)
    sampled = {c: PI for c in range(1, 7)} | {0: ranges["rail"], 3: ranges["elbow"]}
    # With the rail sampled, the cart is tracked (the rail moves it) and the hand has 7 columns.
    moves = {"cart": [0], "wrist_3": list(range(7))}
    for task in drawn:
        _check_configuration(scenario.model, spec, task, sampled, moves)
        assert task.parameters["gamma.rail"] == task.overrides["initial.gamma"][0]
    # The IK may slide the rail, but holds the cart (its `hold` reference) along the circle.
    model = scenario.model
    for task in tasks.circles(scenario, 2, SEED, joints=names, ranges=ranges):
        cart = _pose(model, _gamma(task), "cart").translation()
        rails = [gamma[0] for gamma in task.path]
        assert all(-0.3 <= r <= 0.3 for r in rails)
        for gamma in task.path:
            assert np.linalg.norm(_pose(model, gamma, "cart").translation() - cart) <= 1e-6
            assert _sigma(model, gamma, moves) >= MIN_SIGMA / 2 - 1e-8


def test_circles_are_reached_by_the_ik_at_their_points(robot, drawn):
    _, scenario, spec = robot
    model = scenario.model
    for task in drawn["circles"]:
        ref = task.overrides["control.end_effector_reference"]
        assert ref["type"] == "circle"
        assert 0.05 <= ref["radius"] <= 0.2 and 0.1 <= abs(ref["rate"]) <= 0.4
        normal = np.array(ref["normal"])
        assert np.linalg.norm(normal) == pytest.approx(1.0, abs=1e-12)
        plane = _rotation_z_to(normal)
        gamma0 = _gamma(task)
        assert len(task.path) == 8
        assert np.array_equal(task.path[0], gamma0)
        held = {f: _pose(model, gamma0, f) for f in spec["moves"] if f != spec["end_effector"]}
        for k, gamma in enumerate(task.path):
            phase = math.copysign(1.0, ref["rate"]) * 2.0 * math.pi * k / 8
            point = np.array(ref["center"]) + ref["radius"] * plane @ [
                math.cos(phase), math.sin(phase), 0.0
            ]
            hand = _pose(model, gamma, spec["end_effector"])
            assert np.linalg.norm(hand.translation() - point) <= 1e-6
            q = (pydq.Quaternion(ref["attitude"]).conj() * hand.rotation()).to_array()
            assert _angle(q) <= 1e-6
            for frame, pose in held.items():  # the base's frame keeps its pose (hold)
                now = _pose(model, gamma, frame)
                assert np.linalg.norm(now.translation() - pose.translation()) <= 1e-6
            for c, g in enumerate(gamma):
                if c in spec["sampled"]:
                    lo, hi = spec["sampled"][c]
                    assert lo <= g <= hi
                else:
                    assert g == gamma0[c]
            assert _sigma(model, gamma, spec["moves"]) >= MIN_SIGMA / 2 - 1e-8


def test_point_to_point_moves_are_reached_along_their_segment(robot, drawn):
    _, scenario, spec = robot
    model = scenario.model
    for task in drawn["point_to_point"]:
        ref = task.overrides["control.end_effector_reference"]
        assert set(ref) == {"type", "offset", "start", "duration"}
        offset = np.array(ref["offset"])
        assert 0.05 <= np.linalg.norm(offset) <= 0.2
        assert np.linalg.norm(offset) == pytest.approx(task.parameters["distance"], rel=1e-12)
        assert ref["start"] == 1.0 and 2.0 <= ref["duration"] <= 6.0
        start = _pose(model, _gamma(task), spec["end_effector"])
        assert len(task.path) == 4
        for k, gamma in enumerate(task.path, start=1):
            hand = _pose(model, gamma, spec["end_effector"])
            target = start.translation() + k / 4 * offset
            assert np.linalg.norm(hand.translation() - target) <= 1e-6
            q = (start.rotation().conj() * hand.rotation()).to_array()
            assert _angle(q) <= 1e-6
            assert _sigma(model, gamma, spec["moves"]) >= MIN_SIGMA / 2 - 1e-8


def test_point_to_point_runs_start_on_their_reference(robot, drawn):
    _, scenario, _ = robot
    for task in drawn["point_to_point"]:
        run = pydq.simulate(task.apply(scenario), duration=0.05)
        assert np.array_equal(run.gamma[0], _gamma(task))  # also from gamma_deg (two arms)
        assert run.position_error[0].max() < 1e-9
        assert run.attitude_error[0].max() < 1e-9


def test_a_circle_run_starts_on_its_reference(robot, drawn):
    _, scenario, _ = robot
    for task in drawn["circles"]:
        run = pydq.simulate(task.apply(scenario), duration=0.05)
        assert np.array_equal(run.gamma[0], _gamma(task))
        assert run.position_error[0].max() < 1e-9
        assert run.attitude_error[0].max() < 1e-9


def test_the_same_seed_draws_the_same_tasks():
    scenario = _scenario("panda_bus_tracking")
    a = tasks.configurations(scenario, 3, SEED)
    assert tasks.configurations(scenario, 3, SEED) == a
    assert tasks.configurations(scenario, 2, SEED) == a[:2]  # task i whatever the count
    b = tasks.configurations(scenario, 3, SEED + 1)
    assert all(not np.array_equal(_gamma(x), _gamma(y)) for x, y in zip(a, b))
    circles = tasks.circles(scenario, 2, SEED)
    assert tasks.circles(scenario, 1, SEED) == circles[:1]
    assert tasks.circles(scenario, 2, SEED + 1) != circles


def test_tasks_pickle(drawn):
    for kind in drawn:
        for task in drawn[kind]:
            again = pickle.loads(pickle.dumps(task))
            assert again == task and type(again) is tasks.Task
    task = drawn["point_to_point"][0]
    scenario = _scenario(task.parameters["scenario"])
    again = pickle.loads(pickle.dumps(task))
    assert again.apply(scenario).to_toml() == task.apply(scenario).to_toml()


MOVING_BASE = {"control.base_reference": {"type": "constant", "offset": [0.1, 0, 0]}}


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda s: tasks.circles(s, 1, radius=(-0.1, 0.2)), "radius"),
        (lambda s: tasks.circles(s, 1, rate=(0.4, 0.1)), "low <= high"),
        (lambda s: tasks.configurations(s, 1, min_sigma=10.0), "none of 200 draws"),
        (lambda s: tasks.circles(s, 1, min_sigma=10.0, max_attempts=20), "none of 20 draws"),
        (lambda s: tasks.configurations(s, 1, joints=["rail"]), "rail"),
        (lambda s: tasks.configurations(s, 1, ranges={"knee": (0, 1)}), "knee"),
        (lambda s: tasks.configurations(s, -1), "count"),
        (lambda s: tasks.point_to_point(s, 1, duration=(2.0, 60.0)), "duration"),
        (lambda s: tasks.circles(s, 1, points=0), "points"),
        (lambda s: tasks.circles(s.with_overrides(MOVING_BASE), 1), "hold"),
        (lambda s: tasks.configurations(_scenario("free_response_1"), 1), "tracking"),
    ],
)
def test_bad_arguments_are_refused(call, message):
    with pytest.raises(ValueError, match=message):
        call(_scenario("tracking_cbf"))


def test_a_coupled_follower_is_neither_sampled_nor_left_behind(tmp_path):
    # The Panda on its bus with its second finger coupled to the first (`mimic = "coupled"`)
    # and every joint actuated: the scenario refuses an initial Γ whose follower differs from
    # m Γ_leader + o, so every task's Γ(0) must carry the follower along.
    urdf = ROOT / "models" / "example-robot-data" / "panda.urdf"
    model = (ROOT / "models" / "panda_on_bus.toml").read_text()
    model = model.replace(
        'urdf = "example-robot-data/panda.urdf"', f'urdf = "{urdf}"\nmimic = "coupled"'
    )
    (tmp_path / "model.toml").write_text(model)
    text = (ROOT / "scenarios" / "panda_bus_tracking.toml").read_text()
    text = text.replace('model = "../models/panda_on_bus.toml"', 'model = "model.toml"')
    start, end = text.index("actuators = ["), text.index('{ base = "all" }')
    text = text[:start] + 'actuators = [\n    { joint = "all" },\n    ' + text[end:]
    (tmp_path / "scenario.toml").write_text(text)
    scenario = pydq.Scenario.load(tmp_path / "scenario.toml")
    assert scenario.model.couplings == [("panda_finger_joint2", "panda_finger_joint1", 1.0, 0.0)]
    leader, follower = 7, 8
    drawn = (
        tasks.configurations(scenario, 3, SEED)
        + tasks.circles(scenario, 2, SEED)
        + tasks.point_to_point(scenario, 2, SEED)
    )
    for task in drawn:
        assert "gamma.panda_finger_joint1" in task.parameters
        assert "gamma.panda_finger_joint2" not in task.parameters
        gamma = task.apply(scenario).initial_state[8 : 8 + scenario.model.dof]
        assert gamma[follower] == gamma[leader] == task.parameters["gamma.panda_finger_joint1"]
    run = pydq.simulate(drawn[-1].apply(scenario), duration=0.01)
    assert np.array_equal(run.gamma[0][[leader, follower]], gamma[[leader, follower]])
    with pytest.raises(ValueError, match="follows 'panda_finger_joint1'"):
        tasks.configurations(scenario, 1, joints=["panda_joint1", "panda_finger_joint2"])
