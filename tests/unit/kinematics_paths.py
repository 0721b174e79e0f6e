"""Where the test URDFs live (example-robot-data, rtb-data; see dlsik.bench.data) and a finite-difference Jacobian."""

from __future__ import annotations

import numpy as np

from dlsik.bench.data import erd_robots, rtb_irb140
from dlsik.spatial import log_so3

__all__ = ["erd_robots", "rtb_irb140", "fd_jacobian"]


def fd_jacobian(robot, q: np.ndarray, offset: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences: linear part from the point's position, angular part from
    log(R(q + h e_i) R(q - h e_i)^T) / (2 h), both in the base frame."""
    n = q.shape[0]
    J = np.empty((6, n))
    for i in range(n):
        dq = np.zeros(n)
        dq[i] = h
        Tp = robot.fk(q + dq)
        Tm = robot.fk(q - dq)
        pp = Tp[:3, 3] + Tp[:3, :3] @ offset
        pm = Tm[:3, 3] + Tm[:3, :3] @ offset
        J[:3, i] = (pp - pm) / (2 * h)
        J[3:, i] = log_so3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
    return J
