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

From Python the state enters packed in three flat arrays (``ci`` int64, ``cf`` and ``st``
float64: :func:`pack`, :func:`new_work`), which numba passes in a few hundred nanoseconds;
compiled callers get the named views with :func:`unpack_state` and :func:`unpack_work`. :func:`distances` is one call, no allocation; :func:`distance_gradient` turns a pair's answer
into the row ``dd/dq`` (n,) the servo step's velocity dampers need.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.geometry._kernels import pair_distance
from dlsik.geometry._layout import BOX, CAPSULE, OUT_WIDTH, PLANE
from dlsik.geometry._place import place_row
from dlsik.model._collision_bounds import CLIPPED, capsule_value, clip_bounds, clip_value, sphere_bound
from dlsik.model._kernels import apply_joint, compose_fixed
from dlsik.model._tree_kernels import joint_frames, tree_view
from dlsik.model._trig import sincos_any

__all__ = ["RobotShapes", "PairTable", "Work", "pack", "unpack_state", "unpack_work", "new_work", "work_views", "body_frames",
           "distances", "distances_batch", "distance_gradient", "tree_body_frames", "tree_distances",
           "tree_distances_batch", "place_shapes", "group_minima", "tree_group_minima", "tree_distances_cut"]

PRISMATIC = 1
# the per-configuration kernels allocate nothing, so they are compiled without numba's reference
# counting (its ``_nrt=False`` option, as dlsik.model._fastpath does): every row view they take
# (``world[s]``, ``pair[p]``) would otherwise count a reference twice, which cost more than the
# distance arithmetic itself (benchmarks/distances.py)
_uncounted = nb.njit(cache=True, _nrt=False)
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


def pack(shapes: RobotShapes, table: PairTable, groups: int) -> tuple[IntArray, FloatArray]:
    """The packed state ``(ci, cf)`` of :func:`unpack_state`."""
    S, P = shapes.kinds.shape[0], table.pairs.shape[0]
    ci = np.concatenate([[S, P, groups, 0], shapes.kinds, shapes.body, table.pairs.reshape(-1), table.group])
    return ci.astype(np.int64), np.ascontiguousarray(shapes.local, dtype=np.float64).reshape(-1).copy()


def new_work(dof: int, shapes: int, pairs: int, groups: int) -> FloatArray:
    """The work array ``st`` of :func:`unpack_work` (the frames' last rows set to 0 0 0 1)."""
    st = np.zeros((dof + 1) * 16 + shapes * 16 + pairs * OUT_WIDTH + groups)
    st[: (dof + 1) * 16].reshape(dof + 1, 4, 4)[:, 3, 3] = 1.0
    return st


def work_views(st: FloatArray, dof: int, shapes: int, pairs: int, groups: int) -> Work:
    """:class:`Work` views of ``st`` (for Python readers of the answers)."""
    f = (dof + 1) * 16
    w = f + shapes * 16
    p = w + pairs * OUT_WIDTH
    return Work(st[:f].reshape(dof + 1, 4, 4), st[f:w].reshape(shapes, 16), st[w:p].reshape(pairs, OUT_WIDTH),
                st[p:p + groups])


@_uncounted
def body_frames(F, jtype, q, frames) -> bool:  # type: ignore[no-untyped-def]
    """frames[k] (4, 4) <- body k's frame, k = 0..n (frames[0] = I; the rows 3 are left as
    they are, 0 0 0 1): the chain's FK (:func:`dlsik.model._kernels.apply_joint` and
    :func:`~dlsik.model._kernels.compose_fixed`, the steps of every FK kernel) stopped after each
    joint. False when q holds NaN or infinity."""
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
        s, c = sincos_any(qi)
        r00, r01, px, r10, r11, py, r20, r21, pz = apply_joint(
            jtype[i], qi, s, c, r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz)
        f = frames[i + 1]
        f[0, 0], f[0, 1], f[0, 2], f[0, 3] = r00, r01, r02, px
        f[1, 0], f[1, 1], f[1, 2], f[1, 3] = r10, r11, r12, py
        f[2, 0], f[2, 1], f[2, 2], f[2, 3] = r20, r21, r22, pz
        if i + 1 < n:
            r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz = compose_fixed(
                F, i + 1, r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz)
    return True


@nb.njit(cache=True, inline="always")
def unpack_state(ci, cf):  # type: ignore[no-untyped-def]
    """(RobotShapes, PairTable) views (no copy) of the packed state: ``ci`` (int64) = [S, P, G, 0,
    kinds (S), body (S), pairs (2P), group (P)], ``cf`` (float64) = local rows (S * 16)."""
    S, P = ci[0], ci[1]
    o = 4
    kinds = ci[o:o + S]
    body = ci[o + S:o + 2 * S]
    pairs = ci[o + 2 * S:o + 2 * S + 2 * P].reshape((P, 2))
    group = ci[o + 2 * S + 2 * P:o + 2 * S + 3 * P]
    return RobotShapes(kinds, body, cf[:S * 16].reshape((S, 16))), PairTable(pairs, group)


@nb.njit(cache=True, inline="always")
def unpack_work(st, ci, dof: int):  # type: ignore[no-untyped-def]
    """Work views of ``st`` (float64) = frames ((dof + 1) * 16), placed rows (S * 16), pair
    answers (P * 10), group minima (G)."""
    S, P, G = ci[0], ci[1], ci[2]
    f = (dof + 1) * 16
    w = f + S * 16
    p = w + P * OUT_WIDTH
    return Work(st[:f].reshape((dof + 1, 4, 4)), st[f:w].reshape((S, 16)), st[w:p].reshape((P, OUT_WIDTH)), st[p:p + G])


@_uncounted
def distances(F, jtype, q, ci, cf, scene_kinds, scene_rows, st) -> bool:  # type: ignore[no-untyped-def]
    """Every pair of the packed state (see :func:`unpack_state`, :func:`unpack_work`) at configuration q (n,): the pair
    answers ``[d, p_a, p_b, n]`` and the per-group minima land in ``st``. ``scene_kinds`` (M,),
    ``scene_rows`` (M, 16): the obstacles. False when q is not finite. One call, no allocation."""
    shapes, table = unpack_state(ci, cf)
    work = unpack_work(st, ci, jtype.shape[0])
    return _distances_cut(F, jtype, q, shapes, scene_kinds, scene_rows, table, work.frames, work.world, work.pair,
                          work.group, math.inf)


@_uncounted
def group_minima(F, jtype, q, ci, cf, scene_kinds, scene_rows, st) -> bool:  # type: ignore[no-untyped-def]
    """:func:`distances` for the per-group minima alone (``robot.distances``): exact, but the
    pair slots are scratch (see :func:`_group_minima`)."""
    shapes, table = unpack_state(ci, cf)
    work = unpack_work(st, ci, jtype.shape[0])
    return _distances_cut(F, jtype, q, shapes, scene_kinds, scene_rows, table, work.frames, work.world, work.pair,
                          work.group, -math.inf)


@_uncounted
def _distances(F, jtype, q, shapes, scene_kinds, scene_rows, table, frames, world, pair, group) -> bool:  # type: ignore[no-untyped-def]
    """:func:`distances` with the work arrays one by one, every shape pair computed (the servo
    step's form: every pair's answer is read)."""
    return _distances_cut(F, jtype, q, shapes, scene_kinds, scene_rows, table, frames, world, pair, group, math.inf)


@_uncounted
def _distances_cut(F, jtype, q, shapes, scene_kinds, scene_rows, table, frames, world, pair, group,  # type: ignore[no-untyped-def]
                   cutoff: float) -> bool:
    """:func:`_distances` where a shape pair whose bound (:func:`_shape_pairs`) is at least
    ``max(cutoff, its group's smallest distance)`` is left out."""
    if not body_frames(F, jtype, q, frames):
        return False
    place_shapes(shapes, frames, world)
    _shape_pairs(shapes, scene_kinds, scene_rows, table, world, pair, group, cutoff)
    return True


@nb.njit(cache=True, inline="always")
def place_shapes(shapes, frames, world) -> None:  # type: ignore[no-untyped-def]
    """world[s] <- shape s placed by its body's frame."""
    for s in range(shapes.kinds.shape[0]):
        place_row(shapes.kinds[s], shapes.local[s], frames[shapes.body[s]], world[s])


@nb.njit(cache=True, inline="always")
def _exact(shapes, scene_kinds, scene_rows, world, i: int, j: int, out) -> None:  # type: ignore[no-untyped-def]
    """out <- the answer of shapes i and j (j >= S: obstacle j - S), flat ends included."""
    S = shapes.kinds.shape[0]
    ki = shapes.kinds[i]
    gi = world[i]
    if j < S:
        kj = shapes.kinds[j]
        gj = world[j]
    else:
        kj = scene_kinds[j - S]
        gj = scene_rows[j - S]
    pair_distance(ki, gi, kj, gj, out)
    # (flip as np.bool_: the literals False and True compiled two clip_bounds, 2 to 4 s each)
    if ki == CAPSULE and gi[CLIPPED] == 1.0:
        clip_bounds(gi, kj, gj, out, np.bool_(False))
    if j < S and kj == CAPSULE and gj[CLIPPED] == 1.0:
        clip_bounds(gj, ki, gi, out, np.bool_(True))


@nb.njit(cache=True, inline="always")
def _value(shapes, scene_kinds, scene_rows, world, i: int, j: int, out) -> None:  # type: ignore[no-untyped-def]
    """out[0] <- the distance of shapes i and j as :func:`_exact` gives it; the points and the
    normal only for pairs other than two capsules or spheres (or one and a plane)."""
    if not _value_below(shapes, scene_kinds, scene_rows, world, i, j, out, math.inf):
        _exact(shapes, scene_kinds, scene_rows, world, i, j, out)


@nb.njit(cache=True, inline="always")
def _value_below(shapes, scene_kinds, scene_rows, world, i: int, j: int, out, limit: float) -> bool:  # type: ignore[no-untyped-def]
    """out[0] <- the distance of two capsules or spheres, or of one and a plane, as :func:`_exact`
    gives it, except that for two capsules or spheres whose plain distance is already at least
    ``limit`` the flat-end bounds (which only raise it) are not computed: out[0] is then a lower
    bound of the distance, at least ``limit``. False, with nothing written, for the other pairs:
    the caller computes their answer (:func:`_exact`; it is not inlined here, so that each
    caller holds one copy of it)."""
    S = shapes.kinds.shape[0]
    ki = shapes.kinds[i]
    if j < S:
        kj = shapes.kinds[j]
        gj = world[j]
    else:
        kj = scene_kinds[j - S]
        gj = scene_rows[j - S]
    gi = world[i]
    if ki < BOX and kj < BOX:
        d = capsule_value(gi, gj)
        if d >= limit:
            out[0] = d
            return True
        if ki == CAPSULE and gi[CLIPPED] == 1.0:
            d = max(d, clip_value(gi, kj, gj))
        if j < S and kj == CAPSULE and gj[CLIPPED] == 1.0:
            d = max(d, clip_value(gj, ki, gi))
        out[0] = d
        return True
    if ki < BOX and kj == PLANE:  # a plane has no flat-end bound: the lower end point's height - r
        px, py, pz, nx, ny, nz = gj[0], gj[1], gj[2], gj[3], gj[4], gj[5]
        sa = nx * (gi[0] - px) + ny * (gi[1] - py) + nz * (gi[2] - pz)
        sb = nx * (gi[3] - px) + ny * (gi[4] - py) + nz * (gi[5] - pz)
        out[0] = min(sa, sb) - gi[6]
        return True
    return False


@nb.njit(cache=True, inline="always")
def _bound(shapes, scene_kinds, scene_rows, world, i: int, j: int) -> float:  # type: ignore[no-untyped-def]
    S = shapes.kinds.shape[0]
    if j < S:
        return sphere_bound(shapes.kinds[i], world[i], shapes.kinds[j], world[j])
    return sphere_bound(shapes.kinds[i], world[i], scene_kinds[j - S], scene_rows[j - S])


@nb.njit(cache=True, inline="always")
def _answer(shapes, scene_kinds, scene_rows, world, i: int, j: int, out, cutoff: float) -> None:  # type: ignore[no-untyped-def]
    """out <- the distance of shapes i and j, and their points and normal when it is below
    ``cutoff`` (inf: always; a pair that :func:`_value_below` does not take gets them always)."""
    if cutoff < math.inf and _value_below(shapes, scene_kinds, scene_rows, world, i, j, out, math.inf) \
            and out[0] >= cutoff:
        return
    _exact(shapes, scene_kinds, scene_rows, world, i, j, out)


@_uncounted
def _shape_pairs(shapes, scene_kinds, scene_rows, table, world, pair, group, cutoff: float) -> None:  # type: ignore[no-untyped-def]
    """The pair answers and the group minima from the placed shapes ``world``.

    A group's shape pairs sit in one run of the table. In a run of several, each pair's
    bounding-sphere bound (:func:`dlsik.model._collision_bounds.sphere_bound`) goes into its
    slot first; the pair of the least bound is computed, then every other pair whose bound is
    below ``max(cutoff, the group's smallest distance so far)``. A pair left out keeps its bound
    in ``pair[p, 0]`` (a lower bound of its distance, at least that maximum; its points are
    stale), so the group minima are exact whatever the cutoff, and with ``cutoff`` the servo's
    influence distance, every pair closer than it is computed. A computed pair at ``cutoff`` or
    beyond gets its distance only (:func:`_answer`).
    """
    for g in range(group.shape[0]):
        group[g] = math.inf
    if cutoff == -math.inf:
        _group_minima(shapes, scene_kinds, scene_rows, table, world, pair, group)
        return
    P = table.pairs.shape[0]
    p = 0
    while p < P:
        g = table.group[p]
        q = p + 1
        while q < P and table.group[q] == g:
            q += 1
        best = p  # a run of one: its pair, no bound computed
        if q - p > 1:
            low = math.inf
            for k in range(p, q):
                lb = _bound(shapes, scene_kinds, scene_rows, world, table.pairs[k, 0], table.pairs[k, 1])
                pair[k, 0] = lb
                if lb < low:
                    low = lb
                    best = k
        # the pair of least bound first (t = -1), then the others below max(cutoff, group minimum):
        # one call site of _answer, whose body is inlined (each copy costs compile time)
        for t in range(-1, q - p):
            k = best if t < 0 else p + t
            if t >= 0 and (k == best or pair[k, 0] >= max(cutoff, group[g])):
                continue
            _answer(shapes, scene_kinds, scene_rows, world, table.pairs[k, 0], table.pairs[k, 1], pair[k], cutoff)
            group[g] = min(group[g], pair[k, 0])
        p = q


@_uncounted
def _group_minima(shapes, scene_kinds, scene_rows, table, world, pair, group) -> None:  # type: ignore[no-untyped-def]
    """:func:`_shape_pairs` without a cutoff, for the group minima alone: in a run, the pairs
    in the order of their bounds, until the next bound is at least the smallest distance; the
    distances by :func:`_value_below` with that smallest distance as the limit (a pair's flat
    ends only when they can matter; the pair slots are scratch: their contents are not answers)."""
    P = table.pairs.shape[0]
    p = 0
    while p < P:
        g = table.group[p]
        q = p + 1
        while q < P and table.group[q] == g:
            q += 1
        # a run of one is a run whose one pair has the bound -inf: computed, with no limit
        for k in range(p, q):
            pair[k, 0] = (_bound(shapes, scene_kinds, scene_rows, world, table.pairs[k, 0], table.pairs[k, 1])
                          if q - p > 1 else -math.inf)
        gmin = math.inf
        while True:  # the pair of least bound next, until no bound is below the smallest distance
            best = p
            for k in range(p + 1, q):
                if pair[k, 0] < pair[best, 0]:
                    best = k
            if pair[best, 0] >= gmin:
                break
            i, j = table.pairs[best, 0], table.pairs[best, 1]
            if not _value_below(shapes, scene_kinds, scene_rows, world, i, j, pair[best], gmin):
                _exact(shapes, scene_kinds, scene_rows, world, i, j, pair[best])
            gmin = min(gmin, pair[best, 0])
            pair[best, 0] = math.inf
        group[g] = min(group[g], gmin)
        p = q


@_uncounted
def tree_body_frames(P, q, frames) -> bool:  # type: ignore[no-untyped-def]
    """frames[k] (4, 4) <- body k's frame of the packed tree P (:mod:`dlsik.model._tree_kernels`):
    joint k-1's frame after its motion (frames[0] = I; rows 3 left as they are). False when q
    is not finite."""
    for r in range(3):
        for c in range(4):
            frames[0, r, c] = 1.0 if r == c else 0.0
    return joint_frames(tree_view(P), q, frames[1:, :3, :])


@_uncounted
def tree_distances_cut(P, q, shapes, scene_kinds, scene_rows, table, frames, world, pair, group,  # type: ignore[no-untyped-def]
                       cutoff: float) -> bool:
    """:func:`_distances_cut` for a kinematic tree given as its packed array P."""
    if not tree_body_frames(P, q, frames):
        return False
    place_shapes(shapes, frames, world)
    _shape_pairs(shapes, scene_kinds, scene_rows, table, world, pair, group, cutoff)
    return True


@_uncounted
def tree_distances(P, q, ci, cf, scene_kinds, scene_rows, st) -> bool:  # type: ignore[no-untyped-def]
    """:func:`distances` for a kinematic tree given as its packed array P."""
    shapes, table = unpack_state(ci, cf)
    work = unpack_work(st, ci, int(P[0, 3, 2]))
    return tree_distances_cut(P, q, shapes, scene_kinds, scene_rows, table, work.frames, work.world, work.pair,
                              work.group, math.inf)


@_uncounted
def tree_group_minima(P, q, ci, cf, scene_kinds, scene_rows, st) -> bool:  # type: ignore[no-untyped-def]
    """:func:`group_minima` for a kinematic tree."""
    shapes, table = unpack_state(ci, cf)
    work = unpack_work(st, ci, int(P[0, 3, 2]))
    return tree_distances_cut(P, q, shapes, scene_kinds, scene_rows, table, work.frames, work.world, work.pair,
                              work.group, -math.inf)


@nb.njit(cache=True)
def _tree_batch_rows(P, Q, ci, cf, scene_kinds, scene_rows, D, lo: int, hi: int) -> None:  # type: ignore[no-untyped-def]
    S, Pn, G = ci[0], ci[1], ci[2]
    n = int(P[0, 3, 2])
    st = np.zeros((n + 1) * 16 + S * 16 + Pn * OUT_WIDTH + G)
    st[: (n + 1) * 16].reshape((n + 1, 4, 4))[:, 3, 3] = 1.0
    for b in range(lo, hi):
        tree_group_minima(P, Q[b], ci, cf, scene_kinds, scene_rows, st)
        for g in range(G):
            D[b, g] = st[st.shape[0] - G + g]


@nb.njit(cache=True, parallel=True)
def tree_distances_batch(P, Q, ci, cf, scene_kinds, scene_rows, D) -> None:  # type: ignore[no-untyped-def]
    """:func:`distances_batch` for a kinematic tree."""
    B = Q.shape[0]
    blocks = min(B, BLOCKS)
    for blk in nb.prange(blocks):
        _tree_batch_rows(P, Q, ci, cf, scene_kinds, scene_rows, D, blk * B // blocks, (blk + 1) * B // blocks)


@nb.njit(cache=True)
def _batch_rows(F, jtype, Q, ci, cf, scene_kinds, scene_rows, D, lo: int, hi: int) -> None:  # type: ignore[no-untyped-def]
    """Rows lo..hi-1 of :func:`distances_batch`, with their own work array."""
    shapes, table = unpack_state(ci, cf)
    S, P, G = ci[0], ci[1], ci[2]
    n = jtype.shape[0]
    st = np.zeros((n + 1) * 16 + S * 16 + P * OUT_WIDTH + G)
    work = unpack_work(st, ci, n)
    for b in range(lo, hi):
        _distances_cut(F, jtype, Q[b], shapes, scene_kinds, scene_rows, table, work.frames, work.world, work.pair,
                       work.group, -math.inf)
        for g in range(G):
            D[b, g] = work.group[g]


@nb.njit(cache=True, parallel=True)
def distances_batch(F, jtype, Q, ci, cf, scene_kinds, scene_rows, D) -> None:  # type: ignore[no-untyped-def]
    """Q (B, n) finite -> D (B, G): the smallest distance per group, over all cores (one
    work array per block of rows)."""
    B = Q.shape[0]
    blocks = min(B, BLOCKS)
    for blk in nb.prange(blocks):
        _batch_rows(F, jtype, Q, ci, cf, scene_kinds, scene_rows, D, blk * B // blocks, (blk + 1) * B // blocks)


@_uncounted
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
