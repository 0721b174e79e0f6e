"""Collision rows of a kinematic tree's servo step (docs/collision.md, docs/trees.md).

The same velocity damper as a serial chain's (:mod:`dlsik.clik._collide`): every pair of shapes
closer than the influence distance d_i gives the row

    n^T (J_b(p_b) - J_a(p_a)) dq  >=  -xi (d - d_s) / T,      d_s = min_distance + buffer,

enforced above every task level by the main task's SNS. Only the Jacobian of a closest point
differs: on a tree, the point p of body k (the frame of joint k - 1 after its motion; body 0
is the base) moves with the joints on the path from the base to joint k - 1, found by
walking the parent array, and with no other joint: its Jacobian has a zero column for every
joint off that path (a point of the left hand does not move with the right arm's joints).
An arm-to-arm pair therefore gets a row whose columns are the two arms' (minus for body a,
plus for body b) and, on the joints the two paths share (a torso), their difference.

The state blocks (``ci``, ``cfg``, ``st``) are the chain's (:func:`dlsik.clik._collide.collision_blocks`);
the body frames come from the packed tree P (:func:`dlsik.model._collision_kernels.tree_body_frames`).
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._collide import P_BUFFER, P_ESCAPE, P_INFL, P_MIN, P_XI, collision_blocks
from dlsik.clik._layout import C_DT, S_NRUSE, RowBlocks
from dlsik.clik._rows import row_slack
from dlsik.model._collision_kernels import tree_distances_cut

__all__ = ["tree_collision_rows", "tree_distance_gradient"]

PRISMATIC = 1


@nb.njit(cache=True)
def tree_distance_gradient(P: FloatArray, frames: FloatArray, body_a: int, body_b: int, answer: FloatArray,
                           row: FloatArray) -> None:
    """row (n,) <- dd/dq of one pair's signed distance on the packed tree P, from its answer
    ``[d, p_a, p_b, n]`` (body -1: an obstacle, which no joint moves; 0: the base).

    ``row = n^T (J_b(p_b) - J_a(p_a))`` with J_k(p) (3, n) the linear Jacobian of a point fixed
    to body k: for each joint i on the path from the base to joint k - 1, the column
    ``z_i x (p - o_i)`` (revolute) or ``z_i`` (prismatic), z_i and o_i the axis and origin of
    frames[i + 1] (:func:`dlsik.model._collision_kernels.tree_body_frames`); zero elsewhere.
    """
    n = row.shape[0]
    nx, ny, nz = answer[7], answer[8], answer[9]
    for i in range(n):
        row[i] = 0.0
    for side in range(2):
        body = body_a if side == 0 else body_b
        sign = -1.0 if side == 0 else 1.0
        off = 1 if side == 0 else 4
        px, py, pz = answer[off], answer[off + 1], answer[off + 2]
        i = body - 1
        while i >= 0:
            f = frames[i + 1]
            zx, zy, zz = f[0, 2], f[1, 2], f[2, 2]
            if P[i, 3, 0] == PRISMATIC:
                vx, vy, vz = zx, zy, zz
            else:
                dx, dy, dz = px - f[0, 3], py - f[1, 3], pz - f[2, 3]
                vx, vy, vz = zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx
            row[i] += sign * (nx * vx + ny * vy + nz * vz)
            i = int(P[i, 3, 1])


@nb.njit(cache=True, error_model="numpy")
def tree_collision_rows(P: FloatArray, q: FloatArray, ci: IntArray, cfg: FloatArray, st: FloatArray,
                        rb: RowBlocks, n: int, jlo: FloatArray, jhi: FloatArray) -> float:
    """:func:`dlsik.clik._collide.collision_rows` for the packed tree P: the distances of every
    pair at q (n,), one damper row per pair within the influence distance (less those
    :func:`dlsik.clik._rows.row_slack` leaves out) into ``rb`` (their
    count into ci[S_NRUSE], their pairs into row_pair); returns the smallest distance [m] (inf
    with no pair)."""
    cb = collision_blocks(ci, cfg, st, n)
    infl = cb.prm[P_INFL]
    tree_distances_cut(P, q, cb.shapes, cb.scene_kinds, cb.scene_rows, cb.table, cb.frames, cb.world, cb.pair,
                       cb.group, infl)
    dt = cfg[C_DT]
    d_s = cb.prm[P_MIN] + cb.prm[P_BUFFER]
    xi = cb.prm[P_XI]
    escape = cb.prm[P_ESCAPE]
    S = cb.shapes.kinds.shape[0]
    dmin = math.inf
    k = 0
    for p in range(cb.pair.shape[0]):
        ans = cb.pair[p]
        d = ans[0]
        dmin = min(dmin, d)
        if d >= infl:
            continue
        i = cb.table.pairs[p, 0]
        j = cb.table.pairs[p, 1]
        body_b = cb.shapes.body[j] if j < S else -1
        tree_distance_gradient(P, cb.frames, cb.shapes.body[i], body_b, ans, rb.C[k])
        rb.lo[k] = min(-xi * (d - d_s) / dt, escape)
        rb.hi[k] = math.inf
        if row_slack(rb.C, k, rb.lo[k], jlo, jhi, n):  # met everywhere in the joint box: no row
            continue
        cb.row_pair[k] = p
        k += 1
    ci[S_NRUSE] = k
    return dmin
