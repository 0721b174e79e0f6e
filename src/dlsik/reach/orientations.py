"""Deterministic orientation sets of a reachability map: uniform on SO(3), or about one axis.

A map asks, per voxel, how many of a *fixed* set of orientations the arm can take there. The
set must be a pure function of its size (so that two runs, or two machines, ask the same
question) and well spread (so that the fraction reached estimates the fraction of SO(3)).

``so3_set(N)``: the Super-Fibonacci spiral (Alexa, "Super-Fibonacci Spirals: Fast,
Low-Discrepancy Sampling of SO(3)", CVPR 2022): for i = 0 .. N-1, with s = i + 1/2,
r = sqrt(s / N), R = sqrt(1 - s / N), alpha = 2 pi s / phi, beta = 2 pi s / psi
(phi = sqrt 2, psi the root of psi^4 = psi + 4, 1.5337...), the unit quaternion
``(w, x, y, z) = (r sin alpha, r cos alpha, R sin beta, R cos beta)``. No randomness.

``planar_set(N)``: rotations about the base z axis by theta_k = 2 pi k / N, k = 0 .. N-1,
for planar arms whose task is (x, y, yaw).
"""

from __future__ import annotations

import math

import numpy as np

from dlsik._typing import FloatArray
from dlsik.spatial import matrix_from_quat
from dlsik.validation import check_int

__all__ = ["planar_set", "so3_set"]

_PHI = math.sqrt(2.0)
_PSI = 1.533751168755204288118041


def so3_set(count: int) -> FloatArray:
    """``count`` rotation matrices (count, 3, 3) spread uniformly over SO(3) (Super-Fibonacci)."""
    count = check_int(count, "orientations", low=1)
    s = np.arange(count, dtype=np.float64) + 0.5
    r = np.sqrt(s / count)
    big_r = np.sqrt(1.0 - s / count)
    alpha = 2.0 * math.pi * s / _PHI
    beta = 2.0 * math.pi * s / _PSI
    quats = np.stack([r * np.sin(alpha), r * np.cos(alpha), big_r * np.sin(beta), big_r * np.cos(beta)], axis=1)
    return np.stack([matrix_from_quat(q) for q in quats])


def planar_set(count: int) -> FloatArray:
    """``count`` rotations (count, 3, 3) about the base z axis by 2 pi k / count [rad]."""
    count = check_int(count, "orientations", low=1)
    theta = 2.0 * math.pi * np.arange(count, dtype=np.float64) / count
    c, s = np.cos(theta), np.sin(theta)
    R = np.zeros((count, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    return R
