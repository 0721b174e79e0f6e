"""Collision avoidance in the servo step: every pair within the influence distance becomes a
constraint row (docs/collision.md, "In the servo step").

For a pair at signed distance d with closest points p_a, p_b and unit normal n (a -> b), the
rate of d with the points fixed to their bodies is ``dd/dt = n^T (J_b(p_b) - J_a(p_a)) dq``
(:func:`dlsik.model._collision_kernels.distance_gradient`). The velocity damper of Faverjon &
Tournassoud, on the next sample of length T,

    n^T (J_b - J_a) dq  >=  -xi (d - d_s) / T,      d_s = min_distance + buffer,

lets the distance fall by at most the fraction xi of its excess over d_s per sample, so a
pair that starts at or beyond d_s stays there to first order; the buffer absorbs the second
order (the curvature of the surfaces over one sample). A pair already closer than d_s is
pushed apart at no more than ``escape`` [m/s]. The rows enter the SNS of the main task
(:mod:`dlsik.clik._rows`) like the joint bounds.

State (offsets in the ``ci``, ``cfg``, ``st`` headers S_CI, S_CF, S_CS; see :func:`collision_blocks`):

- ``ci``: S shapes, M obstacles, P pairs, G groups; kinds (S), body (S), the obstacles' kinds
  (M), the pairs (P, 2) (an index >= S: obstacle index - S), their group (P), and per row
  in use the pair it came from (P);
- ``cfg``: min_distance, influence, xi, buffer, escape; the shapes in their bodies' frames
  (S, 16); the obstacles in the base frame (M, 16), copied from the Scene when it changes;
- ``st``: body frames (n + 1, 4, 4), placed shapes (S, 16), per pair [d, p_a, p_b, n] (P, 10),
  per group the smallest distance (G,).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._layout import C_DT, S_CF, S_CI, S_CS, S_NRUSE, RowBlocks
from dlsik.model._collision_kernels import PairTable, RobotShapes, _distances_cut, distance_gradient
from dlsik.singular._views import view1, view2, view3

__all__ = ["CollisionBlocks", "collision_blocks", "collision_rows", "ci_block_size", "cfg_block_size",
           "st_block_size", "P_MIN", "P_INFL", "P_XI", "P_BUFFER", "P_ESCAPE"]

P_MIN, P_INFL, P_XI, P_BUFFER, P_ESCAPE = range(5)
_CF_H = 5


class CollisionBlocks(NamedTuple):
    """Views of the collision state (see the module docstring)."""

    shapes: RobotShapes
    scene_kinds: IntArray
    scene_rows: FloatArray
    table: PairTable
    row_pair: IntArray
    prm: FloatArray
    frames: FloatArray
    world: FloatArray
    pair: FloatArray
    group: FloatArray


def ci_block_size(S: int, M: int, P: int) -> int:
    return 4 + 2 * S + M + 2 * P + P + P


def cfg_block_size(S: int, M: int) -> int:
    return _CF_H + 16 * S + 16 * M


def st_block_size(n: int, S: int, P: int, G: int) -> int:
    return 16 * (n + 1) + 16 * S + 10 * P + G


@nb.njit(cache=True, inline="always")
def collision_blocks(ci: IntArray, cfg: FloatArray, st: FloatArray, n: int) -> CollisionBlocks:
    """The collision state's views."""
    o = ci[S_CI]
    S, M, P, G = ci[o], ci[o + 1], ci[o + 2], ci[o + 3]
    o += 4
    kinds = view1(ci, o, S)
    body = view1(ci, o + S, S)
    sk = view1(ci, o + 2 * S, M)
    o += 2 * S + M
    pairs = view2(ci, o, P, 2)
    group = view1(ci, o + 2 * P, P)
    row_pair = view1(ci, o + 3 * P, P)
    f = ci[S_CF]
    prm = view1(cfg, f, _CF_H)
    local = view2(cfg, f + _CF_H, S, 16)
    sr = view2(cfg, f + _CF_H + 16 * S, M, 16)
    w = ci[S_CS]
    frames = view3(st, w, n + 1, 4, 4)
    world = view2(st, w + 16 * (n + 1), S, 16)
    pair = view2(st, w + 16 * (n + 1) + 16 * S, P, 10)
    gmin = view1(st, w + 16 * (n + 1) + 16 * S + 10 * P, G)
    return CollisionBlocks(RobotShapes(kinds, body, local), sk, sr, PairTable(pairs, group), row_pair, prm,
                           frames, world, pair, gmin)


@nb.njit(cache=True, error_model="numpy")
def collision_rows(F: FloatArray, jtype: IntArray, q: FloatArray, ci: IntArray, cfg: FloatArray, st: FloatArray,
                   rb: RowBlocks, n: int) -> float:
    """Distances of every pair at q, and one damper row per pair within the influence distance
    into ``rb`` (their count into ci[S_NRUSE], their pairs into row_pair); returns the smallest
    distance [m] (inf with no pair)."""
    cb = collision_blocks(ci, cfg, st, n)
    infl = cb.prm[P_INFL]
    # a shape pair whose bounding spheres are at least the influence distance apart is left out
    # (its slot keeps that bound, so it makes no row); every pair closer is computed
    _distances_cut(F, jtype, q, cb.shapes, cb.scene_kinds, cb.scene_rows, cb.table, cb.frames, cb.world, cb.pair,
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
        distance_gradient(cb.frames, jtype, cb.shapes.body[i], body_b, ans, rb.C[k])
        rb.lo[k] = min(-xi * (d - d_s) / dt, escape)
        rb.hi[k] = math.inf
        cb.row_pair[k] = p
        k += 1
    ci[S_NRUSE] = k
    return dmin
