"""The singularity study (docs/study.md): when does the CLF-CBF-QP keep arms off singularities, and
at what cost? Sampled tasks (pydq.tasks) on three robots, under three conditions, each run with
ten allocators through pydq.campaign; the tables of docs/study.md and its figures are rewritten
from the rows of this run.

Run through ./scripts/study (it sets up .venv). `--quick` runs about 50 tasks (the test suite's
check, under 5 minutes on 2 cores) and writes into `--out` instead of docs/.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import pydq

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"

DURATION = 10.0  # [s] of every run
TRACKED = 5e-3  # [m]: a run "tracks" if it completes with the hand's final error below this
W_T_MIN = 5e-3  # the recommended exponential barrier on w_T (scenarios/tracking_cbf.toml)
LAMBDA = 2.0  # [1/s] of every exponential barrier: critically damped, k1 = 2λ, k0 = λ²
MARGINS = (0.05, 0.1, 0.2)  # [rad]: the margin-tuned QPs keep |sin Γ| ≥ sin θ at elbow and wrist
LIGHT_BASE = 0.01  # the base task's weight β of the QPs that use the redundancy
# The relative model error the margin-tuned QPs' sampled barriers are made robust to under the
# ±10 % inertial error: per-body scales on [0.9, 1.1] change M⁻¹ by up to 1/0.9 − 1 ≈ 11 % and
# the drift M⁻¹ C up to 1.1/0.9 − 1 ≈ 22 %.
MODEL_ERROR = 0.25
CONDITIONS = ("nominal", "inertia ±10 %", "disturbance (5.14)")


@dataclass(frozen=True)
class Robot:
    """A robot of the study: its bundled scenario, the joints whose singularities are watched
    (the elbow's and the wrist's, sin²Γ = 0 there), the bodies of its task manipulability w_T,
    the body the disturbance (5.14) pushes, and, for the two-arm spacecraft, the other arm's
    elbow, wrist and hand (the tracker's first body), which the margin-tuned QPs guard too.
    `light_base`: whether the first tracked body's task is redundant (the UR10e's cart on its
    rail, the Panda's bus with its thrusters), so that the light-base variants apply; the
    two-arm spacecraft's first body is arm A's hand, whose task is a task, not a redundancy."""

    scenario: str
    elbow: str
    wrist: str
    w_t_bodies: tuple[str, ...] | None  # None: the tracker's two bodies
    pushed: str
    held_arm: tuple[str, str, str] | None = None
    light_base: bool = True


# w_T of the two-arm spacecraft is arm B's hand's alone: stacked with arm A's, twelve singular
# values multiply into a w_T ten times smaller than the others', which the common h_min would
# not fit.
ROBOTS = {
    "ur10e_rail": Robot("tracking_cbf.toml", "elbow", "wrist_2", None, "cart"),
    "two_arm_spacecraft": Robot("two_arm_tracking.toml", "arm_b_elbow", "arm_b_wrist_2", ("arm_b_wrist_3",), "bus",
                                ("arm_a_elbow", "arm_a_wrist_2", "arm_a_wrist_3"), light_base=False),
    # The Panda with joint 3 braked (models/panda_braked_on_bus.toml): with that joint and the
    # fingers passive (scenarios/panda_bus_tracking.toml) they are the tracker's internal
    # dynamics, which nothing holds and no barrier watches (docs/study.md, "The Panda's
    # passive joint").
    "panda_braked_on_bus": Robot("panda_braked_bus_tracking.toml", "panda_joint4", "panda_joint6", ("panda_link7",),
                                 "bus"),
}

# The allocators, in the tables' order; the margin-tuned ones are named `margin θ` (β = 1) and
# `margin θ, light base` (β = LIGHT_BASE).
VARIANTS = (
    ["pinv", "SDA", "QP (thesis)", "QP (recommended)"]
    + [f"margin {t}" for t in MARGINS]
    + [f"margin {t}, light base" for t in MARGINS]
)


def variants(robot: Robot) -> list[str]:
    """The allocators run on `robot`, in the tables' order."""
    return [v for v in VARIANTS if robot.light_base or not v.endswith("light base")]


def arms(robot: Robot, tracked: list[str]) -> list[tuple[str, str, str, list[str]]]:
    """The guarded arms of `robot`: a name suffix, the elbow, the wrist and the bodies of w_T
    (`tracked`, the tracker's two bodies, where the robot names none); arm A's too on the
    two-arm spacecraft (suffix `_a`)."""
    out = [("", robot.elbow, robot.wrist, list(robot.w_t_bodies) if robot.w_t_bodies else list(tracked))]
    if robot.held_arm:
        elbow, wrist, hand = robot.held_arm
        out.append(("_a", elbow, wrist, [hand]))
    return out


def exponential(h_min: float) -> dict:
    """The exponential condition ḧ + k₁ḣ + k₀(h − h_min) ≥ 0 of every barrier of the study,
    critically damped at λ = LAMBDA: k₁ = 2λ, k₀ = λ²."""
    return {"type": "exponential", "h_min": h_min, "k1": 2.0 * LAMBDA, "k0": LAMBDA * LAMBDA}


def w_t_of(suffix: str, bodies: list[str], condition: dict | None = None) -> dict:
    """A w_T table (a barrier's with its `condition`, or a monitor's without)."""
    w_t = {"name": f"w_T{suffix}", "function": {"type": "task_manipulability", "bodies": list(bodies)}}
    return dict(w_t, condition=condition) if condition else w_t


def barrier_rows(robot: Robot, variant: str, tracked: list[str], model_error: float = 0.0) -> list[dict]:
    """The [[control.tracker.allocation.barriers]] tables of a QP variant (`tracked`: the
    tracker's two bodies), the sampled ones robust to `model_error`."""
    thesis = [  # Table 5.15
        {"name": "elbow", "function": {"type": "elbow", "index": robot.elbow},
         "condition": {"type": "reciprocal", "alpha": 1.0, "b": 1.0, "gamma": 1.0}},
        {"name": "wrist", "function": {"type": "thesis_wrist", "index": robot.wrist},
         "condition": {"type": "reciprocal", "alpha": 150.0, "b": 50.0, "gamma": 10.0}},
    ]
    w_t = w_t_of("", arms(robot, tracked)[0][3], exponential(W_T_MIN))
    if variant == "QP (thesis)":
        return thesis
    if variant == "QP (recommended)":
        return thesis + [w_t]
    # The distance of the joint from its singular angles, |Γ − kπ| ≥ θ: the set sin²Γ ≥ sin²θ,
    # without sin²'s vanishing gradient at Γ = π/2 (docs/study.md, "The hump").
    joints = [
        {"name": f"{name}{suffix}", "function": {"type": "singular_distance", "index": joint},
         "condition": exponential(margin_of(variant))}
        for suffix, elbow, wrist, _ in arms(robot, tracked) for name, joint in (("elbow", elbow), ("wrist", wrist))
    ]
    hands = [w_t_of(suffix, bodies, exponential(W_T_MIN)) for suffix, _, _, bodies in arms(robot, tracked)]
    # w_T guards the singularities no joint angle names (the UR arms' shoulder singularity),
    # which the joint margins leave open. Sampled: the margin held at every control instant.
    sampled = [dict(h, condition=dict(h["condition"], type="sampled_exponential")) for h in joints + hands]
    if model_error:
        sampled = [dict(h, condition=dict(h["condition"], model_error=model_error)) for h in sampled]
    return sampled


def margin_of(variant: str) -> float | None:
    """θ of a margin-tuned variant [rad], None for the others."""
    m = re.match(r"margin ([0-9.]+)", variant)
    return float(m.group(1)) if m else None


def monitors(robot: Robot, tracked: list[str]) -> list[dict]:
    """The [[monitor]] tables every run carries: sin² of the elbow and the wrist, and w_T (and
    arm A's, on the two-arm spacecraft; `tracked`: the tracker's two bodies)."""
    return [
        table
        for suffix, elbow, wrist, bodies in arms(robot, tracked)
        for table in (
            {"name": f"elbow{suffix}", "function": {"type": "wrist", "index": elbow}},
            {"name": f"wrist{suffix}", "function": {"type": "wrist", "index": wrist}},
            w_t_of(suffix, bodies),
        )
    ]


def variant_dict(base: dict, robot: Robot, variant: str, model_error: float = 0.0) -> dict:
    """The scenario of `variant`, as a dict, from the robot's bundled scenario: its tracker with
    the variant's allocation (the thesis's parameters: Table 5.14's SDA, Table 5.15's p_δ); a
    margin-tuned QP's sampled barriers robust to `model_error`."""
    d = {k: v for k, v in base.items() if k not in ("disturbance", "plant", "monitor")}
    control = dict(base["control"])
    tracker = {k: v for k, v in control["tracker"].items() if k != "allocation"}
    tracked = [tracker["base"], tracker["end_effector"]]
    tracker["base_gains"] = dict(tracker.get("base_gains", {"k": 1.0, "p": 1.0}))
    if variant == "pinv":
        tracker["allocation"] = {"method": "pseudoinverse"}
    elif variant == "SDA":
        tracker["allocation"] = {"method": "sda", "alpha0": 1e-3, "k_sigma": 10.0}
    else:
        tracker["allocation"] = {"method": "qp", "p_delta": 1e-5,
                                 "barriers": barrier_rows(robot, variant, tracked, model_error)}
        if variant.endswith("light base"):
            tracker["base_gains"]["weight"] = LIGHT_BASE
    control["tracker"] = tracker
    d["control"] = control
    d["duration"] = DURATION
    d["monitor"] = monitors(robot, tracked)
    d["log"] = {"rate": 100}
    return d


def condition_overrides(robot: Robot, model: pydq.Model, condition: str, rng) -> dict:
    """The overrides of a condition: the plant's bodies' mass and inertia scaled by factors
    drawn on [0.9, 1.1] each, or the thesis's disturbance (5.14) on the base."""
    if condition == "inertia ±10 %":
        return {"plant.perturbation": [
            {"name": name, "body": name, "mass_scale": float(rng.uniform(0.9, 1.1)),
             "inertia_scale": float(rng.uniform(0.9, 1.1))}
            for name in model.body_names
        ]}
    if condition == "disturbance (5.14)":
        return {"disturbance": [{"type": "sinusoid", "body": robot.pushed, "axis": [1, 0, 0],
                                 "amplitude": 0.25, "omega": 10.0, "phase": 0.0}]}
    return {}


@dataclass
class Plan:
    """The runs of the study, in order, and what each one is."""

    scenarios: list
    labels: list  # dicts: robot, condition, task, variant, and the task's parameters


def admissible(task, scenario) -> bool:
    """Whether every barrier of the study holds with room at the task's start: a barrier keeps
    h ≥ h_min only from a state where it already holds. Every guarded elbow and wrist (arm A's
    too, on the two-arm spacecraft) at least 0.25 rad from its singular angles (the largest
    margin is 0.2 rad), every w_T at least 1.5 h_min: the monitors' values at t = 0 of a run of
    1 ns."""
    summary = pydq.simulate(task.apply(scenario), duration=1e-9).summary
    h = dict(summary["monitor_min"])
    joints = min(v for k, v in h.items() if k.startswith(("elbow", "wrist"))) >= math.sin(0.25) ** 2
    return joints and min(v for k, v in h.items() if k.startswith("w_T")) >= 1.5 * W_T_MIN


# The families of tasks. "tracking": circles and point-to-point moves that start at the hand
# (zero initial error). "acquisition": circles whose centre is moved 10–30 cm from where the hand
# would start on them, so that the hand first converges onto the circle, as on the thesis's
# Table 5.12 circle (0.3 m off at t = 0): the transient is what drives arms near singularities.
FAMILIES = ("tracking", "acquisition")
ACQUISITION_OFFSET = (0.1, 0.3)  # [m]


def acquisition(task, seed: int, k: int):
    """`task`, a circle, with its centre moved by a random offset (direction uniform on the
    sphere, length uniform on ACQUISITION_OFFSET); the offset joins its parameters."""
    rng = np.random.default_rng([seed, k, 11])
    d = rng.normal(size=3)
    d *= rng.uniform(*ACQUISITION_OFFSET) / np.linalg.norm(d)
    reference = dict(task.overrides["control.end_effector_reference"])
    reference["center"] = [float(c) for c in np.asarray(reference["center"]) + d]
    overrides = {**task.overrides, "control.end_effector_reference": reference}
    parameters = {**task.parameters, **{f"offset_{a}": float(x) for a, x in zip("xyz", d)}}
    return pydq.tasks.Task(task.kind, overrides, parameters, task.path)


def draw(scenario, count: int, seed: int) -> list:
    """`count` admissible tasks: a quarter circles and a quarter point-to-point moves that start
    at the hand, half acquisition circles; of each kind the first ones that pass
    [`admissible`], so the same seed gives the same tasks. Returns (family, task) pairs."""
    def circles(n):
        return pydq.tasks.circles(scenario, n, seed, radius=(0.05, 0.3), rate=(0.1, 0.5),
                                  min_sigma_path=1e-3)

    def moves(n):
        return pydq.tasks.point_to_point(scenario, n, seed, distance=(0.1, 0.4), duration=(2.0, 6.0),
                                         min_sigma_path=1e-3)

    def acquisitions(n):
        return [acquisition(t, seed, k) for k, t in
                enumerate(pydq.tasks.circles(scenario, n, seed + 50, radius=(0.05, 0.3), rate=(0.1, 0.5),
                                             min_sigma_path=1e-3))]

    quarter = count // 4
    groups = (("tracking", circles, quarter), ("tracking", moves, quarter),
              ("acquisition", acquisitions, count - 2 * quarter))
    out = []
    for family, sample, wanted in groups:
        n = wanted
        while wanted:
            kept = [t for t in sample(n) if admissible(t, scenario)]
            if len(kept) >= wanted:
                out += [(family, t) for t in kept[:wanted]]
                break
            n = 2 * n + 4
    return out


def plan(tasks_per_cell: int, seed: int, robots=None) -> Plan:
    """`tasks_per_cell` tasks for each robot (of `robots`, default all) and condition (half
    circles, half point-to-point moves), each run with every variant of the robot. A robot's
    tasks do not depend on which others are planned."""
    scenarios, labels = [], []
    for r, (robot_name, robot) in enumerate(ROBOTS.items()):
        if robots and robot_name not in robots:
            continue
        path = SCENARIOS / robot.scenario
        bundled = pydq.Scenario.load(path)
        base = bundled.to_dict()
        model = bundled.controller_model
        built = {(v, e): pydq.Scenario.from_dict(variant_dict(base, robot, v, e), base_dir=str(SCENARIOS))
                 for v in variants(robot) for e in (0.0, MODEL_ERROR)}
        for c, condition in enumerate(CONDITIONS):
            cell_seed = seed * 100 + 10 * r + c
            drawn = draw(built["pinv", 0.0], tasks_per_cell, cell_seed)
            # The controller's model is the plant's but under the inertial error, whose bound
            # the margin-tuned QPs are told.
            error = MODEL_ERROR if condition == "inertia ±10 %" else 0.0
            for k, (family, task) in enumerate(drawn):
                rng = np.random.default_rng([cell_seed, k, 7])
                extra = condition_overrides(robot, model, condition, rng)
                for variant in variants(robot):
                    scenarios.append(task.apply(built[variant, error]).with_overrides(extra))
                    labels.append({"robot": robot_name, "condition": condition,
                                   "task": f"{robot_name}/{c}/{k}", "family": family, "variant": variant,
                                   **{f"task.{p}": v for p, v in task.parameters.items()}})
    return Plan(scenarios, labels)


def executor_of(dask: str | None):
    """A Dask executor (`local`: a LocalCluster on this machine's cores; else a scheduler's
    address), or None: pydq.campaign's local process pool."""
    if dask is None:
        return None, None
    from distributed import Client, LocalCluster

    if dask == "local":
        cluster = LocalCluster(n_workers=os.cpu_count(), threads_per_worker=1, processes=True)
        client = Client(cluster)
        return client.get_executor(), (client, cluster)
    client = Client(dask)
    return client.get_executor(), (client,)


def derived(rows):
    """The study's figures from the campaign's columns."""
    rows["completed"] = rows["outcome"] == "completed"
    rows["tracked"] = rows["completed"] & (rows["position_error_final"] < TRACKED)
    for joint in ("elbow", "wrist"):
        s = np.sqrt(np.clip(rows[f"monitor_min.{joint}"].astype(float), 0.0, 1.0))
        rows[f"{joint}_approach_deg"] = np.degrees(np.arcsin(s))
    torques = [c for c in rows.columns if c.startswith("actuation_max.")]
    rows["peak_actuation"] = rows[torques].max(axis=1)
    rows["margin"] = rows["variant"].map(margin_of)
    return rows


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of k successes in n trials (95 % with z = 1.96)."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def rate(series) -> str:
    """`87 % [81, 91]`: the share of true values with its 95 % Wilson interval."""
    k, n = int(series.sum()), int(series.count())
    lo, hi = wilson(k, n)
    return f"{100 * k / n:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]" if n else "—"


def number(x: float, digits: int = 3) -> str:
    return "—" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def cells(rows):
    """The rows of each robot and variant, in the tables' order: (robot, variant, rows);
    combinations without rows left out."""
    for robot in ROBOTS:
        for variant in VARIANTS:
            g = rows[(rows["robot"] == robot) & (rows["variant"] == variant)]
            if not g.empty:
                yield robot, variant, g


def success_table(rows) -> str:
    """Per robot and variant: completed and tracked rates, minima and costs (medians)."""
    out = ["| robot | allocator | runs | completed | tracked (< 5 mm) | median min σ(E) | median min w | "
           "median min w_T | median closest wrist / elbow [deg] | median final error [mm] | "
           "median max error [mm] | p95 peak actuation | QP fallbacks |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for robot, variant, g in cells(rows):
        done = g[g["completed"]]
        out.append(
            f"| {robot} | {variant} | {len(g)} | {rate(g['completed'])} | {rate(g['tracked'])} | "
            f"{number(done['task_sigma_min'].median())} | {number(done['manipulability_min'].median())} | "
            f"{number(done['monitor_min.w_T'].median())} | "
            f"{number(done['wrist_approach_deg'].median(), 2)} / {number(done['elbow_approach_deg'].median(), 2)} | "
            f"{number(1e3 * done['position_error_final'].median())} | "
            f"{number(1e3 * done['position_error_max'].median())} | "
            f"{number(done['peak_actuation'].quantile(0.95))} | {int(g['qp_fallbacks'].sum())} |")
    return "\n".join(out)


def condition_table(rows) -> str:
    """Tracked rate per robot, variant and condition."""
    out = ["| robot | allocator | " + " | ".join(CONDITIONS) + " |",
           "|---|---|" + "---|" * len(CONDITIONS)]
    for robot, variant, g in cells(rows):
        by_condition = [rate(g[g["condition"] == c]["tracked"]) for c in CONDITIONS]
        out.append(f"| {robot} | {variant} | " + " | ".join(by_condition) + " |")
    return "\n".join(out)


def acquisition_table(rows) -> str:
    """The acquisition tasks: tracked rate, closest approaches, error."""
    out = ["| robot | allocator | completed | tracked (< 5 mm) | closest wrist approach [deg]: median / "
           "10th pct | min w_T: median / 10th pct | median final error [mm] |", "|---|---|---|---|---|---|---|"]
    for robot, variant, g in cells(rows[rows["family"] == "acquisition"]):
        a, w = g["wrist_approach_deg"], g["monitor_min.w_T"]
        out.append(f"| {robot} | {variant} | {rate(g['completed'])} | {rate(g['tracked'])} | "
                   f"{number(a.median(), 2)} / {number(a.quantile(0.1), 2)} | "
                   f"{number(w.median())} / {number(w.quantile(0.1))} | "
                   f"{number(1e3 * g[g['completed']]['position_error_final'].median())} |")
    return "\n".join(out)


def failures_table(rows) -> str:
    """Why the runs that did not complete failed, grouped by the message's kind."""
    failed = rows[~rows["completed"]].copy()
    if failed.empty:
        return "Every run completed."
    failed["why"] = failed["outcome"].str.replace(r"t = [0-9.]+ s: ", "", regex=True).str.slice(0, 90)
    counts = failed.groupby(["robot", "variant", "why"]).size().reset_index(name="runs")
    out = ["| robot | allocator | why (first 90 characters) | runs |", "|---|---|---|---|"]
    for _, r in counts.sort_values(["robot", "runs"], ascending=[True, False]).iterrows():
        out.append(f"| {r['robot']} | {r['variant']} | {r['why']} | {r['runs']} |")
    return "\n".join(out)


def sampled_margin(rows) -> tuple[str, int]:
    """The sampled-data margin over every control instant (barrier_min is taken at every control
    step) of every run of a margin-tuned QP: the smallest (h − h_min)/h_min of its barriers
    and how many runs went below h_min, for the completed runs whose controller has the plant's
    model (nominal, disturbance: what `sampled_exponential` guarantees), the completed runs under the
    inertial error (whose barriers are told its bound, `model_error`), and the runs that failed.
    Returns the text and the count of the first."""
    g = rows[rows["margin"].notna()].copy()
    h_min = g["margin"].astype(float)
    joints = [c for c in g.columns if re.fullmatch(r"barrier_min\.(elbow|wrist)(_a)?", c)]
    hands = [c for c in g.columns if re.fullmatch(r"barrier_min\.w_T(_a)?", c)]
    # A barrier a robot does not have (arm A's, off the two-arm spacecraft) is NaN: ignored.
    g["gap"] = np.fmin.reduce([(g[c] - h_min) / h_min for c in joints] + [(g[c] - W_T_MIN) / W_T_MIN for c in hands])
    exact = g["condition"] != "inertia ±10 %"
    groups = (
        ("completed, the controller's model the plant's (nominal, disturbance)", g["completed"] & exact),
        (f"completed, ±10 % inertial error (`model_error = {MODEL_ERROR}`)", g["completed"] & ~exact),
        ("failed", ~g["completed"]),
    )
    out = ["| runs of the margin-tuned QPs (`sampled_exponential` on every barrier) | runs | "
           "smallest (h − h_min)/h_min | runs below h_min |", "|---|---|---|---|"]
    counts = []
    for label, mask in groups:
        gaps = g.loc[mask, "gap"]
        counts.append(int((gaps < 0).sum()))
        out.append(f"| {label} | {int(mask.sum())} | {number(gaps.min())} | {counts[-1]} |")
    return "\n".join(out), counts[0]


def figures(rows, out: Path) -> list[str]:
    """The distributions of the minimum manipulability, and the Pareto front of singularity
    margin (the closest approach of the elbow or the wrist to its singular angle) against
    tracking error on the acquisition tasks; returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    written = []
    fig, axes = plt.subplots(1, len(ROBOTS), figsize=(15, 4.2))
    for ax, robot in zip(axes, ROBOTS):
        for variant in VARIANTS:
            # Failed runs too: their minimum is the one reached before the failure.
            w = np.sort(rows[(rows["robot"] == robot) & (rows["variant"] == variant)]
                        ["manipulability_min"].dropna().to_numpy())
            if w.size:
                style = "--" if "light base" in variant else "-"
                ax.step(w, np.arange(1, w.size + 1) / w.size, style, where="post", label=variant, lw=1.2)
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_title(robot)
        ax.set_xlabel("minimum manipulability w (5.4) of a run")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("fraction of runs ≤ w")
    axes[-1].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    path = out / "study_manipulability.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path.name)

    fig, axes = plt.subplots(1, len(ROBOTS), figsize=(15, 4.2))
    rows = rows.assign(joint_approach_deg=np.minimum(rows["elbow_approach_deg"], rows["wrist_approach_deg"]))
    for ax, robot in zip(axes, ROBOTS):
        g = rows[(rows["robot"] == robot) & rows["completed"] & (rows["family"] == "acquisition")]
        for light, marker in ((False, "o-"), (True, "s--")):
            pts = []
            for theta in MARGINS:
                v = f"margin {theta}" + (", light base" if light else "")
                m = g[g["variant"] == v]
                if not m.empty:
                    pts.append((1e3 * m["position_error_final"].median(), m["joint_approach_deg"].quantile(0.1), theta))
            if pts:
                x, y, t = zip(*pts)
                ax.plot(x, y, marker, label="margin θ, light base" if light else "margin θ (β = 1)")
                for xi, yi, ti in pts:
                    ax.annotate(f"θ={ti}", (xi, yi), fontsize=7, xytext=(3, 3), textcoords="offset points")
        for v, m in (("pinv", "kx"), ("SDA", "k+"), ("QP (thesis)", "r^"), ("QP (recommended)", "bv")):
            s = g[g["variant"] == v]
            if not s.empty:
                ax.plot(1e3 * s["position_error_final"].median(), s["joint_approach_deg"].quantile(0.1), m, label=v)
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_title(robot)
        ax.set_xlabel("median final hand error [mm]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("closest elbow or wrist approach,\n10th percentile [deg]")
    fig.suptitle("Acquisition tasks, completed runs", fontsize=10)
    axes[-1].legend(fontsize=7)
    fig.tight_layout()
    path = out / "study_pareto.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path.name)
    return written


def allocators(rows) -> str:
    """How many allocators ran: `10 allocators`, and where a robot ran fewer, how many there."""
    per_robot = rows.groupby("robot")["variant"].nunique()
    most = per_robot.max()
    fewer = ", ".join(f"{n} on {robot}" for robot, n in per_robot.items() if n < most)
    return f"{most} allocators" + (f" ({fewer})" if fewer else "")


def replace_block(text: str, name: str, body: str) -> str:
    """`text` with the block between `<!-- study:name -->` and `<!-- /study:name -->` replaced."""
    pattern = re.compile(rf"(<!-- study:{name} -->\n).*?(<!-- /study:{name} -->)", re.S)
    if not pattern.search(text):
        raise SystemExit(f"docs/study.md has no block `study:{name}`")
    return pattern.sub(lambda m: m.group(1) + body + "\n" + m.group(2), text)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="6 tasks per robot and condition (54 in all)")
    p.add_argument("--tasks", type=int, default=112, help="tasks per robot and condition (default 112: 1008 tasks)")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--robots", help=f"comma-separated, of {', '.join(ROBOTS)} (default all)")
    p.add_argument("--dask", help="run on Dask: a scheduler's address, or `local` for a LocalCluster")
    p.add_argument("--out", type=Path, help="write study.md, the figures and rows.parquet here (default: docs/, runs/study/)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--report", type=Path, metavar="ROWS",
                   help="no runs: rewrite the report from the rows.parquet of an earlier run")
    a = p.parse_args(argv)
    per_cell = 6 if a.quick else a.tasks
    import pandas as pd

    out_docs = a.out or ROOT / "docs"
    out_figures = a.out or ROOT / "docs" / "figures"
    out_rows = a.out or ROOT / "runs" / "study"
    for d in (out_docs, out_figures, out_rows):
        d.mkdir(parents=True, exist_ok=True)
    if a.report:
        rows = pd.read_parquet(a.report)
    else:
        started = time.time()
        robots = a.robots.split(",") if a.robots else None
        if robots and not set(robots) <= set(ROBOTS):
            raise SystemExit(f"--robots: unknown {sorted(set(robots) - set(ROBOTS))}; the robots are {', '.join(ROBOTS)}")
        study = plan(per_cell, a.seed, robots)
        planned = time.time() - started
        executor, keep = executor_of(a.dask)
        try:
            rows = pydq.campaign(study.scenarios, executor=executor, progress=not a.no_progress)
        finally:
            for k in keep or ():
                k.close()
        wall = time.time() - started
        rows = pd.concat([pd.DataFrame(study.labels), rows.drop(columns=["scenario"])], axis=1)
        rows = derived(rows)
        setup = (f"{rows['task'].nunique()} tasks ({per_cell} per robot and condition: a quarter circles "
                 f"and a quarter point-to-point moves from the hand, half acquisition circles; seed "
                 f"{a.seed}) × {allocators(rows)} = {len(rows)} "
                 f"runs of {DURATION:g} s; {int(rows['completed'].sum())} completed. Wall time "
                 f"{wall / 60:.1f} min ({planned:.0f} s drawing the tasks) on {os.cpu_count()} cores "
                 f"({platform.machine()}, {'Dask ' + a.dask if a.dask else 'a local process pool'}), "
                 f"{time.strftime('%Y-%m-%d')}.")
        (out_rows / "setup.txt").write_text(setup)
        rows.to_parquet(out_rows / "rows.parquet")
    written = figures(rows, out_figures)
    margin_text, below = sampled_margin(rows)
    if a.report:
        setup = (a.report.parent / "setup.txt").read_text()
    doc = (ROOT / "docs" / "study.md").read_text()
    for name, body in (("setup", setup), ("success", success_table(rows)), ("conditions", condition_table(rows)),
                       ("acquisition", acquisition_table(rows)), ("failures", failures_table(rows)),
                       ("sampled", margin_text)):
        doc = replace_block(doc, name, body)
    (out_docs / "study.md").write_text(doc)
    print(setup)
    print(margin_text)
    print("wrote", out_docs / "study.md", *(out_figures / w for w in written), out_rows / "rows.parquet")
    return 1 if below else 0


if __name__ == "__main__":
    sys.exit(main())
