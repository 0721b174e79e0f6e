"""Small reach maps for the viewer's tests: a planar 2R arm and a coarse UR5 (seconds each)."""

from __future__ import annotations

import math
from pathlib import Path

import dlsik
from dlsik import reach

L1, L2 = 1.0, 0.6  # link lengths [m] of the planar 2R arm
PLANAR_H = 0.1  # voxel edge [m] of its map


def planar_2r() -> dlsik.Robot:
    """A planar 2R arm (DH rows a = L1, L2; alpha = d = 0), joints in [-pi, pi]."""
    return dlsik.Robot.from_dh([[L1, 0.0, 0.0, 0.0], [L2, 0.0, 0.0, 0.0]], lower=[-math.pi] * 2,
                               upper=[math.pi] * 2, name="planar2r")


def planar_map(robot: dlsik.Robot) -> reach.ReachMap:
    """The arm's position map in the plane z = 0: reached exactly in the annulus |L1 - L2| < r < L1 + L2."""
    return reach.compute(robot, resolution=PLANAR_H, task="position", plane=0.0, eps=0.25)


def ur5_map(out: Path) -> Path:
    """A coarse (0.4 m, position only) map of the UR5 stored at ``out`` (a map.zarr); returns ``out``."""
    reach.compute(dlsik.load_robot("ur5"), resolution=0.4, task="position", out=out)
    return out
