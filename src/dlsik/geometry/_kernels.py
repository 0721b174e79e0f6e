"""The compiled distance of any two shapes in the row layout of :mod:`dlsik.geometry._layout`.

:func:`pair_distance` dispatches on the two kinds; the pair functions below each take one
ordered kind pair (sphere/capsule, then box, then plane) and write the answer already
flipped when the caller's order is the other one. Boxes are handled in their own frame (the
other shape is carried into it, the answer carried back). Every answer obeys
``p_b - p_a = d n`` with ``|n| = 1``.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik.geometry._boxes import box_box, point_aabb, segment_aabb
from dlsik.geometry._layout import BOX, PLANE
from dlsik.geometry._segments import swept_pair
from dlsik.geometry._vec import add, axpy, dot, load3, mat_t_vec, mat_vec, scale, sub

__all__ = ["pair_distance", "pairs_distance", "ANTIPARALLEL"]

ANTIPARALLEL = 1e-12  # two planes are opposite when n_a . n_b <= -1 + ANTIPARALLEL


@nb.njit(cache=True, inline="always")
def _write(out, d, pa, pb, n, flip):  # type: ignore[no-untyped-def]
    """out <- (d, pa, pb, n), or (d, pb, pa, -n) when ``flip``."""
    if flip:
        pa, pb, n = pb, pa, scale(-1.0, n)
    out[0] = d
    out[1], out[2], out[3] = pa[0], pa[1], pa[2]
    out[4], out[5], out[6] = pb[0], pb[1], pb[2]
    out[7], out[8], out[9] = n[0], n[1], n[2]


@nb.njit(cache=True)
def _box_swept(gb, gs, out, flip):  # type: ignore[no-untyped-def]
    """Box row gb against sphere/capsule row gs."""
    c = load3(gb, 9)
    h = load3(gb, 12)
    a = mat_t_vec(gb, sub(load3(gs, 0), c))
    b = mat_t_vec(gb, sub(load3(gs, 3), c))
    r = gs[6]
    if a == b:
        d, pa, n = point_aabb(a, h)
        pb = a
    else:
        d, pa, pb, n = segment_aabb(a, b, h)
    nw = mat_vec(gb, n)
    _write(out, d - r, add(mat_vec(gb, pa), c), axpy(-r, nw, add(mat_vec(gb, pb), c)), nw, flip)


@nb.njit(cache=True)
def _box_box(g1, g2, out):  # type: ignore[no-untyped-def]
    c1 = load3(g1, 9)
    c = mat_t_vec(g1, sub(load3(g2, 9), c1))
    axes = (mat_t_vec(g1, (g2[0], g2[3], g2[6])), mat_t_vec(g1, (g2[1], g2[4], g2[7])),
            mat_t_vec(g1, (g2[2], g2[5], g2[8])))
    d, pa, pb, n = box_box(c, axes, load3(g1, 12), load3(g2, 12))
    _write(out, d, add(mat_vec(g1, pa), c1), add(mat_vec(g1, pb), c1), mat_vec(g1, n), False)


@nb.njit(cache=True)
def _plane_swept(gp, gs, out, flip):  # type: ignore[no-untyped-def]
    """Half-space row gp against sphere/capsule row gs: the lower end point (the middle when
    both are level) minus the radius."""
    p = load3(gp, 0)
    n = load3(gp, 3)
    a = load3(gs, 0)
    b = load3(gs, 3)
    sa = dot(n, sub(a, p))
    sb = dot(n, sub(b, p))
    if sa == sb:
        x, s = scale(0.5, add(a, b)), sa
    elif sa < sb:
        x, s = a, sa
    else:
        x, s = b, sb
    r = gs[6]
    d = s - r
    pb = axpy(-r, n, x)
    _write(out, d, axpy(-d, n, pb), pb, n, flip)


@nb.njit(cache=True)
def _plane_box(gp, gb, out, flip):  # type: ignore[no-untyped-def]
    """Half-space row gp against box row gb: the box's lowest point along the normal (a face
    or edge middle when a face or edge is level)."""
    p = load3(gp, 0)
    n = load3(gp, 3)
    x = load3(gb, 9)
    for i in range(3):
        u = (gb[i], gb[3 + i], gb[6 + i])
        k = dot(n, u)
        if k > 0.0:
            x = axpy(-gb[12 + i], u, x)
        elif k < 0.0:
            x = axpy(gb[12 + i], u, x)
    d = dot(n, sub(x, p))
    _write(out, d, axpy(-d, n, x), x, n, flip)


@nb.njit(cache=True)
def _plane_plane(g1, g2, out):  # type: ignore[no-untyped-def]
    """Two half-spaces: a gap only when their normals are opposite; -inf (unbounded overlap)
    otherwise, which the Python boundary refuses."""
    n1 = load3(g1, 3)
    n2 = load3(g2, 3)
    p2 = load3(g2, 0)
    if dot(n1, n2) > -1.0 + ANTIPARALLEL:
        _write(out, -math.inf, load3(g1, 0), p2, n1, False)
        return
    d = dot(n1, sub(p2, load3(g1, 0)))
    _write(out, d, axpy(-d, n1, p2), p2, n1, False)


@nb.njit(cache=True)
def pair_distance(ka: int, ga, kb: int, gb, out) -> None:  # type: ignore[no-untyped-def]
    """Signed distance, closest points and normal of shapes (ka, ga) and (kb, gb) into out (10,).

    ``ga``, ``gb``: rows (16,) of :mod:`dlsik.geometry._layout`; ``out``: ``[d, p_a (3),
    p_b (3), n (3)]`` with ``p_b - p_a = d n``, n the unit normal from a to b, d < 0 when they
    overlap (minus the penetration depth).
    """
    if ka < BOX and kb < BOX:
        swept_pair(load3(ga, 0), load3(ga, 3), ga[6], load3(gb, 0), load3(gb, 3), gb[6], out)
    elif ka == BOX and kb == BOX:
        _box_box(ga, gb, out)
    elif ka == PLANE and kb == PLANE:
        _plane_plane(ga, gb, out)
    elif ka == BOX and kb < BOX:
        _box_swept(ga, gb, out, False)
    elif kb == BOX and ka < BOX:
        _box_swept(gb, ga, out, True)
    elif ka == PLANE and kb < BOX:
        _plane_swept(ga, gb, out, False)
    elif kb == PLANE and ka < BOX:
        _plane_swept(gb, ga, out, True)
    elif ka == PLANE:
        _plane_box(ga, gb, out, False)
    else:
        _plane_box(gb, ga, out, True)


@nb.njit(cache=True)
def pairs_distance(kinds, rows, pairs, out) -> None:  # type: ignore[no-untyped-def]
    """Every listed pair: kinds (S,) int64, rows (S, 16), pairs (P, 2) int64 -> out (P, 10)."""
    for p in range(pairs.shape[0]):
        i = pairs[p, 0]
        j = pairs[p, 1]
        pair_distance(kinds[i], rows[i], kinds[j], rows[j], out[p])
