"""Spherical wrists found from the geometry of a chain, whatever the model came from (DH, URDF,
xacro, MJCF): the one detector of dlsik (the experiments use it too).

A wrist is spherical when the axes of the last three joints, all revolute, meet in one point:
the wrist centre p_w. Each axis is a line {o_k + t z_k} (o_k a point on it, z_k its unit
direction, both in the base frame). The point nearest to the three lines in the least-squares
sense solves

    (sum_k P_k) p = sum_k P_k o_k,    P_k = I - z_k z_k^T,

and the lines meet when its distance to each, |P_k (p - o_k)|, is below a tolerance [m].
Whether they meet does not depend on q (axis 5 is fixed in link 4, axis 6 in link 5; the
points where axis 5 meets axes 4 and 6 lie on axis 5, which each joint's rotation keeps), and
p_w is fixed in the tip frame (it lies on the last axis, which the last joint's rotation keeps
fixed): the robot stores it there, ``wrist_offset = R_tip^T (p_w - p_tip)`` (3,) [m].

From a robot at any q, the axes come from the geometric Jacobian: column i's angular part is
z_i, and p + z_i x J_v,i lies on axis i (J_v,i = z_i x (p - o_i)) (:func:`joint_axes`,
:func:`axis_points`). The detector itself needs no kinematics kernel: it reads the chain at the
configuration where every joint's motion is the identity (q_i = -offset_i).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import ModelError
from dlsik.model.joint import Joint

__all__ = ["WRIST_TOL", "axis_points", "joint_axes", "meeting_point", "spherical_wrist_offset"]

# [m] how far from each of the last three axes their common point may lie: far below any
# machining offset (a millimetre), far above the rounding of a URDF's printed numbers
WRIST_TOL = 1e-6
# |z_a x z_b| below which two axes count as parallel (their common point is not defined)
_PARALLEL = 1e-9


def joint_axes(robot: Any, q: FloatArray) -> FloatArray:
    """Unit joint axes z_i (n, 3) in the base frame at q (the Jacobian's angular rows)."""
    return robot.jacobian(q)[3:].T.copy()


def axis_points(robot: Any, q: FloatArray) -> FloatArray:
    """A point (n, 3) [m] on each joint axis at q (base frame): p + z_i x J_v,i."""
    T, J = robot.fk_jacobian(q)
    return T[:3, 3] + np.cross(J[3:].T, J[:3].T)


def meeting_point(z: FloatArray, o: FloatArray) -> tuple[FloatArray, float]:
    """The point (3,) [m] nearest to the lines {o_k + t z_k} (k, 3) in the least-squares sense,
    and its largest distance [m] to one of them (0 when the lines meet there).

    Raises ModelError when the lines are all parallel (no point is nearest)."""
    P = np.eye(3)[None] - z[:, :, None] * z[:, None, :]
    A = P.sum(axis=0)
    if np.linalg.cond(A) > 1e12:
        raise ModelError("the axes are parallel: they have no common point")
    p = np.linalg.solve(A, np.einsum("kij,kj->i", P, o))
    residual = float(np.max(np.linalg.norm(np.einsum("kij,kj->ki", P, p - o), axis=1)))
    return p, residual


def _rest_frames(joints: Sequence[Joint], base: FloatArray, tool: FloatArray) -> tuple[list[FloatArray], FloatArray]:
    """Each joint's frame (4, 4) in the base frame, and the tip's, with every motion the identity."""
    T = np.array(base, dtype=np.float64)
    frames = []
    for j in joints:
        T = T @ j.origin
        frames.append(T)
    return frames, T @ tool


def spherical_wrist_offset(joints: Sequence[Joint], base: FloatArray, tool: FloatArray, *,
                           tol: float = WRIST_TOL) -> FloatArray | None:
    """The wrist centre (3,) [m] in the tip frame when the last three joints are revolute and
    their axes meet in one point within ``tol`` [m]; else None (no spherical wrist).

    Two consecutive axes of the three that are parallel (or the same line) do not make a wrist."""
    if len(joints) < 3 or any(j.type == "prismatic" for j in joints[-3:]):
        return None
    frames, T_tip = _rest_frames(joints, base, tool)
    z = np.stack([F[:3, :3] @ j.axis for F, j in zip(frames[-3:], joints[-3:], strict=True)])
    o = np.stack([F[:3, 3] for F in frames[-3:]])
    if min(np.linalg.norm(np.cross(z[0], z[1])), np.linalg.norm(np.cross(z[1], z[2]))) < _PARALLEL:
        return None
    try:
        p, residual = meeting_point(z, o)
    except ModelError:  # nearly parallel axes: no point is well defined
        return None
    if residual > tol:
        return None
    offset = T_tip[:3, :3].T @ (p - T_tip[:3, 3])
    return np.where(np.abs(offset) < 1e-9, 0.0, offset)  # no rounding noise (1e-11 m) in what is printed
