"""Where the test URDFs live (example-robot-data, rtb-data; see dlsik.bench.data) and a finite-difference Jacobian."""

from __future__ import annotations

import numpy as np

import dlsik
from dlsik.bench.data import erd_robots, rtb_irb140
from dlsik.spatial import log_so3

__all__ = ["erd_robots", "rtb_irb140", "fd_jacobian", "skewed_robot"]


def skewed_robot() -> dlsik.Robot:
    """Prismatic and continuous joints, axes not along z, a base, a tool and a wrist offset."""
    rng = np.random.default_rng(4)
    joints = []
    for i, kind in enumerate(["revolute", "prismatic", "continuous", "revolute", "prismatic"]):
        origin = np.eye(4)
        origin[:3, :3] = dlsik.spatial.exp_so3(rng.normal(size=3))
        origin[:3, 3] = rng.normal(scale=0.2, size=3)
        joints.append(dlsik.Joint(f"j{i}", kind, origin=origin, axis=rng.normal(size=3), offset=0.1 * i))
    base = np.eye(4)
    base[:3, :3] = dlsik.spatial.rot_x(0.3)
    base[:3, 3] = (0.1, 0.2, 0.3)
    tool = np.eye(4)
    tool[:3, :3] = dlsik.spatial.rot_z(-0.7)
    tool[:3, 3] = (0.0, 0.05, 0.12)
    return dlsik.Robot(joints, base=base, tool=tool, wrist_offset=(0.0, 0.0, -0.1))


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
