"""Compiled forward kinematics and geometric Jacobians of a serial chain.

The chain is stored in a normalised form that every kernel shares::

    T_base_tip(q) = F[0] M(q_0) F[1] M(q_1) ... F[n-1] M(q_{n-1}) F[n]

where ``F`` (n+1, 4, 4) are fixed transforms and ``M(q_i)`` is a rotation about the local z
axis by q_i (``jtype`` 0, revolute or continuous) or a translation along it (``jtype`` 1,
prismatic). The model layer rotates every joint frame so that its axis is z, which makes
each joint update cost two column rotations instead of a full 3x3 product.

The geometric Jacobian (6, n) is [linear; angular] in the base frame at the point
``p_tip + R_tip offset`` (offset in the tip frame; zero for the tip).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray

__all__ = ["fk_jac", "fk_only", "fk_jac_batch", "fk_batch", "fk_frames", "all_finite"]

PRISMATIC = 1


@nb.njit(cache=True, inline="always")
def _compose_fixed(R: FloatArray, p: FloatArray, F: FloatArray) -> None:
    """(R, p) <- (R, p) * F for a fixed transform F (4, 4)."""
    r00, r01, r02 = R[0, 0], R[0, 1], R[0, 2]
    r10, r11, r12 = R[1, 0], R[1, 1], R[1, 2]
    r20, r21, r22 = R[2, 0], R[2, 1], R[2, 2]
    for c in range(3):
        R[0, c] = r00 * F[0, c] + r01 * F[1, c] + r02 * F[2, c]
        R[1, c] = r10 * F[0, c] + r11 * F[1, c] + r12 * F[2, c]
        R[2, c] = r20 * F[0, c] + r21 * F[1, c] + r22 * F[2, c]
    px = r00 * F[0, 3] + r01 * F[1, 3] + r02 * F[2, 3]
    py = r10 * F[0, 3] + r11 * F[1, 3] + r12 * F[2, 3]
    pz = r20 * F[0, 3] + r21 * F[1, 3] + r22 * F[2, 3]
    p[0] += px
    p[1] += py
    p[2] += pz


@nb.njit(cache=True, inline="always")
def _apply_joint(R: FloatArray, p: FloatArray, jtype: int, qi: float) -> None:
    """(R, p) <- (R, p) * M(qi), M a z rotation (revolute) or z translation (prismatic)."""
    if jtype == PRISMATIC:
        p[0] += R[0, 2] * qi
        p[1] += R[1, 2] * qi
        p[2] += R[2, 2] * qi
    else:
        c = math.cos(qi)
        s = math.sin(qi)
        for r in range(3):
            x = R[r, 0]
            y = R[r, 1]
            R[r, 0] = c * x + s * y
            R[r, 1] = -s * x + c * y


@nb.njit(cache=True)
def all_finite(q: FloatArray) -> bool:
    """True when every entry of q is finite."""
    for v in q.ravel():
        if not math.isfinite(v):
            return False
    return True


@nb.njit(cache=True)
def fk_jac(
    F: FloatArray, jtype: IntArray, q: FloatArray, offset: FloatArray, T: FloatArray, J: FloatArray
) -> bool:
    """Tip pose T (4, 4) and geometric Jacobian J (6, n) at tip + R_tip offset, in place.

    Returns False (and leaves T, J unspecified) when q holds NaN or infinity.
    """
    n = jtype.shape[0]
    for i in range(n):
        if not math.isfinite(q[i]):
            return False
    R = np.empty((3, 3))
    p = np.zeros(3)
    for r in range(3):
        for c in range(3):
            R[r, c] = F[0, r, c]
        p[r] = F[0, r, 3]
    # axes z_i and origins o_i of the joint frames; J is filled once the point is known
    for i in range(n):
        J[3, i] = R[0, 2]
        J[4, i] = R[1, 2]
        J[5, i] = R[2, 2]
        J[0, i] = p[0]
        J[1, i] = p[1]
        J[2, i] = p[2]
        _apply_joint(R, p, jtype[i], q[i])
        _compose_fixed(R, p, F[i + 1])
    for r in range(3):
        for c in range(3):
            T[r, c] = R[r, c]
        T[r, 3] = p[r]
        T[3, r] = 0.0
    T[3, 3] = 1.0
    px = p[0] + R[0, 0] * offset[0] + R[0, 1] * offset[1] + R[0, 2] * offset[2]
    py = p[1] + R[1, 0] * offset[0] + R[1, 1] * offset[1] + R[1, 2] * offset[2]
    pz = p[2] + R[2, 0] * offset[0] + R[2, 1] * offset[1] + R[2, 2] * offset[2]
    for i in range(n):
        zx, zy, zz = J[3, i], J[4, i], J[5, i]
        if jtype[i] == PRISMATIC:
            J[0, i] = zx
            J[1, i] = zy
            J[2, i] = zz
            J[3, i] = 0.0
            J[4, i] = 0.0
            J[5, i] = 0.0
        else:
            dx = px - J[0, i]
            dy = py - J[1, i]
            dz = pz - J[2, i]
            J[0, i] = zy * dz - zz * dy
            J[1, i] = zz * dx - zx * dz
            J[2, i] = zx * dy - zy * dx
    return True


@nb.njit(cache=True)
def fk_only(F: FloatArray, jtype: IntArray, q: FloatArray, T: FloatArray) -> bool:
    """Tip pose T (4, 4), in place; False when q holds NaN or infinity."""
    n = jtype.shape[0]
    for i in range(n):
        if not math.isfinite(q[i]):
            return False
    R = np.empty((3, 3))
    p = np.zeros(3)
    for r in range(3):
        for c in range(3):
            R[r, c] = F[0, r, c]
        p[r] = F[0, r, 3]
    for i in range(n):
        _apply_joint(R, p, jtype[i], q[i])
        _compose_fixed(R, p, F[i + 1])
    for r in range(3):
        for c in range(3):
            T[r, c] = R[r, c]
        T[r, 3] = p[r]
        T[3, r] = 0.0
    T[3, 3] = 1.0
    return True


@nb.njit(cache=True, parallel=True)
def fk_jac_batch(
    F: FloatArray, jtype: IntArray, Q: FloatArray, offset: FloatArray, T: FloatArray, J: FloatArray
) -> None:
    """Batched :func:`fk_jac`: Q (B, n) -> T (B, 4, 4), J (B, 6, n), over all cores."""
    for b in nb.prange(Q.shape[0]):
        fk_jac(F, jtype, Q[b], offset, T[b], J[b])


@nb.njit(cache=True, parallel=True)
def fk_batch(F: FloatArray, jtype: IntArray, Q: FloatArray, T: FloatArray) -> None:
    """Batched :func:`fk_only`: Q (B, n) -> T (B, 4, 4), over all cores."""
    for b in nb.prange(Q.shape[0]):
        fk_only(F, jtype, Q[b], T[b])


@nb.njit(cache=True)
def fk_frames(F: FloatArray, jtype: IntArray, q: FloatArray, out: FloatArray) -> None:
    """Frames (n + 1, 4, 4): after each joint's motion (normalised z axes), then the tip."""
    n = jtype.shape[0]
    R = np.empty((3, 3))
    p = np.zeros(3)
    for r in range(3):
        for c in range(3):
            R[r, c] = F[0, r, c]
        p[r] = F[0, r, 3]
    for i in range(n + 1):
        if i < n:
            _apply_joint(R, p, jtype[i], q[i])
        else:
            _compose_fixed(R, p, F[n])
        for r in range(3):
            for c in range(3):
                out[i, r, c] = R[r, c]
            out[i, r, 3] = p[r]
            out[i, 3, r] = 0.0
        out[i, 3, 3] = 1.0
        if i < n - 1:
            _compose_fixed(R, p, F[i + 1])
