"""Collision-free position IK: the check a converged attempt must pass (docs/collision.md).

A converged attempt counts only when every checked pair of the robot's collision model (its
self-collision pairs when ``Collision.self_collision``, and every link against every obstacle of
the scene, the base's own shapes against obstacles left out: no joint moves them) is at least
``min_distance`` apart; otherwise the solver goes on with its next restart.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import InputError

__all__ = ["FreeCheck", "free_check"]


class FreeCheck:
    """``check(q) -> (free, min_distance)`` for one robot and one :class:`dlsik.Collision`."""

    __slots__ = ("robot", "scene", "min_distance", "keep")

    def __init__(self, robot: Any, collision: Any) -> None:
        self.robot = robot
        self.scene = collision.scene
        self.min_distance = collision.min_distance
        names = robot.distances(robot.mid_configuration(), self.scene).pairs
        scene = self.scene
        keep = []
        for i, (a, b) in enumerate(names):
            obstacle = scene is not None and b in scene
            if not obstacle and not collision.self_collision:
                continue
            if obstacle and robot.collision.link(a).body == 0:
                continue
            keep.append(i)
        self.keep = np.array(keep, dtype=np.int64)

    def distances(self, q: FloatArray) -> FloatArray:
        """The checked pairs' distances (P,) at q (n,), or (B, P) at Q (B, n) [m]."""
        d = self.robot.distances(q, self.scene).distance
        return d[..., self.keep]

    def __call__(self, q: FloatArray) -> tuple[bool, float]:
        d = self.distances(q)
        dmin = float(d.min()) if d.size else float("inf")
        return dmin >= self.min_distance, dmin


def free_check(robot: Any, collision: Any) -> FreeCheck | None:
    """The check of ``collision`` (a dlsik.Collision) for ``robot``; None for no collision."""
    if collision is None:
        return None
    from dlsik.clik.collision import Collision

    if not isinstance(collision, Collision):
        raise InputError(f"collision: expected a dlsik.Collision or None, got {type(collision).__name__}")
    return FreeCheck(robot, collision)
