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
(:mod:`dlsik.clik._rows`) like the joint bounds, except a row that every speed in the cycle's
joint box meets with room (:func:`dlsik.clik._rows.row_slack`): it can never limit the step, and
is left out.

State (offsets in the ``ci``, ``cfg``, ``st`` headers S_CI, S_CF, S_CS; see :func:`collision_blocks`):

- ``ci``: S shapes, M obstacles, P pairs, G groups; kinds (S), body (S), the obstacles' kinds
  (M), the pairs (P, 2) (an index >= S: obstacle index - S), their group (P), and per row
  in use the pair it came from (P);
- ``cfg``: min_distance, influence, xi, buffer, escape; the shapes in their bodies' frames
  (S, 16); the obstacles in the base frame (M, 16), copied from the Scene when it changes;
- ``st``: body frames (n + 1, 4, 4), placed shapes (S, 16), per pair [d, p_a, p_b, n] (P, 10),
  per group the smallest distance (G,; not written by the servo step), the placed shapes'
  bounding spheres [c, R] (S, 4) and per pair its bounding-sphere bound (P,; inf once computed).

The pairs are found in two passes (:func:`pair_rows`). The broad phase: every shape carries a
bounding sphere (:func:`dlsik.model._collision_bounds.bound_sphere`; a plane none), and a pair
whose spheres lie at least ``influence`` apart, ``|c_i - c_j| - R_i - R_j >= d_i`` (against a
plane ``n . (c - p) - R >= d_i``), is at least that far apart, so it makes no row and its exact
distance is not computed; the test needs no square root. Every other pair gets its exact
answer, and a row when it is closer than ``influence``. The smallest distance of the step is
then exact: when some pair lies within ``influence`` it is the least computed one (every pair
left out is further); when none does, the pairs left out are visited best bound first, each
until its bound reaches the least distance found (their distances only: no row needs their
points). The cost grows with the pairs near each other, not with the whole list.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._layout import C_DT, S_CF, S_CI, S_CS, S_NRUSE, RowBlocks
from dlsik.clik._rows import row_slack
from dlsik.geometry._layout import BOX, PLANE
from dlsik.model._collision_bounds import BOUND
from dlsik.model._collision_kernels import (PairTable, RobotShapes, _exact, _value, body_frames, distance_gradient,
                                            place_shapes)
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
    spheres: FloatArray
    bound: FloatArray


def ci_block_size(S: int, M: int, P: int) -> int:
    return 4 + 2 * S + M + 2 * P + P + P


def cfg_block_size(S: int, M: int) -> int:
    return _CF_H + 16 * S + 16 * M


def st_block_size(n: int, S: int, P: int, G: int) -> int:
    return 16 * (n + 1) + 16 * S + 10 * P + G + 4 * S + P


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
    w2 = w + 16 * (n + 1) + 16 * S + 10 * P
    gmin = view1(st, w2, G)
    spheres = view2(st, w2 + G, S, 4)
    bound = view1(st, w2 + G + 4 * S, P)
    return CollisionBlocks(RobotShapes(kinds, body, local), sk, sr, PairTable(pairs, group), row_pair, prm,
                           frames, world, pair, gmin, spheres, bound)


@nb.njit(cache=True, error_model="numpy")
def collision_rows(F: FloatArray, jtype: IntArray, q: FloatArray, ci: IntArray, cfg: FloatArray, st: FloatArray,
                   rb: RowBlocks, n: int, jlo: FloatArray, jhi: FloatArray) -> float:
    """Distances of the pairs at q, and one damper row per pair within the influence distance
    that the joint box [jlo, jhi] does not meet everywhere (:func:`dlsik.clik._rows.row_slack`)
    into ``rb`` (their count into ci[S_NRUSE], their pairs into row_pair); returns the smallest
    distance [m] (inf with no pair)."""
    cb = collision_blocks(ci, cfg, st, n)
    body_frames(F, jtype, q, cb.frames)  # q is finite: the step's prepare checked it
    place_shapes(cb.shapes, cb.frames, cb.world)
    return pair_rows(cb, jtype, ci, cfg, rb, jlo, jhi)


@nb.njit(cache=True, error_model="numpy")
def pair_rows(cb: CollisionBlocks, jtype: IntArray, ci: IntArray, cfg: FloatArray, rb: RowBlocks, jlo: FloatArray,
              jhi: FloatArray) -> float:
    """:func:`collision_rows` after the body frames and the placed shapes (``cb.frames``,
    ``cb.world``) are written: the broad phase, the exact answers and the rows (module
    docstring); returns the smallest distance [m].

    The arrays are taken out of the blocks once, and the loop over the pairs indexes them by
    scalars: a block read or a row view inside the loop costs a reference count each (numba's
    atomic increments), which would cost more than the broad phase's arithmetic."""
    prm = cb.prm
    infl = prm[P_INFL]
    dt = cfg[C_DT]
    d_s = prm[P_MIN] + prm[P_BUFFER]
    xi = prm[P_XI]
    escape = prm[P_ESCAPE]
    kinds = cb.shapes.kinds
    body = cb.shapes.body
    world = cb.world
    sph = cb.spheres
    sk = cb.scene_kinds
    sr = cb.scene_rows
    pairs = cb.table.pairs
    bound = cb.bound
    pair = cb.pair
    row_pair = cb.row_pair
    frames = cb.frames
    C = rb.C
    lo = rb.lo
    hi = rb.hi
    S = kinds.shape[0]
    n_j = jtype.shape[0]
    for s in range(S):
        x, y, z, R = _ball(kinds[s], world, s)
        sph[s, 0], sph[s, 1], sph[s, 2], sph[s, 3] = x, y, z, R
    dmin = math.inf
    k = 0
    for p in range(pairs.shape[0]):
        i = pairs[p, 0]
        j = pairs[p, 1]
        # the broad phase: the bounding spheres (a plane's half-space) at least infl apart?
        xi_, yi, zi, ri = sph[i, 0], sph[i, 1], sph[i, 2], sph[i, 3]
        if j < S:
            kj = kinds[j]
            dx, dy, dz = xi_ - sph[j, 0], yi - sph[j, 1], zi - sph[j, 2]
            reach = infl + ri + sph[j, 3]
            near = dx * dx + dy * dy + dz * dz < reach * reach
        else:
            m = j - S
            kj = sk[m]
            if kj == PLANE:
                near = _plane_gap(sr, m, xi_, yi, zi, ri) < infl
            else:
                x, y, z, R = _ball(kj, sr, m)
                dx, dy, dz = xi_ - x, yi - y, zi - z
                reach = infl + ri + R
                near = dx * dx + dy * dy + dz * dz < reach * reach
        if not near:  # (a shape without a sphere, R = inf, is always near)
            bound[p] = 0.0  # left out (its bound is computed only if the smallest distance needs it)
            continue
        ans = pair[p]
        _exact(cb.shapes, sk, sr, world, i, j, ans)
        bound[p] = math.inf
        d = ans[0]
        dmin = min(dmin, d)
        if d >= infl:
            continue
        distance_gradient(frames, jtype, body[i], body[j] if j < S else -1, ans, C[k])
        lo[k] = min(-xi * (d - d_s) / dt, escape)
        hi[k] = math.inf
        if row_slack(C, k, lo[k], jlo, jhi, n_j):  # met everywhere in the joint box: no row
            continue
        row_pair[k] = p
        k += 1
    ci[S_NRUSE] = k
    if dmin >= infl:
        dmin = _far_minimum(cb, dmin)
    return dmin


@nb.njit(cache=True, error_model="numpy", inline="always")
def _ball(kind: int, rows: FloatArray, m: int) -> tuple[float, float, float, float]:
    """The bounding sphere (c, R) of the placed row ``rows[m]`` (R = inf for a plane; the robot's
    rows keep R in entry BOUND, the scene's are computed)."""
    if kind == PLANE:
        return 0.0, 0.0, 0.0, math.inf
    R = rows[m, BOUND]
    if kind == BOX:
        if R == 0.0:
            R = math.sqrt(rows[m, 12] ** 2 + rows[m, 13] ** 2 + rows[m, 14] ** 2)
        return rows[m, 9], rows[m, 10], rows[m, 11], R
    if R == 0.0:
        dx, dy, dz = rows[m, 3] - rows[m, 0], rows[m, 4] - rows[m, 1], rows[m, 5] - rows[m, 2]
        R = rows[m, 6] + 0.5 * math.sqrt(dx * dx + dy * dy + dz * dz)
    return 0.5 * (rows[m, 0] + rows[m, 3]), 0.5 * (rows[m, 1] + rows[m, 4]), 0.5 * (rows[m, 2] + rows[m, 5]), R


@nb.njit(cache=True, error_model="numpy", inline="always")
def _plane_gap(rows: FloatArray, m: int, x: float, y: float, z: float, R: float) -> float:
    """The signed distance of the sphere (c, R) to the half-space row ``rows[m]`` (point, unit normal)."""
    return rows[m, 3] * (x - rows[m, 0]) + rows[m, 4] * (y - rows[m, 1]) + rows[m, 5] * (z - rows[m, 2]) - R


@nb.njit(cache=True, error_model="numpy", inline="always")
def _lower_bound(kinds: IntArray, sph: FloatArray, sk: IntArray, sr: FloatArray, world: FloatArray, i: int,
                 j: int) -> float:
    """A lower bound of the distance of shapes i and j from their bounding spheres (-inf with a
    plane of the robot's, or two planes)."""
    S = kinds.shape[0]
    xi, yi, zi, ri = sph[i, 0], sph[i, 1], sph[i, 2], sph[i, 3]
    if j < S:
        x, y, z, R = sph[j, 0], sph[j, 1], sph[j, 2], sph[j, 3]
    else:
        m = j - S
        if sk[m] == PLANE:
            return -math.inf if ri == math.inf else _plane_gap(sr, m, xi, yi, zi, ri)
        x, y, z, R = _ball(sk[m], sr, m)
    if ri == math.inf or R == math.inf:
        return -math.inf
    dx, dy, dz = xi - x, yi - y, zi - z
    return math.sqrt(dx * dx + dy * dy + dz * dz) - ri - R


@nb.njit(cache=True, error_model="numpy")
def _far_minimum(cb: CollisionBlocks, dmin: float) -> float:
    """The smallest distance when no pair is within the influence distance: ``dmin`` (that of
    the computed pairs) lowered by the pairs left out, visited from the least bound on while
    their bound is below the least distance found (distances only)."""
    kinds = cb.shapes.kinds
    sph = cb.spheres
    sk = cb.scene_kinds
    sr = cb.scene_rows
    world = cb.world
    pairs = cb.table.pairs
    bound = cb.bound
    P = pairs.shape[0]
    best = -1
    low = math.inf
    for p in range(P):
        if bound[p] == math.inf:
            continue
        lb = _lower_bound(kinds, sph, sk, sr, world, pairs[p, 0], pairs[p, 1])
        bound[p] = lb
        if lb < low:
            low = lb
            best = p
    if best < 0 or low >= dmin:
        return dmin
    for r in range(P + 1):
        p = best if r == 0 else r - 1
        if (r > 0 and p == best) or bound[p] >= dmin:
            continue
        ans = cb.pair[p]
        _value(cb.shapes, sk, sr, world, pairs[p, 0], pairs[p, 1], ans)
        bound[p] = math.inf
        dmin = min(dmin, ans[0])
    return dmin
