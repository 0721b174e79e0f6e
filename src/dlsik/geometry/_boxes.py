"""Distances involving boxes, in the box's own frame (compiled, no allocation).

Separated pairs: the closest points of two disjoint convex polytopes can be taken on a
vertex of one and a face of the other, or on an edge of each (when the closest features are
parallel, sliding along them reaches such a pair). So a segment against a box is exact from
its two end points against the box and the box edges against the segment (only the edges
whose two slabs the segment reaches: the others cannot hold the closest box point); a box
against a box from the sixteen vertices against the other box and the 144 edge pairs.

Overlapping pairs: the penetration depth (the shortest translation that separates them) is
the distance from the origin to the boundary of their Minkowski difference, a zonotope whose
face normals are the cross products of pairs of its generators: the box axes and the segment
direction (3 + 3 axes for a segment, 3 + 3 + 9 for two boxes). The separating-axis test over
exactly these axes gives the largest signed gap ``g``: ``g > 0`` proves separation, and for
overlapping pairs ``-g`` is the depth along that axis n. The witness points come from moving
the second shape by ``-g n`` (they then touch) and taking the touching pair back.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik.geometry._segments import segment_distance
from dlsik.geometry._vec import add, axpy, cross, div, dot, norm, scale, sub

__all__ = ["point_aabb", "segment_aabb", "box_box"]

_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
_DEGENERATE = 1e-12  # |u x v| below this (for unit u, v): no separating axis of its own


@nb.njit(cache=True)
def point_aabb(p, h):  # type: ignore[no-untyped-def]
    """(signed distance, surface point q, outward unit normal n) of p to the box |x_i| <= h_i.

    Outside: q is p clamped to the box, n = (p - q) / |p - q|. Inside or on the surface: q is
    the nearest face point, n that face's normal, the distance minus the depth.
    """
    inside = abs(p[0]) <= h[0] and abs(p[1]) <= h[1] and abs(p[2]) <= h[2]
    if not inside:  # (a gap too small to have a length counts as touching, below)
        q = (min(max(p[0], -h[0]), h[0]), min(max(p[1], -h[1]), h[1]), min(max(p[2], -h[2]), h[2]))
        w = sub(p, q)
        d = norm(w)
        if d > 0.0:
            return d, q, div(w, d)
    k = 0
    depth = h[0] - abs(p[0])
    for i in range(1, 3):
        di = h[i] - abs(p[i])
        if di < depth:
            depth = di
            k = i
    sign = 1.0 if p[k] >= 0.0 else -1.0
    q = (sign * h[0] if k == 0 else p[0], sign * h[1] if k == 1 else p[1], sign * h[2] if k == 2 else p[2])
    return -depth, q, scale(sign, _AXES[k])


@nb.njit(cache=True, inline="always")
def _gap(u, center, h1, axes2, h2):  # type: ignore[no-untyped-def]
    """Signed gap along unit u between the box |x_i| <= h1_i and a box (center, axes2, h2)."""
    e1 = h1[0] * abs(u[0]) + h1[1] * abs(u[1]) + h1[2] * abs(u[2])
    e2 = h2[0] * abs(dot(u, axes2[0])) + h2[1] * abs(dot(u, axes2[1])) + h2[2] * abs(dot(u, axes2[2]))
    s = dot(u, center)
    return abs(s) - e1 - e2, (u if s >= 0.0 else scale(-1.0, u))


@nb.njit(cache=True)
def _sat(center, h1, axes2, h2, cross_with):  # type: ignore[no-untyped-def]
    """Largest gap and its axis (from box 1 to shape 2) over the box axes, the axes2 and the
    cross products of the box axes with the ``cross_with`` directions (an axis that is no face
    normal of the Minkowski difference only repeats a gap that is no larger than the true one)."""
    best, n = _gap(_AXES[0], center, h1, axes2, h2)
    for i in range(1, 3):
        g, m = _gap(_AXES[i], center, h1, axes2, h2)
        if g > best:
            best, n = g, m
    for j in range(3):
        g, m = _gap(axes2[j], center, h1, axes2, h2)
        if g > best:
            best, n = g, m
    for j in range(3):
        w = cross_with[j]
        if norm(w) == 0.0:
            continue
        for i in range(3):
            u = cross(_AXES[i], w)
            lu = norm(u)
            if lu > _DEGENERATE * norm(w):
                g, m = _gap(div(u, lu), center, h1, axes2, h2)
                if g > best:
                    best, n = g, m
    return best, n


@nb.njit(cache=True)
def _segment_features(a, d, h):  # type: ignore[no-untyped-def]
    """Closest pair (distance, box point, segment point) of a segment a + s d outside |x| <= h.

    An edge along axis i at the corner (s_j h_j, s_k h_k) can hold the closest box point only
    if the segment reaches both slabs beyond it (s_j x_j >= h_j and s_k x_k >= h_k somewhere:
    the box point nearest a point p is p clamped to the box, on that edge only then); the
    other edges are not visited (mostly 1 to 4 of the 12 remain)."""
    best, q, _ = point_aabb(a, h)
    pa, pb = q, a
    b = add(a, d)
    db, qb, _ = point_aabb(b, h)
    if db < best:
        best, pa, pb = db, qb, b
    best = max(best, 0.0)
    for i in range(3):
        j = (i + 1) % 3
        k = (i + 2) % 3
        for sj in (-1.0, 1.0):
            if max(sj * a[j], sj * b[j]) < h[j]:
                continue
            for sk in (-1.0, 1.0):
                if max(sk * a[k], sk * b[k]) < h[k]:
                    continue
                start = axpy(-h[i], _AXES[i], axpy(sj * h[j], _AXES[j], scale(sk * h[k], _AXES[k])))
                edge = scale(2.0 * h[i], _AXES[i])
                dist, s, t = segment_distance(start, edge, a, d)
                if dist < best:
                    best, pa, pb = dist, axpy(s, edge, start), axpy(t, d, a)
    return best, pa, pb


@nb.njit(cache=True, inline="always")
def _misses(a, d, h) -> bool:  # type: ignore[no-untyped-def]
    """Whether the segment a + t d (0 <= t <= 1) misses the closed box |x_i| <= h_i (the
    parameter interval of each slab, intersected: empty, or a segment outside a slab it runs along)."""
    t0, t1 = 0.0, 1.0
    for i in range(3):
        if d[i] == 0.0:
            if abs(a[i]) > h[i]:
                return True
            continue
        u = (-h[i] - a[i]) / d[i]
        v = (h[i] - a[i]) / d[i]
        if u > v:
            u, v = v, u
        t0 = max(t0, u)
        t1 = min(t1, v)
        if t0 > t1:
            return True
    return False


@nb.njit(cache=True)
def segment_aabb(a, b, h):  # type: ignore[no-untyped-def]
    """Segment a-b against the box |x_i| <= h_i, in the box frame.

    Returns (signed distance, point on the box, point on the segment, unit normal box -> segment).
    A segment that misses the box (:func:`_misses`) is measured by its features alone; the
    separating-axis test is for those that reach it (their depth and axis).
    """
    d = sub(b, a)
    if _misses(a, d, h):
        dist, pa, pb = _segment_features(a, d, h)
        w = sub(pb, pa)
        lw = norm(w)
        if lw > 0.0:
            return dist, pa, pb, div(w, lw)
    mid = scale(0.5, add(a, b))
    zero = (0.0, 0.0, 0.0)
    ld = norm(d)  # the segment as a box of one axis: d / |d| with half length |d| / 2
    seg_axes = (div(d, ld) if ld > 0.0 else _AXES[0], _AXES[1], _AXES[2])
    half = (0.5 * ld, 0.0, 0.0)
    gap, n = _sat(mid, h, seg_axes, half, (d, zero, zero))
    if gap > 0.0:
        dist, pa, pb = _segment_features(a, d, h)
        w = sub(pb, pa)
        lw = norm(w)
        return dist, pa, pb, (div(w, lw) if lw > 0.0 else n)
    shift = scale(-gap, n)  # move the segment out by the depth: they touch
    _, pa, pb = _segment_features(add(a, shift), d, h)
    return gap, pa, sub(pb, shift), n


@nb.njit(cache=True)
def _box_features(c, axes, h1, h2):  # type: ignore[no-untyped-def]
    """Closest pair (distance, point on box 1, point on box 2) of box 1 = |x| <= h1 and a
    disjoint box 2 (centre c, unit axes, half sides h2)."""
    best = math.inf
    pa = pb = c
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            for sz in (-1.0, 1.0):
                v = axpy(sx * h2[0], axes[0], axpy(sy * h2[1], axes[1], axpy(sz * h2[2], axes[2], c)))
                dv, q, _ = point_aabb(v, h1)
                if dv < best:
                    best, pa, pb = dv, q, v
                w = (sx * h1[0], sy * h1[1], sz * h1[2])
                r = sub(w, c)
                dw, ql, _ = point_aabb((dot(r, axes[0]), dot(r, axes[1]), dot(r, axes[2])), h2)
                if dw < best:
                    best, pa = dw, w
                    pb = axpy(ql[0], axes[0], axpy(ql[1], axes[1], axpy(ql[2], axes[2], c)))
    best = max(best, 0.0)
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        for sj in (-1.0, 1.0):
            for sk in (-1.0, 1.0):
                s1 = axpy(-h1[i], _AXES[i], axpy(sj * h1[j], _AXES[j], scale(sk * h1[k], _AXES[k])))
                e1 = scale(2.0 * h1[i], _AXES[i])
                for i2 in range(3):
                    j2, k2 = (i2 + 1) % 3, (i2 + 2) % 3
                    for tj in (-1.0, 1.0):
                        for tk in (-1.0, 1.0):
                            s2 = axpy(-h2[i2], axes[i2], axpy(tj * h2[j2], axes[j2], axpy(tk * h2[k2], axes[k2], c)))
                            e2 = scale(2.0 * h2[i2], axes[i2])
                            dist, s, t = segment_distance(s1, e1, s2, e2)
                            if dist < best:
                                best, pa, pb = dist, axpy(s, e1, s1), axpy(t, e2, s2)
    return best, pa, pb


@nb.njit(cache=True)
def box_box(c, axes, h1, h2):  # type: ignore[no-untyped-def]
    """Box |x| <= h1 against a box (centre c, unit axes (3 tuples), half sides h2), in box 1's frame.

    Returns (signed distance, point on box 1, point on box 2, unit normal 1 -> 2).
    """
    gap, n = _sat(c, h1, axes, h2, axes)
    if gap > 0.0:
        dist, pa, pb = _box_features(c, axes, h1, h2)
        w = sub(pb, pa)
        lw = norm(w)
        return dist, pa, pb, (div(w, lw) if lw > 0.0 else n)
    shift = scale(-gap, n)
    _, pa, pb = _box_features(add(c, shift), axes, h1, h2)
    return gap, pa, sub(pb, shift), n
