"""Targets of position IK in the three forms users have: a position, position + quaternion, a pose.

- ``(3,)``: a position [m] in the base frame. The orientation is free: unless ``weights``
  are given, the solve uses position-only weights ``(1, 1, 1, 0, 0, 0)``.
- ``(7,)``: a position [m] and a quaternion, scalar first: ``[px, py, pz, qw, qx, qy, qz]``;
  with ``xyzw=True`` the quaternion is read scalar last, ``[px, py, pz, qx, qy, qz, qw]``
  (the order of ROS ``geometry_msgs/Pose`` and of scipy).
  The quaternion is normalised overflow-safely (any finite, non-zero 4-vector).
- ``(4, 4)``: a homogeneous transform T_base_tip.

Batches stack these: ``(B, 3)``, ``(B, 7)`` or ``(B, 4, 4)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import InputError, RangeError
from dlsik.validation import check_array

__all__ = ["POSITION_ONLY", "POSITION_MAX", "as_poses", "is_pose_shape", "check_position_range"]

POSITION_ONLY = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
POSITION_MAX = 1e100  # [m]


def check_position_range(p: FloatArray, name: str) -> None:
    """Positions (B, 3) [m] within +-POSITION_MAX (beyond, squared errors would overflow)."""
    big = float(np.abs(p).max()) if p.size else 0.0
    if big > POSITION_MAX:
        k = int(np.argmax(np.abs(p).max(axis=1)))
        raise RangeError(f"{name}: expected target positions within +-{POSITION_MAX:g} m (the representable "
                         f"range of the pose error), got {p[k].tolist()} at index {k}")


def is_pose_shape(shape: tuple[int, ...], batch: bool) -> bool:
    """True when ``shape`` is that of a (batch of) 4x4 transform(s)."""
    return shape[-2:] == (4, 4) and len(shape) == (3 if batch else 2)


def _rotations(quat: FloatArray, name: str) -> FloatArray:
    """Rotation matrices (B, 3, 3) of quaternions (B, 4) (w, x, y, z), normalised overflow-safely."""
    big = np.abs(quat).max(axis=1)
    if np.any(big == 0.0):
        k = int(np.argmax(big == 0.0))
        raise InputError(f"{name}: expected a non-zero quaternion, got {quat[k].tolist()} at index {k}")
    q = quat / big[:, None]  # entries in [-1, 1]: the norm below neither over- nor underflows
    q /= np.sqrt((q * q).sum(axis=1))[:, None]
    w, x, y, z = q.T
    R = np.empty((q.shape[0], 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def as_poses(value: Any, name: str, *, batch: bool, xyzw: bool) -> tuple[FloatArray, bool] | None:
    """A (3,)/(7,) target (or a batch of them) as poses (B, 4, 4), and whether it is position-only.

    Returns None when ``value`` has the shape of a pose (or batch of poses): the caller checks
    it as a transform. ``B`` is 1 when not ``batch``.
    """
    shape = np.shape(value)
    if is_pose_shape(shape, batch):
        return None
    shapes = [(None, 3), (None, 7), (None, 4, 4)] if batch else [(3,), (7,), (4, 4)]
    arr = check_array(value, name, shapes)
    check_position_range(arr.reshape(-1, arr.shape[-1])[:, :3] if arr.shape[-2:] != (4, 4)
                         else arr[..., :3, 3].reshape(-1, 3), name)
    rows = arr.reshape(-1, arr.shape[-1])
    T = np.zeros((rows.shape[0], 4, 4))
    T[:, 3, 3] = 1.0
    T[:, :3, 3] = rows[:, :3]
    if rows.shape[1] == 3:
        T[:, :3, :3] = np.eye(3)
        return T, True
    quat = rows[:, 3:]
    if xyzw:
        quat = quat[:, [3, 0, 1, 2]]
    T[:, :3, :3] = _rotations(np.ascontiguousarray(quat), name)
    return T, False
