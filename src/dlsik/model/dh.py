"""Denavit-Hartenberg tables (standard and modified) to joints in URDF form."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.model.joint import Joint
from dlsik.validation import check_array, check_choice

__all__ = ["joints_from_dh", "dh_standard", "dh_modified"]


def _rz_tz(theta: float, d: float) -> FloatArray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, d], [0, 0, 0, 1.0]])


def _tx_rx(a: float, alpha: float) -> FloatArray:
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1, 0, 0, a], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def dh_standard(a: float, alpha: float, d: float, theta: float) -> FloatArray:
    """T = Rz(theta) Tz(d) Tx(a) Rx(alpha) (4, 4)."""
    return _rz_tz(theta, d) @ _tx_rx(a, alpha)


def dh_modified(a: float, alpha: float, d: float, theta: float) -> FloatArray:
    """T = Rx(alpha) Tx(a) Rz(theta) Tz(d) (4, 4) (Craig's convention)."""
    return _tx_rx(a, alpha) @ _rz_tz(theta, d)


def _per_joint(value: ArrayLike | None, name: str, n: int, default: float) -> FloatArray:
    if value is None:
        return np.full(n, default)
    return check_array(value, name, [(n,)], finite=False)


def joints_from_dh(
    rows: Any,
    convention: str = "standard",
    *,
    joint_types: Sequence[str] | None = None,
    lower: ArrayLike | None = None,
    upper: ArrayLike | None = None,
    velocity_limits: ArrayLike | None = None,
    joint_names: Sequence[str] | None = None,
) -> tuple[list[Joint], FloatArray]:
    """Joints (URDF form, axis z) and the tool transform for DH rows ``(a, alpha, d, offset)``.

    Standard: joint i's motion Rz(q)/Tz(q) comes first, then the fixed Tz(d) Tx(a) Rx(alpha),
    which becomes the next joint's origin (the last one the tool). Modified: the fixed
    Rx(alpha) Tx(a) comes first (this joint's origin), then the motion, then Tz(d) (the next
    origin).
    """
    check_choice(convention, "convention", ("standard", "modified"))
    table = check_array(rows, "rows", [(None, 4)])
    n = table.shape[0]
    if n == 0:
        from dlsik.errors import ModelInputError

        raise ModelInputError("rows: a DH table needs at least one row, got none")
    types = list(joint_types) if joint_types is not None else ["revolute"] * n
    if len(types) != n:
        from dlsik.errors import InputError

        raise InputError(f"joint_types: expected {n} entries (one per DH row), got {len(types)}")
    names = list(joint_names) if joint_names is not None else [f"joint{i + 1}" for i in range(n)]
    if len(names) != n:
        from dlsik.errors import InputError

        raise InputError(f"joint_names: expected {n} entries (one per DH row), got {len(names)}")
    lo = _per_joint(lower, "lower", n, -math.inf)
    hi = _per_joint(upper, "upper", n, math.inf)
    vel = _per_joint(velocity_limits, "velocity_limits", n, math.inf)
    joints: list[Joint] = []
    origin = np.eye(4)
    for i, (a, alpha, d, offset) in enumerate(table):
        prismatic = types[i] == "prismatic"
        # the fixed part that does not move with the joint
        d_fixed = 0.0 if prismatic else d
        theta_fixed = offset if prismatic else 0.0
        if convention == "standard":
            joint_origin = origin
            after = _rz_tz(theta_fixed, d_fixed) @ _tx_rx(a, alpha)
        else:
            joint_origin = origin @ _tx_rx(a, alpha)
            after = _rz_tz(theta_fixed, d_fixed)
        joints.append(
            Joint(
                name=names[i], type=types[i],  # type: ignore[arg-type]
                origin=joint_origin, axis=np.array([0.0, 0.0, 1.0]),
                lower=float(lo[i]), upper=float(hi[i]), velocity_limit=float(vel[i]),
                offset=float(d) if prismatic else float(offset),
            )
        )
        origin = after
    return joints, origin
