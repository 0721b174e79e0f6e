"""Closest points of two segments, and the sphere/capsule pair built on them (compiled).

Segments ``P(s) = p1 + s d1`` and ``Q(t) = p2 + t d2``, s, t in [0, 1]. The squared distance
``|P(s) - Q(t)|^2`` is a convex quadratic; with ``a = d1.d1``, ``e = d2.d2``, ``b = d1.d2``,
``c = d1.r``, ``f = d2.r``, ``r = p1 - p2``, its unconstrained minimum on the lines is
``s = (b f - c e) / (a e - b^2)``. The constrained minimum clamps s to [0, 1], takes the best t
for it, ``t = (b s + f) / e``, and if t must be clamped takes the best s for the clamped t
again (the minimum of a convex quadratic over a square lies on the edge the unconstrained
minimiser leaves through). Parallel segments (``a e - b^2 <= PARALLEL a e``) have a whole set
of closest pairs; s = 0 then picks one of them and the same two clamps give its partner.
A segment shorter than :data:`POINT` [m] is its start point.
"""

from __future__ import annotations

import numba as nb

from dlsik.geometry._vec import axpy, clamp01, cross, div, dot, norm, perpendicular, sub, unit_or

__all__ = ["POINT", "PARALLEL", "segment_params", "swept_pair"]

POINT = 1e-12  # [m]: shorter segments are points
PARALLEL = 1e-14  # relative size of a e - b^2 below which two segments count as parallel


@nb.njit(cache=True)
def segment_params(p1, d1, p2, d2):  # type: ignore[no-untyped-def]
    """(s, t) in [0, 1]^2 of a closest pair of the segments p1 + s d1 and p2 + t d2."""
    r = sub(p1, p2)
    a = dot(d1, d1)
    e = dot(d2, d2)
    f = dot(d2, r)
    tiny = POINT * POINT
    if a <= tiny and e <= tiny:
        return 0.0, 0.0
    if a <= tiny:
        return 0.0, clamp01(f / e)
    c = dot(d1, r)
    if e <= tiny:
        return clamp01(-c / a), 0.0
    b = dot(d1, d2)
    denom = a * e - b * b
    s = clamp01((b * f - c * e) / denom) if denom > PARALLEL * a * e else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t = 0.0
        s = clamp01(-c / a)
    elif t > 1.0:
        t = 1.0
        s = clamp01((b - c) / a)
    return s, t


@nb.njit(cache=True)
def swept_pair(a1, b1, r1, a2, b2, r2, out):  # type: ignore[no-untyped-def]
    """Two capsules (segment a-b swept by a sphere of radius r; a sphere when a = b).

    Writes ``out`` (10,): signed distance |c2 - c1| - r1 - r2 between the closest core
    points c1, c2, the surface points c1 + r1 n and c2 - r2 n, and the unit normal n from the
    first to the second. When the cores meet (c1 = c2) the normal is the segments' common
    perpendicular, or any perpendicular of the first, or +z.
    """
    d1 = sub(b1, a1)
    d2 = sub(b2, a2)
    s, t = segment_params(a1, d1, a2, d2)
    c1 = axpy(s, d1, a1)
    c2 = axpy(t, d2, a2)
    w = sub(c2, c1)
    dist = norm(w)
    if dist > 0.0:
        n = div(w, dist)
    else:
        n = unit_or(cross(d1, d2), perpendicular(d1 if norm(d1) > 0.0 else d2))
    p1 = axpy(r1, n, c1)
    p2 = axpy(-r2, n, c2)
    out[0] = dist - r1 - r2
    out[1], out[2], out[3] = p1[0], p1[1], p1[2]
    out[4], out[5], out[6] = p2[0], p2[1], p2[2]
    out[7], out[8], out[9] = n[0], n[1], n[2]


@nb.njit(cache=True, inline="always")
def segment_distance(p1, d1, p2, d2):  # type: ignore[no-untyped-def]
    """(distance, s, t) of the closest pair of two segments (for the box kernels)."""
    s, t = segment_params(p1, d1, p2, d2)
    return norm(sub(axpy(t, d2, p2), axpy(s, d1, p1))), s, t
