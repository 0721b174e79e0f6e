"""Compiled distances of a robot's collision shapes to each other and to a scene.

State (built once per robot and scene size by :mod:`dlsik.model.collision`):

- :class:`RobotShapes`: per shape s of the robot, its kind, its body ``body[s]`` (it moves with
  the first ``body[s]`` joints; 0: the base) and its row ``local[s]`` (16,) in that body's
  frame of the kernels' chain (:mod:`dlsik.model._kernels`: body k's frame is
  ``F[0] M(q_0) ... F[k-1] M(q_{k-1})``, the identity for k = 0);
- :class:`PairTable`: shape pairs (P, 2), an index ``j >= S`` meaning obstacle ``j - S`` of the
  scene, and ``group[p]``, the link pair (or link-obstacle pair) the shape pair belongs to;
- :class:`Work`: the arrays one call writes: body frames (n + 1, 4, 4), placed shapes (S, 16),
  per shape pair ``[d, p_a, p_b, n]`` (P, 10) in the base frame, per group the smallest d (G,).

:func:`distances` is one call, no allocation; :func:`distance_gradient` turns a pair's answer
into the row ``dd/dq`` (n,) the servo step's velocity dampers need.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.geometry._kernels import pair_distance
from dlsik.geometry._layout import OUT_WIDTH
from dlsik.geometry._place import place_row
from dlsik.model._trig import sincos_any

__all__ = ["RobotShapes", "PairTable", "Work", "new_work", "body_frames", "distances", "distances_batch",
           "distance_gradient"]

PRISMATIC = 1
BLOCKS = 64  # row blocks of a batch (each with its own work arrays), shared out among the threads


class RobotShapes(NamedTuple):
    kinds: IntArray  # (S,)
    body: IntArray  # (S,)
    local: FloatArray  # (S, 16)


class PairTable(NamedTuple):
    pairs: IntArray  # (P, 2)
    group: IntArray  # (P,) in [0, G)


class Work(NamedTuple):
    frames: FloatArray  # (n + 1, 4, 4)
    world: FloatArray  # (S, 16)
    pair: FloatArray  # (P, 10)
    group: FloatArray  # (G,)


def new_work(dof: int, shapes: int, pairs: int, groups: int) -> Work:
    frames = np.zeros((dof + 1, 4, 4))
    frames[:, 3, 3] = 1.0
    return Work(frames, np.zeros((shapes, 16)), np.zeros((pairs, OUT_WIDTH)), np.zeros(groups))


@nb.njit(cache=True)
def body_frames(F, jtype, q, frames) -> bool:  # type: ignore[no-untyped-def]
    """frames[k] (4, 4) <- body k's frame, k = 0..n (frames[0] = I; the rows 3 are left as
    they are, 0 0 0 1). False when q holds NaN or infinity."""
    n = jtype.shape[0]
    for r in range(3):
        for c in range(4):
            frames[0, r, c] = 1.0 if r == c else 0.0
    r00, r01, r02, px = F[0, 0, 0], F[0, 0, 1], F[0, 0, 2], F[0, 0, 3]
    r10, r11, r12, py = F[0, 1, 0], F[0, 1, 1], F[0, 1, 2], F[0, 1, 3]
    r20, r21, r22, pz = F[0, 2, 0], F[0, 2, 1], F[0, 2, 2], F[0, 2, 3]
    for i in range(n):
        qi = q[i]
        if not math.isfinite(qi):
            return False
        if jtype[i] == PRISMATIC:
            px += r02 * qi
            py += r12 * qi
            pz += r22 * qi
        else:
            s, c = sincos_any(qi)
            r00, r01 = c * r00 + s * r01, c * r01 - s * r00
            r10, r11 = c * r10 + s * r11, c * r11 - s * r10
            r20, r21 = c * r20 + s * r21, c * r21 - s * r20
        f = frames[i + 1]
        f[0, 0], f[0, 1], f[0, 2], f[0, 3] = r00, r01, r02, px
        f[1, 0], f[1, 1], f[1, 2], f[1, 3] = r10, r11, r12, py
        f[2, 0], f[2, 1], f[2, 2], f[2, 3] = r20, r21, r22, pz
        if i + 1 < n:
            k = i + 1
            px += r00 * F[k, 0, 3] + r01 * F[k, 1, 3] + r02 * F[k, 2, 3]
            py += r10 * F[k, 0, 3] + r11 * F[k, 1, 3] + r12 * F[k, 2, 3]
            pz += r20 * F[k, 0, 3] + r21 * F[k, 1, 3] + r22 * F[k, 2, 3]
            a0 = r00 * F[k, 0, 0] + r01 * F[k, 1, 0] + r02 * F[k, 2, 0]
            a1 = r00 * F[k, 0, 1] + r01 * F[k, 1, 1] + r02 * F[k, 2, 1]
            a2 = r00 * F[k, 0, 2] + r01 * F[k, 1, 2] + r02 * F[k, 2, 2]
            b0 = r10 * F[k, 0, 0] + r11 * F[k, 1, 0] + r12 * F[k, 2, 0]
            b1 = r10 * F[k, 0, 1] + r11 * F[k, 1, 1] + r12 * F[k, 2, 1]
            b2 = r10 * F[k, 0, 2] + r11 * F[k, 1, 2] + r12 * F[k, 2, 2]
            c0 = r20 * F[k, 0, 0] + r21 * F[k, 1, 0] + r22 * F[k, 2, 0]
            c1 = r20 * F[k, 0, 1] + r21 * F[k, 1, 1] + r22 * F[k, 2, 1]
            c2 = r20 * F[k, 0, 2] + r21 * F[k, 1, 2] + r22 * F[k, 2, 2]
            r00, r01, r02 = a0, a1, a2
            r10, r11, r12 = b0, b1, b2
            r20, r21, r22 = c0, c1, c2
    return True


@nb.njit(cache=True)
def distances(F, jtype, q, shapes, scene_kinds, scene_rows, table, work) -> bool:  # type: ignore[no-untyped-def]
    """Every pair of ``table`` at configuration q (n,): work.pair (P, 10) and work.group (G,).

    ``shapes``: :class:`RobotShapes`; ``scene_kinds`` (M,), ``scene_rows`` (M, 16): the
    obstacles; ``table``: :class:`PairTable`; ``work``: :class:`Work`. False when q is not finite.
    """
    return _distances(F, jtype, q, shapes, scene_kinds, scene_rows, table, work.frames, work.world, work.pair,
                      work.group)


@nb.njit(cache=True)
def _distances(F, jtype, q, shapes, scene_kinds, scene_rows, table, frames, world, pair, group) -> bool:  # type: ignore[no-untyped-def]
    """:func:`distances` with the work arrays one by one (the batch kernel makes its own)."""
    if not body_frames(F, jtype, q, frames):
        return False
    S = shapes.kinds.shape[0]
    for s in range(S):
        place_row(shapes.kinds[s], shapes.local[s], frames[shapes.body[s]], world[s])
    for g in range(group.shape[0]):
        group[g] = math.inf
    for p in range(table.pairs.shape[0]):
        i = table.pairs[p, 0]
        j = table.pairs[p, 1]
        out = pair[p]
        if j < S:
            pair_distance(shapes.kinds[i], world[i], shapes.kinds[j], world[j], out)
        else:
            pair_distance(shapes.kinds[i], world[i], scene_kinds[j - S], scene_rows[j - S], out)
        g = table.group[p]
        if out[0] < group[g]:
            group[g] = out[0]
    return True


@nb.njit(cache=True, parallel=True)
def distances_batch(F, jtype, Q, shapes, scene_kinds, scene_rows, table, D) -> None:  # type: ignore[no-untyped-def]
    """Q (B, n) finite -> D (B, G): the smallest distance per group, over all cores (one
    work set per block of rows)."""
    B = Q.shape[0]
    blocks = min(B, BLOCKS)
    for blk in nb.prange(blocks):
        frames = np.zeros((F.shape[0], 4, 4))
        world = np.empty((shapes.kinds.shape[0], 16))
        pair = np.empty((table.pairs.shape[0], OUT_WIDTH))
        group = np.empty(D.shape[1])
        for b in range(blk * B // blocks, (blk + 1) * B // blocks):
            _distances(F, jtype, Q[b], shapes, scene_kinds, scene_rows, table, frames, world, pair, group)
            for g in range(group.shape[0]):
                D[b, g] = group[g]


@nb.njit(cache=True)
def distance_gradient(frames, jtype, body_a: int, body_b: int, answer, row) -> None:  # type: ignore[no-untyped-def]
    """row (n,) <- dd/dq of one pair's signed distance, from its answer ``[d, p_a, p_b, n]``.

    With the closest points fixed to their bodies, ``dd/dt = n . (v(p_b) - v(p_a))``, so
    ``row = n^T (J_b(p_b) - J_a(p_a))``, J_k(p) the linear Jacobian (3, n) of a point of body k
    (columns k..n-1 zero; body -1, an obstacle, does not move). A revolute joint i moves a
    point with ``z_i x (p - o_i)``, a prismatic one with ``z_i``; joint i's axis z_i and origin
    o_i are body i+1's z column and origin (``frames`` from :func:`body_frames`).
    This is the velocity damper's row (Faverjon & Tournassoud): ``row dq >= -xi (d - d_s) / T``.
    """
    n = jtype.shape[0]
    nx, ny, nz = answer[7], answer[8], answer[9]
    for i in range(n):
        row[i] = 0.0
    for side in range(2):
        body = body_a if side == 0 else body_b
        sign = -1.0 if side == 0 else 1.0
        off = 1 if side == 0 else 4
        px, py, pz = answer[off], answer[off + 1], answer[off + 2]
        for i in range(max(body, 0)):
            f = frames[i + 1]
            zx, zy, zz = f[0, 2], f[1, 2], f[2, 2]
            if jtype[i] == PRISMATIC:
                vx, vy, vz = zx, zy, zz
            else:
                dx, dy, dz = px - f[0, 3], py - f[1, 3], pz - f[2, 3]
                vx, vy, vz = zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx
            row[i] += sign * (nx * vx + ny * vy + nz * vz)
