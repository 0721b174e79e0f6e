"""The kernels' normalised form of a chain: every joint axis turned onto z.

``T_base_tip(q) = F[0] M(q_0) F[1] ... M(q_{n-1}) F[n]`` with ``M`` a z rotation or z
translation (see :mod:`dlsik.model._kernels`). Joint i of the URDF form
``origin_i @ motion(axis_i, q_i + offset_i)`` is rewritten with a fixed rotation R_i whose z
column is axis_i: ``motion(axis, q) = R_i M(q) R_i^T``, and the constant parts are folded into
the neighbouring F's (the joint offset into F[i]).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from dlsik._compile import uncompiled
from dlsik._typing import FloatArray, IntArray
from dlsik.model.joint import Joint
from dlsik.spatial import _nb_exp_so3

# the kernel's own operations, run by the interpreter: loading a robot compiles nothing (a first
# solve_ik in a fresh process pays only its own kernels)
_exp_so3 = uncompiled(_nb_exp_so3)

__all__ = ["normalise"]


def _z_to_axis(axis: FloatArray) -> FloatArray:
    """A rotation (3, 3) whose z column is the unit vector ``axis``."""
    z = np.array([0.0, 0.0, 1.0])
    c = float(axis @ z)
    if c > 1.0 - 1e-15:
        return np.eye(3)
    if c < -1.0 + 1e-15:
        return np.diag([1.0, -1.0, -1.0])
    w = np.cross(z, axis)
    w *= math.atan2(float(np.linalg.norm(w)), c) / float(np.linalg.norm(w))
    R = np.empty((3, 3))
    _exp_so3(w, R)
    return R


def _motion(joint: Joint, value: float) -> FloatArray:
    """Transform (4, 4) of ``joint`` moved by ``value`` about/along its axis."""
    T = np.eye(4)
    if joint.type == "prismatic":
        T[:3, 3] = joint.axis * value
    else:
        _exp_so3(joint.axis * value, T[:3, :3])
    return T


def normalise(joints: Sequence[Joint], base: FloatArray, tool: FloatArray) -> tuple[FloatArray, IntArray, FloatArray]:
    """``(F (n+1, 4, 4), jtype (n,), frame_fix (n, 4, 4))``, read-only.

    ``jtype`` is 1 for prismatic joints, 0 otherwise; ``frame_fix[i] = R_i^T`` turns the
    normalised frame after joint i back into the URDF child frame (for ``Robot.frames``).
    """
    n = len(joints)
    F = np.empty((n + 1, 4, 4))
    fix = np.empty((n, 4, 4))
    prev_back = base
    for i, j in enumerate(joints):
        Ra = np.eye(4)
        Ra[:3, :3] = _z_to_axis(j.axis)
        F[i] = prev_back @ j.origin @ _motion(j, j.offset) @ Ra
        fix[i] = Ra.T
        prev_back = Ra.T
    F[n] = prev_back @ tool
    jtype = np.array([1 if j.type == "prismatic" else 0 for j in joints], dtype=np.int64)
    for a in (F, jtype, fix):
        a.setflags(write=False)
    return F, jtype, fix
