"""``dlsik.Collision``: collision avoidance as a hard constraint of the servo step (docs/collision.md).

Give it to :class:`dlsik.Clik` or :func:`dlsik.track` as ``collision=``. Every pair of the
robot's collision shapes (self-collision pairs, and each link against each obstacle of the
scene) closer than ``influence`` becomes a velocity damper row of the next sample, enforced
above the main task like the joint limits: the main task is scaled along its own direction,
never distorted, and the step reports the rows that were held.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.errors import InputError
from dlsik.validation import check_scalar

__all__ = ["Collision", "pack_collision"]

# the dampers aim this far beyond min_distance: the second order of one sample's motion
# (surface curvature) stays inside it for speeds up to about 3 mm per sample on 5 cm radii
_BUFFER = 1e-4
# a pair closer than min_distance is pushed apart at no more than this [m/s]
_ESCAPE = 0.1


@dataclass(frozen=True)
class Collision:
    """Collision avoidance settings.

    Args:
        scene: a :class:`dlsik.Scene` of obstacles in the base frame, or None (self-collision
            only). The scene may be moved between steps (``scene.move``, ``scene.update``).
        self_collision: check the robot's self-collision pairs (``robot.collision.self_pairs``).
        min_distance: d_s [m] >= 0, the distance no pair may come below.
        influence: d_i [m] > min_distance: pairs closer than this become constraints.
        gain: xi in (0, 1], the share of a pair's excess distance over min_distance that one
            sample may use up (1: a pair may reach min_distance within one sample).
    """

    scene: Any = None
    self_collision: bool = True
    min_distance: float = 0.01
    influence: float = 0.1
    gain: float = 1.0

    def __post_init__(self) -> None:
        from dlsik.geometry import Scene

        if self.scene is not None and not isinstance(self.scene, Scene):
            raise InputError(f"scene: expected a dlsik.Scene or None, got {type(self.scene).__name__}")
        if not isinstance(self.self_collision, bool):
            raise InputError(f"self_collision: expected True or False, got {self.self_collision!r}")
        d_s = check_scalar(self.min_distance, "min_distance", low=0.0)
        d_i = check_scalar(self.influence, "influence", low=0.0, low_open=True)
        if not d_i > d_s:
            raise InputError(f"influence: expected a distance > min_distance = {d_s:g} m, got {d_i:g} m")
        xi = check_scalar(self.gain, "gain", low=0.0, low_open=True)
        if xi > 1.0:
            raise InputError(f"gain: expected a value in (0, 1], got {xi:g}")
        object.__setattr__(self, "min_distance", d_s)
        object.__setattr__(self, "influence", d_i)
        object.__setattr__(self, "gain", xi)


def check_collision(collision: Any) -> Collision | None:
    if collision is None or isinstance(collision, Collision):
        return collision
    raise InputError(f"collision: expected a dlsik.Collision or None, got {type(collision).__name__}")


class PackedCollision:
    """The collision blocks of one servo controller and the names of its pairs."""

    __slots__ = ("ci", "cfg", "st_size", "P", "G", "names", "group", "scene", "scene_version", "scene_at", "M")

    def __init__(self, robot: Any, col: Collision) -> None:
        from dlsik.clik._collide import P_BUFFER, P_ESCAPE, P_INFL, P_MIN, P_XI, st_block_size
        from dlsik.model.collision import _full_table

        model = robot.collision
        scene = col.scene
        table, names = _full_table(model, scene)
        pairs, group = table.pairs, table.group
        n_self = len(model.self_pairs)
        S = int(model.shapes.kinds.shape[0])
        # the base's shapes against obstacles: no joint moves them, so they are left out
        moving = model.shapes.body[pairs[:, 0]] > 0 if pairs.size else np.zeros(0, dtype=bool)
        keep = moving | (pairs[:, 1] < S)
        if not col.self_collision:  # the link-obstacle pairs only
            keep &= group >= n_self
        used = np.unique(group[keep])
        renumber = np.full(len(names), -1, dtype=np.int64)
        renumber[used] = np.arange(used.size)
        pairs, group = pairs[keep], renumber[group[keep]]
        names = [names[g] for g in used]
        M = 0 if scene is None else len(scene)
        P, G = int(pairs.shape[0]), len(names)
        sk = np.zeros(0, dtype=np.int64) if scene is None else scene.arrays()[0]
        self.ci = np.concatenate(([S, M, P, G], model.shapes.kinds, model.shapes.body, sk, pairs.ravel(), group,
                                  np.zeros(P, dtype=np.int64))).astype(np.int64)
        prm = np.zeros(5)
        prm[P_MIN], prm[P_INFL], prm[P_XI], prm[P_BUFFER], prm[P_ESCAPE] = (
            col.min_distance, col.influence, col.gain, _BUFFER, _ESCAPE)
        sr = np.zeros((0, 16)) if scene is None else scene.arrays()[1]
        self.cfg = np.concatenate((prm, model.shapes.local.ravel(), sr.ravel()))
        self.st_size = st_block_size(robot.dof, S, P, G)
        self.P, self.G, self.M = P, G, M
        self.names: tuple[tuple[str, str], ...] = tuple(names)
        self.group = group
        self.scene = scene
        # the scene version last copied into the state (sync_scene), a word the native step reads
        self.scene_version = np.full(1, -1, dtype=np.int64)
        self.scene_at = 5 + 16 * S  # offset of the obstacles' rows in the cfg block


def pack_collision(robot: Any, col: Collision | None) -> PackedCollision | None:
    """The packed collision state of ``col`` for ``robot`` (None: no collision avoidance)."""
    if col is None:
        return None
    if robot.dof < 1:
        raise InputError("collision: the robot has no joints")
    return PackedCollision(robot, col)


def frames_init(st: FloatArray, at: int, n: int) -> None:
    """Row 3 of the body frames (0 0 0 1); the kernel writes rows 0 to 2."""
    f = st[at : at + 16 * (n + 1)].reshape(n + 1, 4, 4)
    f[:, 3, :] = (0.0, 0.0, 0.0, 1.0)


def active_pairs(packed: PackedCollision, flags: FloatArray, row_pair: IntArray) -> tuple[tuple[str, str], ...]:
    """The named pairs whose rows were held."""
    rows = np.flatnonzero(flags)
    return tuple(dict.fromkeys(packed.names[int(packed.group[int(row_pair[k])])] for k in rows))


