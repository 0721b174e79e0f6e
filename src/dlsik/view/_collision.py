"""What the viewer draws of collision: the robot's collision shapes, the scene's obstacles, and
per sample the closest-point segments of the checked pairs (coloured when their constraint holds).

Shapes are read from ``robot.collision`` (its :class:`dlsik.model.collision.CollisionModel`:
each shape with the body it moves with); each is drawn as a canonical three.js geometry placed
by ``frames[k][frame] @ offset``, ``frames`` being the page's per-sample frames (the base pose,
then ``robot.frames(q)``), so the page moves them with the arm without computing anything.
Canonical geometries: a capsule of radius r and length L lies along y from -L/2 to L/2 (a
cylinder and two balls), a box is centred with its sides along the axes, a sphere is centred.

Segments: per shown sample, the closest points of each pair whose damper constraint was held
(``Recording.collision_active``) and of the closest pair, from :func:`dlsik.geometry.distance`
on the placed shapes (the kernels' own closest points): ``[ax, ay, az, bx, by, bz, active]``
[m]. A pair with an obstacle that the page was not given is left out (and named in
``missing``). A recording made on a scene carries its obstacles as they stood at each sample
(``Recording.obstacle_rows``): the run then draws those, moving, and places its pairs on them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.errors import InputError
from dlsik.geometry import Box, Capsule, Plane, Scene, Sphere, distance
from dlsik.geometry.shapes import Shape, shape_from_row
from dlsik.model import Robot

__all__ = ["collision_segments", "obstacle_part", "robot_shapes", "shape_offsets"]

def _column_major(T: FloatArray) -> list[float]:
    return np.round(np.asarray(T, dtype=np.float64).T.reshape(16), 7).tolist()


def _canonical(shape: Shape) -> tuple[FloatArray, dict[str, Any]]:
    """The pose (4, 4) of a shape's canonical geometry and its sizes [m]."""
    T = np.eye(4)
    if isinstance(shape, Sphere):
        T[:3, 3] = shape.center
        return T, {"shape": "sphere", "radius": float(shape.radius)}
    if isinstance(shape, Capsule):
        d = shape.b - shape.a
        length = float(np.linalg.norm(d))
        T[:3, 3] = 0.5 * (shape.a + shape.b)
        if length > 1e-12:  # rotate y onto the segment's direction
            y = d / length
            x = np.cross(y, [0.0, 0.0, 1.0]) if abs(y[2]) < 0.9 else np.cross(y, [1.0, 0.0, 0.0])
            x /= np.linalg.norm(x)
            T[:3, 0], T[:3, 1], T[:3, 2] = x, y, np.cross(x, y)
        return T, {"shape": "capsule", "radius": float(shape.radius), "length": length}
    if isinstance(shape, Box):
        return np.array(shape.pose), {"shape": "box", "size": shape.size.tolist()}
    raise InputError(f"shape: a robot's collision shape is a sphere, capsule or box, got {type(shape).__name__}")


def shape_offsets(robot: Robot) -> list[tuple[int, int, Shape, FloatArray]]:
    """Per collision shape: (link index, page frame index, the shape in its body's frame, the
    transform from the page frame to that body frame).

    Body k >= 1 moves with joint k - 1's child frame ``robot.frames(q)[k - 1]`` (page frame k);
    the model keeps its shapes in the kernels' body frame, ``robot.frames`` applies the chain's
    fixed frame corrections, so the offset undoes that correction. Body 0 is the base: its
    shapes are in base coordinates and page frame 0 is the base pose.
    """
    model = robot.collision
    out = []
    fix = robot._frame_fix  # the chain's fixed child-frame corrections (robot.frames' last step)
    for s in range(model.shapes.kinds.shape[0]):
        body = int(model.shapes.body[s])
        shape = shape_from_row(int(model.shapes.kinds[s]), model.shapes.local[s])
        offset = np.linalg.inv(robot.base) if body == 0 else np.linalg.inv(fix[body - 1])
        out.append((int(model.shape_link[s]), body, shape, offset))
    return out


def robot_shapes(robot: Robot) -> list[dict[str, Any]]:
    """The robot's collision shapes as page data: link name, page frame, offset (column-major) and sizes."""
    model = robot.collision
    drawn = []
    for link, frame, shape, offset in shape_offsets(robot):
        T, sizes = _canonical(shape)
        drawn.append({"link": model.links[link].link, "frame": frame, "offset": _column_major(offset @ T), **sizes})
    return drawn


def obstacle_part(scene: Scene | None) -> list[dict[str, Any]]:
    """The scene's obstacles as page data, placed as they are now (base frame)."""
    if scene is None:
        return []
    drawn = []
    for name in scene.names:
        shape = scene.shape(name)
        if isinstance(shape, Plane):
            T = np.eye(4)
            T[:3, 3] = shape.point
            z = shape.normal
            x = np.cross(z, [0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.cross(z, [1.0, 0.0, 0.0])
            x /= np.linalg.norm(x)
            T[:3, 0], T[:3, 1], T[:3, 2] = x, np.cross(z, x), z  # the plane is z = 0 of this frame
            drawn.append({"name": name, "shape": "plane", "offset": _column_major(T)})
            continue
        T, sizes = _canonical(shape)
        drawn.append({"name": name, "offset": _column_major(T), **sizes})
    return drawn


def check_obstacles(obstacles: Any) -> Scene | None:
    """``obstacles``: None, a :class:`dlsik.Scene`, or the path of an obstacle file."""
    if obstacles is None or isinstance(obstacles, Scene):
        return obstacles
    from pathlib import Path

    if isinstance(obstacles, (str, Path)):
        from dlsik.geometry import load_scene

        return load_scene(obstacles)
    raise InputError(f"obstacles: expected a dlsik.Scene, an obstacle file's path or None, got {type(obstacles).__name__}")


class _Placer:
    """The placed shapes of each link at one configuration, and pair closest points."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.parts = shape_offsets(robot)
        self.names = [lc.link for lc in robot.collision.links]

    def place(self, q: FloatArray) -> dict[str, list[Shape]]:
        frames = self.robot.frames(q)
        placed: dict[str, list[Shape]] = {}
        for link, body, shape, offset in self.parts:
            T = self.robot.base if body == 0 else frames[body - 1]
            placed.setdefault(self.names[link], []).append(shape.placed(T @ offset))
        return placed

    def closest(self, placed: dict[str, list[Shape]], a: str, b: str,
                scene: Scene | None) -> tuple[float, FloatArray, FloatArray] | None:
        sa = placed.get(a)
        if scene is not None and b in scene:
            sb = [scene.shape(b)]
        else:
            sb = placed.get(b)
        if not sa or not sb:
            return None
        best = None
        for x in sa:
            for y in sb:
                r = distance(x, y)
                if best is None or r.distance < best[0]:
                    best = (float(r.distance), r.point_a, r.point_b)
        return best


def _pair_distances(robot: Robot, q: FloatArray, pairs: tuple[tuple[str, str], ...],
                    scenes: list[Scene | None]) -> tuple[FloatArray, IntArray]:
    """The distances (K, P') of the pairs that can be placed, and their indices P' in ``pairs``:
    one batched ``robot.distances`` for one scene, a call per sample for scenes that change."""
    K = q.shape[0]
    if len(scenes) == 1:
        d = robot.distances(q, scenes[0])
        D, names = d.distance.reshape(K, -1), d.pairs
    else:
        rows = [robot.distances(q[k], scenes[k]) for k in range(K)]
        D, names = np.stack([r.distance.reshape(-1) for r in rows]), rows[0].pairs
    column = {p: i for i, p in enumerate(names)}
    cols = np.array([column.get(tuple(p), -1) for p in pairs], dtype=np.int64)
    placed = np.flatnonzero(cols >= 0)
    return (D[:, cols[placed]] if placed.size else np.zeros((K, 0))), placed


def collision_segments(robot: Robot, q: FloatArray, pairs: tuple[tuple[str, str], ...], active: Any,
                       scene: Scene | Sequence[Scene] | None) -> dict[str, Any]:
    """Per sample k of q (K, n): the segments of the held pairs (``active`` (K, G) bool or None)
    and of the closest pair of ``pairs`` that can be placed, with that closest distance [m]
    (None when none can be). ``scene``: the obstacles, one Scene for every sample or a sequence
    of K (as they stood at each sample). The closest pair is found with ``robot.distances``;
    only the drawn pairs' closest points are computed."""
    placer = _Placer(robot)
    K = q.shape[0]
    scenes: list[Scene | None] = list(scene) if isinstance(scene, Sequence) else [scene]
    if len(scenes) not in (1, K):
        raise InputError(f"scene: expected one Scene or {K} (one per sample), got {len(scenes)}")
    names = {b for s in scenes if s is not None for b in s.names}
    missing = sorted({b for a, b in pairs if b not in placer.names and b not in names})
    D, placed_cols = _pair_distances(robot, q, pairs, scenes)
    segments: list[list[list[float]]] = []
    closest: list[float | None] = []
    for k in range(K):
        at = scenes[k if len(scenes) == K else 0]
        placed = placer.place(q[k])
        held = [] if active is None else np.flatnonzero(active[k]).tolist()
        rows = []
        for g in held:
            got = placer.closest(placed, *pairs[g], at)
            if got is not None:
                rows.append([*np.round(got[1], 5).tolist(), *np.round(got[2], 5).tolist(), 1])
        best = None
        if placed_cols.size:
            j = int(np.argmin(D[k]))
            g = int(placed_cols[j])
            best = float(D[k, j])
            if g not in held:
                got = placer.closest(placed, *pairs[g], at)
                if got is not None:
                    rows.append([*np.round(got[1], 5).tolist(), *np.round(got[2], 5).tolist(), 0])
        segments.append(rows)
        closest.append(None if best is None or not math.isfinite(best) else round(best, 6))
    return {"pairs": [list(p) for p in pairs], "segments": segments, "closest": closest, "missing": missing}
