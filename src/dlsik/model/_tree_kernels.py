"""Compiled forward kinematics and geometric Jacobians of any body of a kinematic tree.

A tree is a parent array (the joints in depth-first order, each joint's parent before it)::

    W_i = W_parent(i) F[i] M(q_i)          (W_parent = I for a joint on the base, parent -1)
    T_body_b = W_parent(n + b) F[n + b]     (a body hangs from one joint, or from the base)

with ``F`` (n + m, 4, 4) the fixed transforms of the n joints and then of the m bodies (named
frames: links and tips), ``M(q_i)`` a rotation about z (``jtype`` 0) or a translation along z
(``jtype`` 1), as for a chain in :mod:`dlsik.model._kernels`; the base transform is folded into
the F of the joints and bodies on the base. ``W_i`` (3, 4) is the pose of joint i's normalised
frame after its motion, in the base frame: its z column is the joint axis and its origin is
on the axis.

The geometric Jacobian (6, n) [linear; angular] of body b at the point
``x = p_b + R_b offset`` has, for each joint j on the path from the base to b, the column
``(z_j x (x - o_j); z_j)`` (revolute) or ``(z_j; 0)`` (prismatic), and zero columns for every
other joint. For a chain (parent i - 1) the arithmetic is the chain kernels' own, operation
for operation, so the results are bit-identical (tests/unit/test_tree_model.py).

Several bodies at once (the tips of a tree) are stacked: poses T (k, 4, 4) and the Jacobian
(6k, n) with rows 6t .. 6t + 5 for body t.

At the boundary (what Python passes) a tree is one packed array ``P`` (n + m, 4, 4): ``F``,
with each row's last line (never read: it is always 0 0 0 1) holding ``P[r, 3, 0]`` = jtype
(joints), ``P[r, 3, 1]`` = parent and ``P[r, 3, 2]`` = n; :func:`tree_view` names its parts
once inside a kernel (a :class:`TreeArrays` of views), and the helpers take that.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.model._trig import sincos_any

__all__ = [
    "TreeArrays", "pack_tree", "tree_view", "joint_frames", "body_pose", "body_jacobian", "bodies_fk_jac",
    "bodies_fk", "bodies_fk_jac_batch", "bodies_fk_batch",
]

PRISMATIC = 1


class TreeArrays(NamedTuple):
    """A tree's parts inside a kernel (views of the packed array; see the module docstring).

    ``F`` (n + m, 4, 4): fixed transforms of the joints, then of the bodies; ``parent``
    (n + m,): the joint each joint or body hangs from (-1: the base), always an earlier joint;
    ``jtype`` (n,): 1 prismatic, 0 revolute or continuous (both float, read as integers).
    """

    F: FloatArray
    parent: FloatArray
    jtype: FloatArray


def pack_tree(F: FloatArray, parent: IntArray, jtype: IntArray) -> FloatArray:
    """The packed array P (n + m, 4, 4) of a tree (read-only copy; see the module docstring)."""
    n = jtype.shape[0]
    P = np.array(F, dtype=np.float64)
    P[:n, 3, 0] = jtype
    P[:, 3, 1] = parent
    P[:, 3, 2] = n
    P.setflags(write=False)
    return P


@nb.njit(cache=True, inline="always")
def tree_view(P: FloatArray) -> TreeArrays:
    """The named parts of a packed tree P (views, no copy)."""
    n = int(P[0, 3, 2])
    return TreeArrays(P, P[:, 3, 1], P[:n, 3, 0])


@nb.njit(cache=True, inline="always")
def _compose(W: FloatArray, j: int, F: FloatArray, k: int, out: FloatArray) -> None:
    """out (3, 4) <- W[j] F[k] (W[j] the identity for j = -1), in the chain kernel's order."""
    if j < 0:
        for r in range(3):
            for c in range(4):
                out[r, c] = F[k, r, c]
        return
    r00, r01, r02, px = W[j, 0, 0], W[j, 0, 1], W[j, 0, 2], W[j, 0, 3]
    r10, r11, r12, py = W[j, 1, 0], W[j, 1, 1], W[j, 1, 2], W[j, 1, 3]
    r20, r21, r22, pz = W[j, 2, 0], W[j, 2, 1], W[j, 2, 2], W[j, 2, 3]
    out[0, 3] = px + (r00 * F[k, 0, 3] + r01 * F[k, 1, 3] + r02 * F[k, 2, 3])
    out[1, 3] = py + (r10 * F[k, 0, 3] + r11 * F[k, 1, 3] + r12 * F[k, 2, 3])
    out[2, 3] = pz + (r20 * F[k, 0, 3] + r21 * F[k, 1, 3] + r22 * F[k, 2, 3])
    for c in range(3):
        out[0, c] = r00 * F[k, 0, c] + r01 * F[k, 1, c] + r02 * F[k, 2, c]
        out[1, c] = r10 * F[k, 0, c] + r11 * F[k, 1, c] + r12 * F[k, 2, c]
        out[2, c] = r20 * F[k, 0, c] + r21 * F[k, 1, c] + r22 * F[k, 2, c]


@nb.njit(cache=True)
def joint_frames(tree: TreeArrays, q: FloatArray, W: FloatArray) -> bool:
    """W (n, 3, 4) <- the joints' frames after their motion, in the base frame; False (W
    unspecified) when q (n,) holds NaN or infinity."""
    n = tree.jtype.shape[0]
    for i in range(n):
        if not math.isfinite(q[i]):
            return False
    F = tree.F
    for i in range(n):
        Wi = W[i]
        _compose(W, int(tree.parent[i]), F, i, Wi)
        qi = q[i]
        if tree.jtype[i] == PRISMATIC:  # (R, p) <- (R, p) Tz(qi)
            Wi[0, 3] += Wi[0, 2] * qi
            Wi[1, 3] += Wi[1, 2] * qi
            Wi[2, 3] += Wi[2, 2] * qi
        else:  # (R, p) <- (R, p) Rz(qi): two column rotations
            s, c = sincos_any(qi)
            for r in range(3):
                x = Wi[r, 0]
                y = Wi[r, 1]
                Wi[r, 0] = c * x + s * y
                Wi[r, 1] = c * y - s * x
    return True


@nb.njit(cache=True)
def body_pose(tree: TreeArrays, W: FloatArray, b: int, T: FloatArray) -> None:
    """T (4, 4) <- the pose of body b from the joint frames W (n, 3, 4) of :func:`joint_frames`."""
    n = tree.jtype.shape[0]
    _compose(W, int(tree.parent[n + b]), tree.F, n + b, T)
    T[3, 0] = 0.0
    T[3, 1] = 0.0
    T[3, 2] = 0.0
    T[3, 3] = 1.0


@nb.njit(cache=True)
def body_jacobian(tree: TreeArrays, W: FloatArray, b: int, T: FloatArray, offset: FloatArray,
                  J: FloatArray, row: int) -> None:
    """Rows row .. row + 5 of J (*, n) <- the geometric Jacobian of body b (pose T (4, 4)) at
    T's origin + R offset (offset (3,) in the body frame); zero for joints off b's path."""
    n = tree.jtype.shape[0]
    for r in range(6):
        for i in range(n):
            J[row + r, i] = 0.0
    ox, oy, oz = offset[0], offset[1], offset[2]
    qx = T[0, 3] + T[0, 0] * ox + T[0, 1] * oy + T[0, 2] * oz
    qy = T[1, 3] + T[1, 0] * ox + T[1, 1] * oy + T[1, 2] * oz
    qz = T[2, 3] + T[2, 0] * ox + T[2, 1] * oy + T[2, 2] * oz
    j = int(tree.parent[n + b])
    while j >= 0:
        zx, zy, zz = W[j, 0, 2], W[j, 1, 2], W[j, 2, 2]
        if tree.jtype[j] == PRISMATIC:
            J[row, j] = zx
            J[row + 1, j] = zy
            J[row + 2, j] = zz
        else:
            dx = qx - W[j, 0, 3]
            dy = qy - W[j, 1, 3]
            dz = qz - W[j, 2, 3]
            J[row, j] = zy * dz - zz * dy
            J[row + 1, j] = zz * dx - zx * dz
            J[row + 2, j] = zx * dy - zy * dx
            J[row + 3, j] = zx
            J[row + 4, j] = zy
            J[row + 5, j] = zz
        j = int(tree.parent[j])


@nb.njit(cache=True, inline="always")
def _bodies(tree: TreeArrays, q: FloatArray, bodies: IntArray, offset: FloatArray, W: FloatArray, T: FloatArray,
            J: FloatArray) -> bool:
    if not joint_frames(tree, q, W):
        return False
    for t in range(bodies.shape[0]):
        body_pose(tree, W, bodies[t], T[t])
        body_jacobian(tree, W, bodies[t], T[t], offset, J, 6 * t)
    return True


@nb.njit(cache=True, inline="always")
def _poses(tree: TreeArrays, q: FloatArray, bodies: IntArray, W: FloatArray, T: FloatArray) -> bool:
    if not joint_frames(tree, q, W):
        return False
    for t in range(bodies.shape[0]):
        body_pose(tree, W, bodies[t], T[t])
    return True


@nb.njit(cache=True)
def bodies_fk_jac(P: FloatArray, bodies: IntArray, q: FloatArray, offset: FloatArray, W: FloatArray,
                  T: FloatArray, J: FloatArray) -> bool:
    """Poses T (k, 4, 4) and the stacked Jacobian J (6k, n) of ``bodies`` (k,) of the packed
    tree P, each at its origin + R offset; W (n, 3, 4) scratch; False when q (n,) is not finite."""
    return _bodies(tree_view(P), q, bodies, offset, W, T, J)


@nb.njit(cache=True)
def bodies_fk(P: FloatArray, bodies: IntArray, q: FloatArray, W: FloatArray, T: FloatArray) -> bool:
    """Poses T (k, 4, 4) of ``bodies`` (k,); W (n, 3, 4) scratch; False when q (n,) is not finite."""
    return _poses(tree_view(P), q, bodies, W, T)


@nb.njit(cache=True, parallel=True)
def bodies_fk_jac_batch(P: FloatArray, bodies: IntArray, Q: FloatArray, offset: FloatArray,
                        T: FloatArray, J: FloatArray) -> None:
    """Batched :func:`bodies_fk_jac`: Q (B, n) -> T (B, k, 4, 4), J (B, 6k, n), Q finite."""
    n = int(P[0, 3, 2])
    for b in nb.prange(Q.shape[0]):
        W = np.empty((n, 3, 4))
        _bodies(tree_view(P), Q[b], bodies, offset, W, T[b], J[b])


@nb.njit(cache=True, parallel=True)
def bodies_fk_batch(P: FloatArray, bodies: IntArray, Q: FloatArray, T: FloatArray) -> None:
    """Batched :func:`bodies_fk`: Q (B, n) -> T (B, k, 4, 4), Q finite."""
    n = int(P[0, 3, 2])
    for b in nb.prange(Q.shape[0]):
        W = np.empty((n, 3, 4))
        _poses(tree_view(P), Q[b], bodies, W, T[b])
