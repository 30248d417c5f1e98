"""The pose tracker step by step: a loop closed in Python reproduces pydq.simulate."""

import numpy as np
import pytest

import pydq
from conftest import ROOT

CENTER = [0.5, 1.0, -0.08]  # Table 5.12, as in scenarios/tracking_pinv.toml


def rk4(model, x, h, tau, base_wrench):
    f = lambda x: model.dynamics(x, tau, base_wrench=base_wrench)[0]  # noqa: E731
    k1 = f(x)
    k2 = f(x + 0.5 * h * k1)
    k3 = f(x + 0.5 * h * k2)
    k4 = f(x + h * k3)
    x = x + h / 6 * k1 + h / 3 * k2 + h / 3 * k3 + h / 6 * k4
    x[:8] = pydq.DualQuaternion(x[:8]).normalize().to_array()
    return x


@pytest.mark.parametrize("allocator", ["pinv", "sda", "qp"])
def test_closed_loop_in_python_matches_simulate(model, allocator):
    """tracking_pinv for 0.5 s: control at 1 kHz with the command held, RK4 at 1 ms."""
    tracker = pydq.PoseTracker(
        model, "cart", "wrist_3", end_effector_reference=pydq.Reference.circle(CENTER),
        allocator=allocator,
    )
    x = model.initial_state(model.reference_gamma)
    h = 1e-3
    for k in range(500):
        u = tracker.step(x, k * h)
        assert u.shape == (model.dof,)
        tau, base_wrench = tracker.input()
        assert np.array_equal(tau, u) and np.all(base_wrench == 0)
        x = rk4(model, x, h, tau, base_wrench)
    tracker.step(x, 0.5)
    if allocator != "pinv":
        assert tracker.position_error[1] < 0.3
        return
    run = pydq.simulate(ROOT / "scenarios" / "tracking_pinv.toml", duration=0.5)
    assert np.allclose(x[8 : 8 + model.dof], run.gamma[-1], atol=1e-9, rtol=0)
    assert np.allclose(tracker.position_error, run.position_error[-1], atol=1e-9, rtol=0)
    assert tracker.lyapunov == pytest.approx(run.lyapunov[-1], rel=1e-6)


def test_qp_reuses_its_active_set_without_changing_the_command(model):
    """The QP with and without the reuse of the previous active set, on the same states."""
    trackers = [
        pydq.PoseTracker(
            model, "cart", "wrist_3", end_effector_reference=pydq.Reference.circle(CENTER),
            allocator="qp", reuse_active_set=reuse,
        )
        for reuse in (True, False)
    ]
    assert trackers[0].qp_source is None
    x = model.initial_state(model.reference_gamma)
    h = 1e-3
    sources = [[], []]
    for k in range(300):
        u = [tr.step(x, k * h) for tr in trackers]
        assert np.allclose(u[0], u[1], atol=1e-9, rtol=0)
        for s, tr in zip(sources, trackers):
            s.append(tr.qp_source)
        tau, base_wrench = trackers[0].input()
        x = rk4(model, x, h, tau, base_wrench)
    assert sources[0].count("Reused") > 290
    assert "Reused" not in sources[1]
    assert pydq.PoseTracker(model, 1, 7).qp_source is None


def test_references():
    c = pydq.Reference.circle(CENTER)
    pose, velocity, acceleration = c.sample(0.0)
    assert isinstance(pose, pydq.DualQuaternion)
    assert pose.norm() == pytest.approx(np.sqrt(1 + pose.dual.norm() ** 2))
    start = pydq.DualQuaternion()
    end = pydq.DualQuaternion.from_rotation_translation(pydq.Quaternion(), [0.1, 0, 0])
    p2p = pydq.Reference.point_to_point(start, end, 2.0)
    assert np.allclose(p2p.sample(2.0)[0].to_array(), end.to_array())
    assert np.allclose(p2p.sample(0.0)[1].to_array(), 0)
    const = pydq.Reference.constant(end)
    assert np.allclose(const.sample(5.0)[0].to_array(), end.to_array())


def test_callable_and_constant_references(model):
    x = model.initial_state(model.reference_gamma)
    target = pydq.DualQuaternion(model.body_poses(x)[-1])
    zero = pydq.DualQuaternion(np.zeros(8))
    by_call = pydq.PoseTracker(
        model, 1, "wrist_3", end_effector_reference=lambda t: (target, zero, zero)
    )
    by_pose = pydq.PoseTracker(model, 1, 7, end_effector_reference=target.to_array())
    held = pydq.PoseTracker(model, 1, 7)
    u = [tr.step(x, 0.0) for tr in (by_call, by_pose, held)]
    assert np.allclose(u[0], u[1]) and np.allclose(u[1], u[2])
    assert np.allclose(held.position_error, 0, atol=1e-12)


def test_tracker_errors(model):
    x = model.initial_state(model.reference_gamma)
    with pytest.raises(ValueError, match="allocator"):
        pydq.PoseTracker(model, 1, 7, allocator="magic")
    with pytest.raises(ValueError, match="no body named"):
        pydq.PoseTracker(model, "cart", "hand")
    with pytest.raises(pydq.SmmError, match="gains"):
        pydq.PoseTracker(model, 1, 7, base_gains=(-1.0, 1.0))
    with pytest.raises(pydq.SmmError):
        pydq.PoseTracker(model, 1, 7, allocator="qp", p_delta=0.0)
    with pytest.raises(pydq.SmmError):
        pydq.Reference.constant(np.zeros(8))  # not a unit pose
    bad = pydq.PoseTracker(model, 1, 7, end_effector_reference=lambda t: (1, 2))
    with pytest.raises(ValueError, match="expected"):
        bad.step(x, 0.0)
    raising = pydq.PoseTracker(model, 1, 7, end_effector_reference=lambda t: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        raising.step(x, 0.0)
    ok = pydq.PoseTracker(model, 1, 7)
    with pytest.raises(ValueError, match="expected shape"):
        ok.step(x[:5], 0.0)


def test_tracker_from_settings_with_barriers_matches_simulate(model):
    """tracking_cbf for 0.3 s from the settings dict: the thesis's tracker plus its w_T row."""
    settings = pydq.tracker_settings()
    assert settings["allocation"]["method"] == "qp"  # Table 5.15's QP
    assert [b["name"] for b in settings["allocation"]["barriers"]] == ["elbow", "wrist"]
    settings["allocation"]["barriers"].append({
        "name": "w_T",
        "function": {"type": "task_manipulability", "bodies": [1, 7]},
        "condition": {"type": "exponential", "h_min": 5e-3, "k1": 4.0, "k0": 4.0},
    })
    tracker = pydq.PoseTracker.from_settings(
        model, settings, end_effector_reference=pydq.Reference.circle(CENTER)
    )
    follows_tracking_cbf(model, tracker)


def test_a_scenario_s_tracker_table_is_the_settings_dict(model):
    """The `[control.tracker]` table of scenarios/tracking_cbf.toml, as Python reads the file
    (names for indices, defaults left out), is the dict `from_settings` takes: it builds the
    tracker of that scenario's run."""
    tomllib = pytest.importorskip("tomllib")
    text = (ROOT / "scenarios" / "tracking_cbf.toml").read_text()
    table = tomllib.loads(text)["control"]["tracker"]
    assert table["base"] == "cart" and "actuators" not in table
    tracker = pydq.PoseTracker.from_settings(
        model, table, end_effector_reference=pydq.Reference.circle(CENTER)
    )
    follows_tracking_cbf(model, tracker)


def follows_tracking_cbf(model, tracker):
    """`tracker` closing the loop for 0.3 s from Table 5.5's configuration ends where a run of
    scenarios/tracking_cbf.toml does."""
    x = model.initial_state(model.reference_gamma)
    h = 1e-3
    for k in range(300):
        tracker.step(x, k * h)
        tau, base_wrench = tracker.input()
        x = rk4(model, x, h, tau, base_wrench)
    tracker.step(x, 0.3)
    run = pydq.simulate(ROOT / "scenarios" / "tracking_cbf.toml", duration=0.3)
    assert np.allclose(x[8 : 8 + model.dof], run.gamma[-1], atol=1e-9, rtol=0)
    assert tracker.lyapunov == pytest.approx(run.lyapunov[-1], rel=1e-6)


def test_settings_by_name_build_the_tracker_of_their_indices(model):
    """Bodies, actuated joints and barrier coordinates given by the model's names (as a
    scenario gives them) command exactly what the same settings by index command."""
    by_index = pydq.tracker_settings()
    by_index["allocation"]["barriers"].append({
        "name": "w_T",
        "function": {"type": "task_manipulability", "bodies": [1, 7]},
        "condition": {"type": "exponential", "h_min": 5e-3, "k1": 4.0, "k0": 4.0},
    })
    by_name = pydq.tracker_settings()
    by_name["base"], by_name["end_effector"] = "cart", "wrist_3"
    by_name["actuators"] = [{"joint": j} for j in model.joint_names]
    elbow, wrist = by_name["allocation"]["barriers"]
    elbow["function"]["index"], wrist["function"]["index"] = "elbow", "wrist_2"
    by_name["allocation"]["barriers"].append({
        **by_index["allocation"]["barriers"][2],
        "function": {"type": "task_manipulability", "bodies": ["cart", "wrist_3"]},
    })
    circle = pydq.Reference.circle(CENTER)
    trackers = [
        pydq.PoseTracker.from_settings(model, s, end_effector_reference=circle)
        for s in (by_index, by_name)
    ]
    x = model.initial_state(model.reference_gamma)
    x[8 + 5] += 0.3  # off Table 5.5's configuration, so that every row matters
    u = [t.step(x, 0.7) for t in trackers]
    assert np.array_equal(u[0], u[1]) and np.any(u[0] != 0)
    # The constructor takes joint names too.
    direct = pydq.PoseTracker(
        model, "cart", "wrist_3", end_effector_reference=circle, actuated=model.joint_names,
    )
    by_coordinate = pydq.PoseTracker(
        model, 1, 7, end_effector_reference=circle, actuated=list(range(model.dof)),
    )
    assert np.array_equal(direct.step(x, 0.7), by_coordinate.step(x, 0.7))
    by_name["allocation"]["barriers"][1]["function"]["index"] = "wrist_9"
    with pytest.raises(ValueError, match=r"`allocation.barriers\[1\].function.index`: the model has no joint `wrist_9`"):
        pydq.PoseTracker.from_settings(model, by_name)


def test_a_coupled_follower_is_not_actuated_by_default(tmp_path):
    """On the Panda with its second finger coupled to the first, the constructor's default
    actuates every coordinate but the follower's, as `from_settings`'s `"all"` does (actuating
    both a follower and its leader is refused: one input would move both). The bus is held by
    its thrusters, as in scenarios/panda_bus_tracking.toml."""
    urdf = ROOT / "models" / "example-robot-data" / "panda.urdf"
    text = (ROOT / "models" / "panda_on_bus.toml").read_text().replace(
        'urdf = "example-robot-data/panda.urdf"', f'urdf = "{urdf}"\nmimic = "coupled"'
    )
    (tmp_path / "coupled.toml").write_text(text)
    model = pydq.Model.load(tmp_path / "coupled.toml")
    assert model.couplings == [("panda_finger_joint2", "panda_finger_joint1", 1.0, 0.0)]
    settings = {
        "base": "bus", "end_effector": "panda_hand_tcp",
        "base_gains": {"k": 1.0, "p": 1.0}, "end_effector_gains": {"k": 3.0, "p": 3.0},
        "allocation": {"method": "qp", "p_delta": 1e-5},
        "actuators": [{"joint": "all"}, {"base": "all"}],
    }
    thrusters = list(range(6))
    direct = pydq.PoseTracker(
        model, "bus", "panda_hand_tcp", allocator="qp", p_delta=1e-5, base_actuated=thrusters
    )
    by_settings = pydq.PoseTracker.from_settings(model, settings)
    gamma = np.array([0.1, -0.785398, 0.2, -2.356194, 0.1, 1.570796, 0.785398, 0.02, 0.02])
    x = model.initial_state(gamma)
    u = direct.step(x, 0.1)
    assert u.shape == (model.dof - 1 + 6,)
    assert np.array_equal(u, by_settings.step(x, 0.1)) and np.any(u != 0)
    with pytest.raises(pydq.SmmError, match="follows the second"):
        pydq.PoseTracker(
            model, "bus", "panda_hand_tcp", allocator="qp", actuated=list(range(model.dof)),
            base_actuated=thrusters,
        )


def test_tracker_settings_are_refused_with_their_reason(model):
    settings = pydq.tracker_settings()
    settings["allocation"]["barriers"][0]["function"] = {
        "type": "limits", "index": 3, "min": 1.0, "max": 0.0,
    }
    with pytest.raises(pydq.SmmError, match="barrier `elbow`"):
        pydq.PoseTracker.from_settings(model, settings)
    settings = pydq.tracker_settings()
    settings["base_gainz"] = settings.pop("base_gains")
    with pytest.raises(ValueError, match="base_gainz"):
        pydq.PoseTracker.from_settings(model, settings)
