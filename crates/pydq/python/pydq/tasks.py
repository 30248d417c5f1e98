"""Sampled tasks for campaigns (``docs/campaigns.md``, "Sampled tasks"): initial configurations
away from singularities, circles and point-to-point moves of the end effector that start at its
pose at t = 0 and that a damped-least-squares IK reaches, drawn reproducibly from a seed.

Task ``i`` of seed ``s`` is drawn from its own generator ``numpy.random.default_rng([s, i])``:
the same seed gives the same tasks, and task ``i`` is the same however many are drawn.

The singularity measure σ of a tracked frame is the smallest singular value of its body
Jacobian (2.54) (``Model.jacobian``, 8 × D, the dual velocity ``ω + ε v`` of the frame in its
own axes: rows 1–3 are ω, rows 5–7 the velocity v of the frame's origin, rows 0 and 4 are zero)
restricted to the six twist rows and to the columns of the controlled joints (sampled and
actuated) that move the frame.
"""

import math
import os
from dataclasses import dataclass

import numpy as np

from ._pydq import DualQuaternion, Quaternion, Scenario

__all__ = ["Task", "circles", "configurations", "point_to_point"]

# The twist rows [ω; v] of an 8-row body Jacobian (the rows `manipulability` keeps, (5.4)).
TWIST_ROWS = [1, 2, 3, 5, 6, 7]
# The IK's tolerances: position [m] and attitude [rad] errors of every tracked frame.
IK_TOLERANCE = 1e-6
IK_DAMPING = 1e-2
IK_MAX_STEP = 0.3  # [rad or m] per iteration, per coordinate
IK_ITERATIONS = 200


@dataclass(frozen=True)
class Task:
    """One sampled task: ``overrides`` for ``Scenario.with_overrides``, ``parameters``, a flat
    dict of numbers and strings (a row of a results table), and ``path``, the Γ the IK reached
    at each point it checked (none for a configuration). Pickles (plain values only)."""

    kind: str
    overrides: dict
    parameters: dict
    path: tuple = ()

    def apply(self, scenario):
        """``scenario`` (a ``Scenario`` or a path) with the task's overrides."""
        return _scenario(scenario).with_overrides(self.overrides)


@dataclass
class _Tracked:
    """A tracked body or named frame: its name, body index, pose in that body (None: the body's
    own frame) and the columns of Γ (controlled coordinates) that move it."""

    name: str
    body: int
    offset: object
    columns: list


class _Setup:
    """What every draw of a scenario needs: its nominal model, initial state, the sampled
    coordinates with their ranges, the controlled ones and the tracked frames."""

    def __init__(self, scenario, joints, ranges, what):
        self.scenario = _scenario(scenario)
        self.what = what
        doc = self.scenario.to_dict()
        self.control = control = doc.get("control", {})
        if control.get("controller") != "tracking":
            raise ValueError(
                f"{what}: the scenario must have `controller = \"tracking\"` "
                f"(got {control.get('controller')!r})"
            )
        tracker = control.get("tracker", {})
        self.model = model = self.scenario.model
        self.gamma0, self.base_pose = _initial_state(self.scenario)
        self.initial = dict(doc.get("initial", {}))
        names = model.joint_names
        offsets = np.cumsum([0] + [_joint_dof(k) for k in model.joint_types])
        # A coupling's follower moves with its leader (Γ_f = m Γ_l + o): it is neither sampled
        # nor actuated, and its column of a Jacobian adds to its leader's (m J_f).
        self.couplings = [
            (int(offsets[names.index(f)]), int(offsets[names.index(l)]), m, o)
            for f, l, m, o in model.couplings
        ]
        followers = {f: l for f, l, _, _ in model.couplings}
        actuated = _actuated_joints(tracker.get("actuators"), names, offsets, followers)
        ranges = dict(ranges or {})
        explicit = joints is not None
        joints = list(actuated if joints is None else joints)
        if len(set(joints)) != len(joints):
            raise ValueError(f"{what}: `joints` names a joint twice: {joints}")
        for name in ranges:
            if name not in joints:
                raise ValueError(
                    f"{what}: `ranges` gives {name!r}, which is not sampled (sampled: "
                    f"{', '.join(joints)})"
                )
        self.joints, self.coordinates, low, high = [], [], [], []
        for name in joints:
            if name not in names:
                raise ValueError(f"{what}: no joint named {name!r} (joints: {', '.join(names)})")
            if name in followers:
                raise ValueError(
                    f"{what}: joint {name!r} follows {followers[name]!r} (a coupling): sample "
                    "its leader"
                )
            j = names.index(name)
            kind = model.joint_types[j]
            if kind not in ("R", "P"):
                raise ValueError(
                    f"{what}: joint {name!r} has {_joint_dof(kind)} coordinates ({kind}); only "
                    "one-coordinate joints (R, P) are sampled"
                )
            lo, hi = _range(name, kind, ranges.get(name), model.joint_limits[j], what)
            if lo is None:
                if explicit:
                    raise ValueError(
                        f"{what}: prismatic joint {name!r} has no limits in the model: give its "
                        "range in `ranges`"
                    )
                continue  # an unlimited prismatic joint keeps its scenario value
            self.joints.append(name)
            self.coordinates.append(int(offsets[j]))
            low.append(lo)
            high.append(hi)
        if not self.joints:
            raise ValueError(f"{what}: no joint to sample")
        self.low, self.high = np.array(low), np.array(high)
        # The IK moves the sampled joints the tracker actuates; σ is over their columns.
        self.controlled = [c for c, n in zip(self.coordinates, self.joints) if n in actuated]
        frames = {f[0]: (f[1], DualQuaternion(f[2])) for f in model.frames}
        x0 = self.state(self.gamma0)
        self.tracked = []
        if "end_effector_offset" in tracker:
            raise ValueError(
                f"{what}: `control.tracker.end_effector_offset` is not supported: name the "
                "end effector's frame in the model file instead"
            )
        for key in ("base", "end_effector"):
            name = tracker[key]
            if not isinstance(name, str):  # a body's index
                name = model.body_names[name]
            if name in model.body_names:  # a body's name wins over a frame's, as the tracker's
                body, offset = model.body_names.index(name), None
            else:
                body, offset = frames[name]
            jac = self.jacobian(x0, name)
            columns = [c for c in self.controlled if np.any(jac[:, c] != 0.0)]
            self.tracked.append(_Tracked(name, body, offset, columns))
        self.base, self.end_effector = self.tracked

    def state(self, gamma):
        """The state at rest with joints at ``gamma`` and the base at its initial pose."""
        return self.model.initial_state(gamma, base_pose=self.base_pose)

    def follow(self, gamma):
        """``gamma`` with every follower's coordinate set from its leader's, in place."""
        for f, l, m, o in self.couplings:
            gamma[f] = m * gamma[l] + o
        return gamma

    def jacobian(self, x, name):
        """``Model.jacobian`` of ``name`` with each follower's column added, times its
        multiplier, to its leader's: the frame's velocity per unit rate of a free coordinate."""
        jac = self.model.jacobian(x, name)
        for f, l, m, _ in self.couplings:
            jac[:, l] += m * jac[:, f]
        return jac

    def pose(self, poses, tracked):
        """The inertial pose of ``tracked`` from the body poses ``poses`` (``Model.body_poses``)."""
        pose = DualQuaternion(poses[tracked.body])
        return pose if tracked.offset is None else pose * tracked.offset

    def sigma(self, x):
        """σ: the smallest singular value over the tracked frames that a controlled joint moves
        (the module's docstring); infinite if none."""
        sigmas = []
        for t in self.tracked:
            if t.columns:
                jac = self.jacobian(x, t.name)[TWIST_ROWS][:, t.columns]
                sigmas.append(np.linalg.svd(jac, compute_uv=False)[-1])
        return min(sigmas, default=math.inf)

    def gamma_overrides(self, gamma):
        """The overrides that start the scenario at ``gamma``: ``initial.gamma``, after an
        ``initial`` table without ``gamma_deg`` when the scenario gives its Γ in degrees."""
        out = {}
        if "gamma_deg" in self.initial:
            out["initial"] = {k: v for k, v in self.initial.items() if k != "gamma_deg"}
        out["initial.gamma"] = [float(g) for g in gamma]
        return out

    def parameters(self, kind, index, seed, attempts, gamma, sigma_0):
        """The parameters every task has: kind, index, seed, draws, each sampled Γ, σ at t = 0."""
        out = {
            "kind": kind,
            "scenario": self.scenario.name,
            "index": index,
            "seed": seed,
            "attempts": attempts,
        }
        for name, c in zip(self.joints, self.coordinates):
            out[f"gamma.{name}"] = float(gamma[c])
        out["sigma_0"] = float(sigma_0)
        return out

    def draw_configuration(self, rng, min_sigma):
        """Γ uniform in the ranges on the sampled joints, the others at their initial values,
        with its σ; None if σ < ``min_sigma``."""
        gamma = self.gamma0.copy()
        gamma[self.coordinates] = rng.uniform(self.low, self.high)
        self.follow(gamma)
        sigma = self.sigma(self.state(gamma))
        return (gamma, sigma) if sigma >= min_sigma else None

    def solve(self, gamma, target):
        """The damped-least-squares IK: the controlled joints from ``gamma`` moving the end
        effector to the pose ``target`` while the base's tracked frame keeps its pose (its
        ``hold``), the system's base fixed at its initial pose, every iterate clipped into the
        ranges. Γ at the solution with its σ, or None if it does not reach ``IK_TOLERANCE``."""
        x = self.state(gamma)
        poses = self.model.body_poses(x)
        tasks = [(self.end_effector, target)]
        if self.base.columns:
            tasks.append((self.base, self.pose(poses, self.base)))
        columns = sorted({c for t, _ in tasks for c in t.columns})
        bounds = {c: (lo, hi) for c, lo, hi in zip(self.coordinates, self.low, self.high)}
        low = np.array([bounds[c][0] for c in columns])
        high = np.array([bounds[c][1] for c in columns])
        gamma = gamma.copy()
        for _ in range(IK_ITERATIONS):
            rows, errors, worst = [], [], 0.0
            for tracked, goal in tasks:
                pose = self.pose(poses, tracked)
                position = goal.translation() - pose.translation()
                attitude = _rotation_vector(goal.rotation() * pose.rotation().conj())
                worst = max(worst, np.linalg.norm(position), np.linalg.norm(attitude))
                r = pose.rotation().to_matrix()
                jac = self.jacobian(x, tracked.name)[:, columns]
                rows += [r @ jac[1:4], r @ jac[5:8]]  # inertial ω and origin velocity
                errors += [attitude, position]
            if worst <= IK_TOLERANCE:
                return gamma, self.sigma(x)
            a, e = np.vstack(rows), np.concatenate(errors)
            step = np.linalg.solve(a.T @ a + IK_DAMPING**2 * np.eye(len(columns)), a.T @ e)
            largest = np.abs(step).max()
            if largest > IK_MAX_STEP:
                step *= IK_MAX_STEP / largest
            gamma[columns] = np.clip(gamma[columns] + step, low, high)
            self.follow(gamma)
            x = self.state(gamma)
            poses = self.model.body_poses(x)
        return None

    def reachable(self, gamma, targets, min_sigma_path):
        """Whether the IK reaches each of ``targets`` in turn, from ``gamma`` then from the
        previous solution, with σ ≥ ``min_sigma_path`` at each: the smallest σ and the solutions
        (as tuples), or None."""
        smallest, path = math.inf, []
        for target in targets:
            solved = self.solve(gamma, target)
            if solved is None or solved[1] < min_sigma_path:
                return None
            gamma, sigma = solved
            smallest = min(smallest, sigma)
            path.append(tuple(float(g) for g in gamma))
        return smallest, tuple(path)


def configurations(
    scenario, count, seed=0, *, joints=None, ranges=None, min_sigma=0.05, max_attempts=200
):
    """``count`` initial configurations of ``scenario`` (a ``Scenario`` or a path, a
    ``tracking`` one), each a ``Task`` whose overrides set ``initial.gamma``: the ``joints``
    (names; default the actuated ones) uniform within ``ranges`` (``{joint: (low, high)}``;
    default the model's limits, else ±π for a revolute joint; an unlimited prismatic joint
    needs one, or keeps its scenario value when not named), the others at their scenario
    values, with σ ≥ ``min_sigma`` for each tracked frame a controlled joint moves."""
    what = "configurations"
    setup, count, seed = _begin(scenario, count, seed, joints, ranges, what)
    min_sigma = _non_negative(min_sigma, "min_sigma", what)
    return _draw(setup, "configuration", count, seed, max_attempts, min_sigma, None, None)


def circles(
    scenario,
    count,
    seed=0,
    *,
    radius=(0.05, 0.2),
    rate=(0.1, 0.4),
    both_directions=True,
    joints=None,
    ranges=None,
    min_sigma=0.05,
    min_sigma_path=None,
    points=8,
    max_attempts=200,
):
    """``count`` circles of the end effector of ``scenario``, each a ``Task`` setting
    ``initial.gamma`` (drawn as ``configurations``) and ``control.end_effector_reference`` to
    a circle that starts at the end effector's pose at t = 0 (``center`` placed so), with the
    radius uniform in ``radius`` [m], the rate's magnitude uniform in ``rate`` [rad/s] and its
    sign random (``both_directions``, else positive), the normal uniform on the sphere and the
    attitude the end effector's at t = 0. Only circles the IK reaches at ``points`` evenly
    spaced points, within the ranges and with σ ≥ ``min_sigma_path`` (default ``min_sigma / 2``)
    at each, are kept."""
    what = "circles"
    setup, count, seed = _begin(scenario, count, seed, joints, ranges, what)
    radius = _interval(radius, "radius", what)
    rate = _interval(rate, "rate", what)
    min_sigma, min_sigma_path = _sigmas(min_sigma, min_sigma_path, what)
    points = _points(points, what)
    _movable(setup, what)

    def propose(rng, hand):
        rho = rng.uniform(*radius)
        omega = rng.uniform(*rate) * (rng.choice([-1.0, 1.0]) if both_directions else 1.0)
        normal = _unit_vector(rng)
        plane = _plane_normal_to(normal)
        # The start, center + ρ R(plane) x̂, is the end effector's position.
        center = hand.translation() - rho * plane[:, 0]
        turn = -1.0 if omega < 0.0 else 1.0
        targets = [
            DualQuaternion.from_rotation_translation(
                hand.rotation(), center + rho * plane @ [math.cos(phase), math.sin(phase), 0.0]
            )
            for phase in turn * 2.0 * np.pi * np.arange(points) / points
        ]
        reference = {
            "type": "circle",
            "center": [float(c) for c in center],
            "radius": float(rho),
            "rate": float(omega),
            "normal": [float(n) for n in normal],
            "attitude": [float(q) for q in hand.rotation().to_array()],
        }
        parameters = {"radius": float(rho), "rate": float(omega)}
        parameters.update(_components("normal", normal))
        parameters.update(_components("center", center))
        return reference, parameters, targets

    return _draw(setup, "circle", count, seed, max_attempts, min_sigma, min_sigma_path, propose)


def point_to_point(
    scenario,
    count,
    seed=0,
    *,
    distance=(0.05, 0.2),
    start=1.0,
    duration=(2.0, 6.0),
    joints=None,
    ranges=None,
    min_sigma=0.05,
    min_sigma_path=None,
    points=4,
    max_attempts=200,
):
    """``count`` point-to-point moves of the end effector of ``scenario``, each a ``Task``
    setting ``initial.gamma`` (drawn as ``configurations``) and
    ``control.end_effector_reference`` to a minimum-jerk move by ``offset`` from the end
    effector's position at t = 0 (its attitude kept), in a direction uniform on the sphere,
    ``distance`` [m], ``start`` and ``duration`` [s] uniform in their ranges (a number: fixed).
    Only moves the IK reaches at ``points`` evenly spaced points of the segment (the last one
    its end), within the ranges and with σ ≥ ``min_sigma_path`` (default ``min_sigma / 2``) at
    each, are kept. The move must end within the scenario's duration."""
    what = "point_to_point"
    setup, count, seed = _begin(scenario, count, seed, joints, ranges, what)
    distance = _interval(distance, "distance", what)
    start = _interval(start, "start", what)
    duration = _interval(duration, "duration", what)
    if duration[0] <= 0.0:
        raise ValueError(f"{what}: `duration` must be positive, got {duration[0]}")
    if start[1] + duration[1] > setup.scenario.duration:
        raise ValueError(
            f"{what}: a move may end at {start[1] + duration[1]} s, after the scenario's "
            f"duration {setup.scenario.duration} s: override `duration` first"
        )
    min_sigma, min_sigma_path = _sigmas(min_sigma, min_sigma_path, what)
    points = _points(points, what)
    _movable(setup, what)

    def propose(rng, hand):
        length = rng.uniform(*distance)
        direction = _unit_vector(rng)
        t_start, t_move = rng.uniform(*start), rng.uniform(*duration)
        offset = length * direction
        targets = [
            DualQuaternion.from_rotation_translation(
                hand.rotation(), hand.translation() + (k / points) * offset
            )
            for k in range(1, points + 1)
        ]
        reference = {
            "type": "point_to_point",
            "offset": [float(o) for o in offset],
            "start": float(t_start),
            "duration": float(t_move),
        }
        parameters = {"distance": float(length)}
        parameters.update(_components("direction", direction))
        parameters.update(start=float(t_start), duration=float(t_move))
        return reference, parameters, targets

    return _draw(
        setup, "point_to_point", count, seed, max_attempts, min_sigma, min_sigma_path, propose
    )


def _draw(setup, kind, count, seed, max_attempts, min_sigma, min_sigma_path, propose):
    """Tasks 0..``count`` of ``kind``, task ``i`` from ``default_rng([seed, i])``: each draws Γ
    (kept if σ ≥ ``min_sigma``) then, with ``propose(rng, end effector's pose)`` (None: a
    configuration alone), a reference with its parameters and IK targets (kept if reached with
    σ ≥ ``min_sigma_path``), at most ``max_attempts`` times."""
    max_attempts = _attempts(max_attempts, setup.what)
    tasks = []
    for i in range(count):
        rng = np.random.default_rng([seed, i])
        for attempt in range(1, max_attempts + 1):
            drawn = setup.draw_configuration(rng, min_sigma)
            if drawn is None:
                continue
            gamma, sigma_0 = drawn
            overrides = setup.gamma_overrides(gamma)
            parameters = setup.parameters(kind, i, seed, attempt, gamma, sigma_0)
            if propose is None:
                tasks.append(Task(kind, overrides, parameters))
                break
            x = setup.state(gamma)
            hand = setup.pose(setup.model.body_poses(x), setup.end_effector)
            reference, drawn_parameters, targets = propose(rng, hand)
            reached = setup.reachable(gamma, targets, min_sigma_path)
            if reached is None:
                continue
            overrides["control.end_effector_reference"] = reference
            parameters.update(drawn_parameters)
            parameters["sigma_path"] = float(reached[0])
            tasks.append(Task(kind, overrides, parameters, reached[1]))
            break
        else:
            why = _exhausted(setup.what, i, seed, max_attempts, min_sigma, min_sigma_path)
            raise ValueError(why)
    return tasks


def _scenario(scenario):
    """A ``Scenario`` from a ``Scenario`` or a path."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, os.PathLike)):
        return Scenario.load(scenario)
    raise TypeError(f"expected a pydq.Scenario or a path, got {type(scenario).__name__}")


def _initial_state(scenario):
    """Γ(0) and the base's pose at t = 0 as the scenario's run starts them (the plant
    unperturbed, so that the base is the nominal's)."""
    x0 = scenario.with_overrides({"plant.perturbation": []}).initial_state
    d = scenario.model.dof
    return x0[8 : 8 + d].copy(), x0[:8].copy()


def _actuated_joints(actuators, names, offsets, followers):
    """The names of the joints that ``[control.tracker] actuators`` actuates (a joint by its
    name, ``"all"``, or one of its coordinates in Γ; the base's wrench components are not
    joints): every joint but the couplings' ``followers`` if ``actuators`` is absent or
    ``"all"``, as the tracker's."""
    free = [n for n in names if n not in followers]
    if actuators is None:
        return free
    out = []
    for actuator in actuators:
        joint = actuator.get("joint") if isinstance(actuator, dict) else None
        if joint is None:
            continue  # `{ base = ... }`
        if joint == "all":
            chosen = free
        elif isinstance(joint, str):
            chosen = [joint]
        else:  # a coordinate of Γ: its joint
            chosen = [names[int(np.searchsorted(offsets, joint, side="right")) - 1]]
        out += [n for n in chosen if n not in out]
    return out


def _joint_dof(kind):
    """The coordinates of a joint type (`Model.joint_types` letters)."""
    return {"R": 1, "P": 1, "C": 2, "S": 3, "U": 3}[kind]


def _range(name, kind, given, limits, what):
    """The sampling range of joint ``name``: ``given``, else its limits, else ±π for a
    revolute joint; (None, None) for an unlimited prismatic joint."""
    if given is not None:
        lo, hi = _interval(given, f"ranges[{name!r}]", what, signed=True)
        return lo, hi
    if limits[0] is not None and limits[1] is not None:
        return float(limits[0]), float(limits[1])
    if kind == "R":
        return -math.pi, math.pi
    return None, None


def _interval(value, name, what, signed=False):
    """``(low, high)`` from a pair or a number (fixed); finite, ``low ≤ high``, and ≥ 0 unless
    ``signed``."""
    try:
        lo, hi = (value, value) if np.ndim(value) == 0 else value
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise ValueError(
            f"{what}: `{name}` must be a number or a pair (low, high), got {value!r}"
        ) from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise ValueError(f"{what}: `{name}` must be finite with low <= high, got ({lo}, {hi})")
    if not signed and lo < 0.0:
        raise ValueError(f"{what}: `{name}` must not be negative, got ({lo}, {hi})")
    return lo, hi


def _non_negative(value, name, what):
    """``value`` as a float, refused unless finite and ≥ 0."""
    value = float(value)
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"{what}: `{name}` must be a finite number >= 0, got {value}")
    return value


def _sigmas(min_sigma, min_sigma_path, what):
    """``min_sigma`` and ``min_sigma_path`` (default ``min_sigma / 2``), checked."""
    min_sigma = _non_negative(min_sigma, "min_sigma", what)
    path = min_sigma / 2 if min_sigma_path is None else min_sigma_path
    return min_sigma, _non_negative(path, "min_sigma_path", what)


def _points(points, what):
    """The IK's number of points, ≥ 1."""
    if int(points) != points or points < 1:
        raise ValueError(f"{what}: `points` must be a positive integer, got {points!r}")
    return int(points)


def _attempts(max_attempts, what):
    """The draws allowed per task, ≥ 1."""
    if int(max_attempts) != max_attempts or max_attempts < 1:
        raise ValueError(f"{what}: `max_attempts` must be a positive integer, got {max_attempts!r}")
    return int(max_attempts)


def _begin(scenario, count, seed, joints, ranges, what):
    """The setup of a draw, with ``count`` and ``seed`` checked."""
    if int(count) != count or count < 0:
        raise ValueError(f"{what}: `count` must be an integer >= 0, got {count!r}")
    if int(seed) != seed or seed < 0:
        raise ValueError(f"{what}: `seed` must be an integer >= 0, got {seed!r}")
    return _Setup(scenario, joints, ranges, what), int(count), int(seed)


def _movable(setup, what):
    """Refuses a scenario whose end effector no controlled joint moves, or whose base frame's
    reference is not ``hold`` (the IK holds it)."""
    if not setup.end_effector.columns:
        raise ValueError(f"{what}: no sampled, actuated joint moves `{setup.end_effector.name}`")
    base = setup.control.get("base_reference", {"type": "hold"})
    if base.get("type") != "hold":
        raise ValueError(
            f"{what}: the base's reference must be `hold` (the IK holds the base's frame), "
            f"got {base.get('type')!r}"
        )


def _exhausted(what, index, seed, attempts, min_sigma, min_sigma_path):
    """The error of a task that no draw gave (``min_sigma_path`` None: a configuration)."""
    wanted = f"σ ≥ {min_sigma} at t = 0"
    remedy = "lower `min_sigma`, widen `ranges`"
    if min_sigma_path is not None:
        wanted += f", every point reached by the IK with σ ≥ {min_sigma_path}"
        remedy += ", shorten the path, lower `min_sigma_path`"
    return (
        f"{what}: task {index} (seed {seed}): none of {attempts} draws was accepted ({wanted}); "
        f"{remedy} or raise `max_attempts`"
    )


def _unit_vector(rng):
    """A direction uniform on the sphere."""
    while True:
        v = rng.standard_normal(3)
        n = np.linalg.norm(v)
        if n > 1e-9:
            return v / n


def _plane_normal_to(normal):
    """The rotation matrix of the circle's plane with Z along ``normal`` (unit): the shortest
    rotation taking ẑ to it, about x̂ by π for −ẑ, as ``Circle::plane_normal_to`` (the circle
    reference of ``docs/scenarios.md``)."""
    axis = np.cross([0.0, 0.0, 1.0], normal)
    angle = math.atan2(np.linalg.norm(axis), normal[2])
    if np.linalg.norm(axis) > 1e-12:
        q = Quaternion.from_axis_angle(axis / np.linalg.norm(axis), angle)
    elif normal[2] < 0.0:
        q = Quaternion.from_axis_angle([1.0, 0.0, 0.0], math.pi)
    else:
        q = Quaternion.identity()
    return q.to_matrix()


def _rotation_vector(q):
    """The rotation vector (axis × angle, angle in [0, π]) of the unit quaternion ``q``."""
    w, v = q.w, np.array([q.x, q.y, q.z])
    if w < 0.0:
        w, v = -w, -v
    s = np.linalg.norm(v)
    return np.zeros(3) if s == 0.0 else (2.0 * math.atan2(s, w) / s) * v


def _components(name, v):
    """``{name_x: v[0], name_y: v[1], name_z: v[2]}`` as floats."""
    return {f"{name}_{a}": float(c) for a, c in zip("xyz", v)}
