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
from dlsik.model._trig import TRIG_MAX, sincos, sincos_any

__all__ = [
    "fk_jac", "fk_only", "fk_jac_batch", "fk_batch", "fk_frames", "fk_jac_tip",
    "pack_chain", "apply_joint", "compose_fixed",
]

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
        s, c = sincos_any(qi)
        for r in range(3):
            x = R[r, 0]
            y = R[r, 1]
            R[r, 0] = c * x + s * y
            R[r, 1] = -s * x + c * y


@nb.njit(cache=True, inline="always")
def apply_joint(jt: int, qi: float, s: float, c: float, r00: float, r01: float, r02: float, px: float,  # type: ignore[no-untyped-def]
                r10: float, r11: float, r12: float, py: float, r20: float, r21: float, r22: float, pz: float):
    """(R, p) <- (R, p) M(qi) on scalars: a z translation by qi (prismatic) or a z rotation with
    (s, c) = (sin qi, cos qi), two column rotations. Returns (r00, r01, px, r10, r11, py, r20,
    r21, pz): the third column never changes. The one joint step of every chain kernel
    (:func:`_fk_jac_core`, the collision kernels' body frames)."""
    if jt == PRISMATIC:
        return r00, r01, px + r02 * qi, r10, r11, py + r12 * qi, r20, r21, pz + r22 * qi
    return (c * r00 + s * r01, c * r01 - s * r00, px, c * r10 + s * r11, c * r11 - s * r10, py,
            c * r20 + s * r21, c * r21 - s * r20, pz)


@nb.njit(cache=True, inline="always")
def compose_fixed(F: FloatArray, k: int, r00: float, r01: float, r02: float, px: float,  # type: ignore[no-untyped-def]
                  r10: float, r11: float, r12: float, py: float, r20: float, r21: float, r22: float, pz: float):
    """(R, p) <- (R, p) F[k] on scalars (the rows of R and p, returned in the same order)."""
    px += r00 * F[k, 0, 3] + r01 * F[k, 1, 3] + r02 * F[k, 2, 3]
    py += r10 * F[k, 0, 3] + r11 * F[k, 1, 3] + r12 * F[k, 2, 3]
    pz += r20 * F[k, 0, 3] + r21 * F[k, 1, 3] + r22 * F[k, 2, 3]
    return (r00 * F[k, 0, 0] + r01 * F[k, 1, 0] + r02 * F[k, 2, 0],
            r00 * F[k, 0, 1] + r01 * F[k, 1, 1] + r02 * F[k, 2, 1],
            r00 * F[k, 0, 2] + r01 * F[k, 1, 2] + r02 * F[k, 2, 2], px,
            r10 * F[k, 0, 0] + r11 * F[k, 1, 0] + r12 * F[k, 2, 0],
            r10 * F[k, 0, 1] + r11 * F[k, 1, 1] + r12 * F[k, 2, 1],
            r10 * F[k, 0, 2] + r11 * F[k, 1, 2] + r12 * F[k, 2, 2], py,
            r20 * F[k, 0, 0] + r21 * F[k, 1, 0] + r22 * F[k, 2, 0],
            r20 * F[k, 0, 1] + r21 * F[k, 1, 1] + r22 * F[k, 2, 1],
            r20 * F[k, 0, 2] + r21 * F[k, 1, 2] + r22 * F[k, 2, 2], pz)


@nb.njit(cache=True, inline="always")
def _fk_jac_core(
    F: FloatArray, jtype: IntArray, q: FloatArray, offset: FloatArray, T: FloatArray, J: FloatArray,
    jac: bool, pose: bool,
) -> bool:
    """The one FK (+ Jacobian when ``jac``) formula; the pose is kept in scalars (no allocation)
    and written to T when ``pose`` (a Jacobian-only caller may pass J as T)."""
    n = jtype.shape[0]
    widest = 0.0
    for i in range(n):
        x = q[i]
        if not math.isfinite(x):
            return False
        widest = max(widest, abs(x))
        if jac:
            J[2, i] = x  # q, contiguous, for the loop below
    if jac:  # cos, sin of all joints first, parked in J rows 0 and 1, in one branch-free loop
        # that runs several angles per vector instruction
        for i in range(n):
            s, c = sincos(J[2, i])
            J[0, i] = c
            J[1, i] = s
        if widest > TRIG_MAX:  # beyond the reduction's range (a continuous joint): libm
            for i in range(n):
                if abs(J[2, i]) > TRIG_MAX:
                    J[0, i] = math.cos(J[2, i])
                    J[1, i] = math.sin(J[2, i])
    r00, r01, r02, px = F[0, 0, 0], F[0, 0, 1], F[0, 0, 2], F[0, 0, 3]
    r10, r11, r12, py = F[0, 1, 0], F[0, 1, 1], F[0, 1, 2], F[0, 1, 3]
    r20, r21, r22, pz = F[0, 2, 0], F[0, 2, 1], F[0, 2, 2], F[0, 2, 3]
    for i in range(n):
        if jac:
            c = J[0, i]
            s = J[1, i]
        else:
            s, c = sincos_any(q[i])
        if jac:  # axis z_i and origin o_i of joint frame i; J is finished once the point is known
            J[0, i] = px
            J[1, i] = py
            J[2, i] = pz
            J[3, i] = r02
            J[4, i] = r12
            J[5, i] = r22
        r00, r01, px, r10, r11, py, r20, r21, pz = apply_joint(
            jtype[i], q[i], s, c, r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz)
        # (R, p) <- (R, p) F[i + 1]
        r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz = compose_fixed(
            F, i + 1, r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz)
    if pose:
        T[0, 0], T[0, 1], T[0, 2], T[0, 3] = r00, r01, r02, px
        T[1, 0], T[1, 1], T[1, 2], T[1, 3] = r10, r11, r12, py
        T[2, 0], T[2, 1], T[2, 2], T[2, 3] = r20, r21, r22, pz
        T[3, 0], T[3, 1], T[3, 2], T[3, 3] = 0.0, 0.0, 0.0, 1.0
    if not jac:
        return True
    # the point p_tip + R_tip offset; revolute column: z_i x (point - o_i), prismatic: (z_i; 0)
    ox, oy, oz = offset[0], offset[1], offset[2]
    qx = px + r00 * ox + r01 * oy + r02 * oz
    qy = py + r10 * ox + r11 * oy + r12 * oz
    qz = pz + r20 * ox + r21 * oy + r22 * oz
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
            dx = qx - J[0, i]
            dy = qy - J[1, i]
            dz = qz - J[2, i]
            J[0, i] = zy * dz - zz * dy
            J[1, i] = zz * dx - zx * dz
            J[2, i] = zx * dy - zy * dx
    return True


@nb.njit(cache=True)
def fk_jac(
    F: FloatArray, jtype: IntArray, q: FloatArray, offset: FloatArray, T: FloatArray, J: FloatArray
) -> bool:
    """Tip pose T (4, 4) and geometric Jacobian J (6, n) at tip + R_tip offset, in place.

    Returns False (and leaves T, J unspecified) when q holds NaN or infinity.
    """
    return _fk_jac_core(F, jtype, q, offset, T, J, True, True)


@nb.njit(cache=True)
def fk_only(F: FloatArray, jtype: IntArray, q: FloatArray, T: FloatArray) -> bool:
    """Tip pose T (4, 4), in place; False when q holds NaN or infinity."""
    return _fk_jac_core(F, jtype, q, (0.0, 0.0, 0.0), T, T, False, True)


@nb.njit(cache=True)
def fk_jac_tip(F: FloatArray, jtype: IntArray, q: FloatArray, T: FloatArray, J: FloatArray) -> bool:
    """:func:`fk_jac` at the tip (offset zero): one array argument fewer to pass from Python."""
    return _fk_jac_core(F, jtype, q, (0.0, 0.0, 0.0), T, J, True, True)


def pack_chain(F: FloatArray, jtype: IntArray) -> FloatArray:
    """F (n+1, 4, 4) with jtype[k] stored in F[k, 3, 0] (a row the kernels never read: it is
    always 0 0 0 1), so that a call passes one chain array instead of two (read-only copy)."""
    Fp = np.array(F, dtype=np.float64)
    Fp[:-1, 3, 0] = jtype
    Fp.setflags(write=False)
    return Fp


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
