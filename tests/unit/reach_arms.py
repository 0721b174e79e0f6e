"""Arms and analytic answers shared by the reach tests."""

from __future__ import annotations

import math

import numpy as np

import dlsik

L1, L2 = 1.0, 0.6  # link lengths [m] of the planar 2R arm


def planar_2r() -> dlsik.Robot:
    """A planar 2R arm (DH rows a = L1, L2; alpha = d = 0), joints in [-pi, pi]."""
    return dlsik.Robot.from_dh([[L1, 0.0, 0.0, 0.0], [L2, 0.0, 0.0, 0.0]], lower=[-math.pi] * 2,
                               upper=[math.pi] * 2, name="planar2r")


def planar_2r_sigma_min(r: np.ndarray) -> np.ndarray:
    """Smallest singular value of the 2R arm's planar Jacobian at tip distance r from the base.

    With c2 = (r^2 - L1^2 - L2^2) / (2 L1 L2): J^T J has trace L1^2 + 2 L2^2 + 2 L1 L2 c2 and
    determinant (L1 L2 s2)^2, so sigma_min^2 = (tr - sqrt(tr^2 - 4 det)) / 2.
    """
    c2 = np.clip((r**2 - L1**2 - L2**2) / (2 * L1 * L2), -1.0, 1.0)
    tr = L1**2 + 2 * L2**2 + 2 * L1 * L2 * c2
    det = (L1 * L2) ** 2 * (1.0 - c2**2)
    return np.sqrt(np.maximum(tr - np.sqrt(np.maximum(tr**2 - 4 * det, 0.0)), 0.0) / 2.0)
