#!/usr/bin/env python3
"""Draws the robot of an smm MCAP log as Foxglove's 3D panel would: the `/scene` message's
primitives (each body's equivalent-inertia box and link cylinders, `foxglove.SceneUpdate`) in
their frames, placed by composing `/tf`'s transforms up to `world`, at a few instants. No
Foxglove app runs here; this is the check that the logged scene draws every body.

    .venv/bin/python scripts/render_scene.py run.mcap out.png [T ...]

T: the instants [s] to draw (default the first and last logged). Needs matplotlib
(scripts/reproduce-requirements.txt) and the official `mcap` package."""

from __future__ import annotations

import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402


def read(path: str):
    """(the scene, [(t, transforms by child frame)]) of the log."""
    scene, frames = None, []
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=["/scene", "/tf"]):
            value = json.loads(message.data)
            if channel.topic == "/scene":
                scene = value
            else:
                frames.append((message.log_time * 1e-9, {x["child_frame_id"]: x for x in value["transforms"]}))
    if scene is None:
        sys.exit(f"{path}: no /scene message")
    return scene, frames


def rotation(q: dict) -> np.ndarray:
    x, y, z, w = q["x"], q["y"], q["z"], q["w"]
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def in_world(frame: str, transforms: dict) -> tuple[np.ndarray, np.ndarray]:
    """The frame's pose (R, p) in `world`, its transforms composed."""
    rot, pos = np.eye(3), np.zeros(3)
    while frame != "world":
        x = transforms[frame]
        r = rotation(x["rotation"])
        t = np.array([x["translation"][k] for k in "xyz"])
        rot, pos = r @ rot, r @ pos + t
        frame = x["parent_frame_id"]
    return rot, pos


def pose(p: dict) -> tuple[np.ndarray, np.ndarray]:
    return rotation(p["orientation"]), np.array([p["position"][k] for k in "xyz"])


def box_faces(rot, pos, size):
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * (np.asarray(size) / 2)
    pts = corners @ rot.T + pos
    idx = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    return [pts[i] for i in idx]


def draw(ax, scene, transforms):
    points = []
    for entity in scene["entities"]:
        body_rot, body_pos = in_world(entity["frame_id"], transforms)
        for cube in entity["cubes"]:
            r, p = pose(cube["pose"])
            rot, pos = body_rot @ r, body_rot @ p + body_pos
            size = [cube["size"][k] for k in "xyz"]
            c = cube["color"]
            faces = box_faces(rot, pos, size)
            ax.add_collection3d(Poly3DCollection(faces, facecolor=(c["r"], c["g"], c["b"], 0.35), edgecolor=(0, 0, 0, 0.4), linewidth=0.4))
            points.extend(np.vstack(faces))
        for cyl in entity["cylinders"]:
            r, p = pose(cyl["pose"])
            half = r @ np.array([0, 0, cyl["size"]["z"] / 2])
            a, b = body_rot @ (p - half) + body_pos, body_rot @ (p + half) + body_pos
            c = cyl["color"]
            ax.plot(*zip(a, b), color=(c["r"], c["g"], c["b"]), linewidth=3)
            points.extend([a, b])
    return np.array(points)


def main(argv: list[str]) -> None:
    if len(argv) < 3:
        sys.exit(__doc__)
    scene, frames = read(argv[1])
    wanted = [float(t) for t in argv[3:]] or [frames[0][0], frames[-1][0]]
    fig = plt.figure(figsize=(5 * len(wanted), 5))
    for k, t in enumerate(wanted):
        at, transforms = min(frames, key=lambda f: abs(f[0] - t))
        ax = fig.add_subplot(1, len(wanted), k + 1, projection="3d")
        pts = draw(ax, scene, transforms)
        # Equal axes around what is drawn; a huge base (the thesis's wall guide) is clipped to
        # three times the arm's extent around the arm.
        arm = pts[len(scene["entities"][0]["cubes"]) * 6 * 4 :] if len(pts) > 24 else pts
        centre = (arm.max(axis=0) + arm.min(axis=0)) / 2
        half = max(np.ptp(arm, axis=0).max() / 2, 0.05) * 1.2
        for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
            set_lim(c - half, c + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(f"t = {at:.2f} s")
    name = frames and scene["entities"][0]["id"]
    fig.suptitle(f"{argv[1].rsplit('/', 1)[-1]}: /scene in /tf (base `{name}`)")
    fig.tight_layout()
    fig.savefig(argv[2], dpi=90)


if __name__ == "__main__":
    main(sys.argv)
