"""Cheap bounds that make the robot's pair distances tighter (flat ends) and cheaper (pre-test).

**Flat ends.** A fitted capsule may carry two flat ends (a capsule clipped by the planes normal
to its axis through its part's extreme points): its placed row (16,) holds, after the capsule's
``a, b, r`` in ``[0:7]``, ``[7] = 1`` and in ``[8]``, ``[9]`` the distances e_a, e_b in [0, r]
from a and b to the planes (``u . (x - a) >= -e_a`` and ``u . (x - b) <= e_b``, u the unit axis
a -> b). Rows of plain shapes have ``[7] = 0``. The part lies in the capsule and between the
planes, so for any shape X, ``sd(part, X) >= max(sd(capsule, X), sd(H, X))`` over the two
half-spaces H (a superset's signed distance is never larger, overlap or not), and
``sd(H, X) = s - h_X(n)`` for ``H = {n . x >= s}``, h_X the support function of X (capsule:
``max(n . a, n . b) + r``; box: ``n . c + sum_k |n . R_k| h_k``; a plane: no bound). The bound
that wins gives the answer's closest points (X's support point and its projection on the
plane) and normal (the plane's, pointing at X), so the servo's damper row
(:func:`dlsik.model._collision_kernels.distance_gradient`) constrains exactly that bound.

**A sphere or a capsule against flat ends** gets a third bound, from the distance of a point
to the clipped capsule C itself (the capsule between its two planes) (:func:`clipped_point`; the part lies in
C). C is a solid of revolution about the axis, so a point's closest point of C lies in the
point's half-plane through the axis, on C's outline there: the side line, a cap's arc, a flat
end's chord, or the rim where the arc meets the chord; only the rim is new (on the others the
capsule's or the plane's bound is the distance already), so only a point off the rim gets this
bound. For a sphere, the largest of the three bounds is then its distance to C, exact;
for a capsule, the tangent of the convex distance along its segment at the closest point of
the two plain segments (:func:`clipped_capsule`), exact when that point is where the distance is
least. Where the first two bounds leave the caps' bulge beyond the rim of a flat end (a ball or
a link diagonally off the rim of a motor housing), this one follows the rim.

**Pre-test.** Each placed shape has a bounding sphere (a capsule: centre (a + b) / 2, radius
r + |b - a| / 2; a box: its centre, the half diagonal; a plane: none), and a shape pair's
distance is at least ``|c_i - c_j| - R_i - R_j``. The radius does not change when the shape
moves: the robot's rows keep it in ``[15]`` (:data:`BOUND`, unused by every kind; 0 in the rows
of plain shapes, whose radius is then computed).
"""

from __future__ import annotations

import math

import numba as nb

from dlsik.geometry._layout import BOX, CAPSULE, PLANE, SPHERE
from dlsik.geometry._segments import PARALLEL, POINT

__all__ = ["CLIPPED", "BOUND", "bound_radius", "bound_sphere", "sphere_bound", "clip_bounds", "clip_value", "capsule_value",
           "clipped_point", "clipped_capsule", "segment_params"]

CLIPPED = 7  # the row entry flagging flat ends
BOUND = 15  # the row entry holding the bounding sphere's radius (0: not stored)


def bound_radius(kind: int, row) -> float:  # type: ignore[no-untyped-def]
    """The bounding sphere's radius of a row (inf for a plane), for :data:`BOUND`."""
    if kind == BOX:
        return math.sqrt(row[12] ** 2 + row[13] ** 2 + row[14] ** 2)
    if kind == PLANE:
        return math.inf
    return row[6] + 0.5 * math.sqrt((row[3] - row[0]) ** 2 + (row[4] - row[1]) ** 2 + (row[5] - row[2]) ** 2)


@nb.njit(cache=True, inline="always")
def bound_sphere(kind: int, g):  # type: ignore[no-untyped-def]
    """(cx, cy, cz, R) of a placed row; R = inf for a plane."""
    if kind == PLANE:
        return 0.0, 0.0, 0.0, math.inf
    R = g[BOUND]
    if kind == BOX:
        if R == 0.0:
            R = math.sqrt(g[12] * g[12] + g[13] * g[13] + g[14] * g[14])
        return g[9], g[10], g[11], R
    if R == 0.0:
        dx, dy, dz = g[3] - g[0], g[4] - g[1], g[5] - g[2]
        R = g[6] + 0.5 * math.sqrt(dx * dx + dy * dy + dz * dz)
    return 0.5 * (g[0] + g[3]), 0.5 * (g[1] + g[4]), 0.5 * (g[2] + g[5]), R


@nb.njit(cache=True, inline="always")
def sphere_bound(ki: int, gi, kj: int, gj) -> float:  # type: ignore[no-untyped-def]
    """A lower bound of the two placed shapes' signed distance (-inf with a plane)."""
    xi, yi, zi, ri = bound_sphere(ki, gi)
    xj, yj, zj, rj = bound_sphere(kj, gj)
    if ri == math.inf or rj == math.inf:
        return -math.inf
    dx, dy, dz = xi - xj, yi - yj, zi - zj
    return math.sqrt(dx * dx + dy * dy + dz * dz) - ri - rj


@nb.njit(cache=True, inline="always")
def _support(kind: int, g, nx: float, ny: float, nz: float):  # type: ignore[no-untyped-def]
    """(h, px, py, pz): the support value of a placed row in direction n and a point reaching it
    (h = inf for a plane: it has no bound)."""
    if kind == PLANE:
        return math.inf, 0.0, 0.0, 0.0
    if kind == BOX:
        px, py, pz = g[9], g[10], g[11]
        h = nx * px + ny * py + nz * pz
        for k in range(3):
            ax, ay, az = g[k], g[3 + k], g[6 + k]
            s = nx * ax + ny * ay + nz * az
            w = g[12 + k] if s >= 0.0 else -g[12 + k]
            h += w * s
            px += w * ax
            py += w * ay
            pz += w * az
        return h, px, py, pz
    ta = nx * g[0] + ny * g[1] + nz * g[2]
    tb = nx * g[3] + ny * g[4] + nz * g[5]
    o = 0 if ta >= tb else 3
    r = g[6]
    return max(ta, tb) + r, g[o] + r * nx, g[o + 1] + r * ny, g[o + 2] + r * nz


@nb.njit(cache=True)
def clip_bounds(gi, kj: int, gj, out, flip: bool) -> None:  # type: ignore[no-untyped-def]
    """Raise ``out`` (the answer of the pair (i, j), or (j, i) when ``flip``) to the flat-end
    bound of the clipped capsule ``gi`` against the shape ``(kj, gj)`` when that is larger."""
    ux, uy, uz = gi[3] - gi[0], gi[4] - gi[1], gi[5] - gi[2]
    L = math.sqrt(ux * ux + uy * uy + uz * uz)
    if L == 0.0:
        return
    ux, uy, uz = ux / L, uy / L, uz / L
    for end in range(2):
        # the part lies in {n . x >= s}: n = u, s = u . a - e_a; or n = -u, s = -(u . b + e_b)
        sign = 1.0 if end == 0 else -1.0
        o = 0 if end == 0 else 3
        nx, ny, nz = sign * ux, sign * uy, sign * uz
        s = nx * gi[o] + ny * gi[o + 1] + nz * gi[o + 2] - gi[8 + end]
        h, px, py, pz = _support(kj, gj, nx, ny, nz)  # X's point reaching furthest along n
        if h == math.inf:
            return
        d = s - h
        if d <= out[0]:
            continue
        # X's point p, its projection on the plane q = p + d n; normal from the part to X: -n
        qx, qy, qz = px + d * nx, py + d * ny, pz + d * nz
        out[0] = d
        if flip:  # a = X, b = the part: normal n
            out[1], out[2], out[3] = px, py, pz
            out[4], out[5], out[6] = qx, qy, qz
            out[7], out[8], out[9] = nx, ny, nz
        else:
            out[1], out[2], out[3] = qx, qy, qz
            out[4], out[5], out[6] = px, py, pz
            out[7], out[8], out[9] = -nx, -ny, -nz
    if kj == SPHERE or kj == CAPSULE:
        d, nx, ny, nz, sx, sy, sz = clipped_capsule(gi, gj)
        if d <= out[0]:
            return
        # X's point s (its support towards the part), the part's side s - d n; normal n: part -> X
        qx, qy, qz = sx - d * nx, sy - d * ny, sz - d * nz
        out[0] = d
        if flip:  # a = X, b = the part
            out[1], out[2], out[3] = sx, sy, sz
            out[4], out[5], out[6] = qx, qy, qz
            out[7], out[8], out[9] = -nx, -ny, -nz
        else:
            out[1], out[2], out[3] = qx, qy, qz
            out[4], out[5], out[6] = sx, sy, sz
            out[7], out[8], out[9] = nx, ny, nz


@nb.njit(cache=True, inline="always")
def clipped_capsule(gi, gj):  # type: ignore[no-untyped-def]
    """(d, nx, ny, nz, sx, sy, sz): a lower bound d of the signed distance from the clipped
    capsule ``gi`` (C, see :func:`clipped_point`) to the sphere or capsule ``gj`` (segment
    x(t) = a_j + t (b_j - a_j), radius r_j), the unit normal n from C towards it and the point
    s of ``gj`` facing C; d = -inf (no new bound) when C's closest point to x(t*) is not a rim
    (:func:`clipped_point`) or x(t*) lies in C.

    f(t) = dist(x(t), C) is convex, so with t* from the closest points of the two plain
    segments (:func:`segment_params`), f(t*), the closest point p of C and the slope
    f'(t*) = n . (b_j - a_j), n = (x(t*) - p) / f(t*), the tangent bounds f below on [0, 1]:
    ``d = f(t*) + min(-t* f', (1 - t*) f') - r_j`` is at most the distance from C to the capsule,
    hence to the part inside C, and equals it when t* is where f is least (a sphere: always)."""
    ux, uy, uz = gi[3] - gi[0], gi[4] - gi[1], gi[5] - gi[2]
    L2 = ux * ux + uy * uy + uz * uz
    t0 = ux * (gj[0] - gi[0]) + uy * (gj[1] - gi[1]) + uz * (gj[2] - gi[2])
    t1 = ux * (gj[3] - gi[0]) + uy * (gj[4] - gi[1]) + uz * (gj[5] - gi[2])
    if 0.0 <= t0 <= L2 and 0.0 <= t1 <= L2:  # the whole segment beside the side: no rim is nearest
        return -math.inf, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    t = segment_params(gi, gj)[1]
    dx, dy, dz = gj[3] - gj[0], gj[4] - gj[1], gj[5] - gj[2]
    x, y, z = gj[0] + t * dx, gj[1] + t * dy, gj[2] + t * dz
    f, px, py, pz = clipped_point(gi, x, y, z)
    if f == -math.inf or f <= 0.0:
        return -math.inf, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    nx, ny, nz = (x - px) / f, (y - py) / f, (z - pz) / f
    slope = nx * dx + ny * dy + nz * dz
    rj = gj[6]
    d = f + min(-t * slope, (1.0 - t) * slope) - rj
    return d, nx, ny, nz, x - rj * nx, y - rj * ny, z - rj * nz


@nb.njit(cache=True, inline="always")
def clipped_point(gi, x: float, y: float, z: float):  # type: ignore[no-untyped-def]
    """(d, px, py, pz): the distance d from the point (x, y, z) to the clipped capsule ``gi``
    (its capsule a, b, r between the planes e_a before a and e_b beyond b) and the closest point
    p of it, when p is on the rim of a flat end; d = -inf otherwise (or when the capsule has no
    axis), since then the capsule's own distance or a flat end's plane gives d exactly.

    In the point's half-plane through the axis, with t = u . (x - a) along the axis and rho the
    distance from it, the outline of C is: the side rho = r for t in [0, L]; the arc of radius r
    about a from (0, r) down to (-e_a, h_a), h_a = sqrt(r^2 - e_a^2), then the chord t = -e_a,
    rho in [0, h_a]; the same beyond b. Beside the side, the closest point is the capsule's,
    (t, r); before a, it is the capsule's own closest point (the radial projection on the arc)
    when that lies within the arc (t there >= -e_a), else the point of the flat end nearest to
    it, (-e_a, min(rho, h_a)): C is convex, and its part before a lies in the disc of radius r
    about a and behind the plane t = -e_a. Only the last case with rho > h_a, the rim
    (-e_a, h_a), is not the capsule's or the plane's own closest point."""
    ax, ay, az = gi[0], gi[1], gi[2]
    ux, uy, uz = gi[3] - ax, gi[4] - ay, gi[5] - az
    L2 = ux * ux + uy * uy + uz * uz
    if L2 == 0.0:
        return -math.inf, 0.0, 0.0, 0.0
    dx, dy, dz = x - ax, y - ay, z - az
    tl = dx * ux + dy * uy + dz * uz  # t L
    if 0.0 <= tl <= L2:  # beside the side
        return -math.inf, 0.0, 0.0, 0.0
    inv = 1.0 / math.sqrt(L2)
    ux, uy, uz = ux * inv, uy * inv, uz * inv
    t = tl * inv
    r = gi[6]
    if t < 0.0:  # before a: s along -u from a
        s, e, tc = -t, gi[8], -gi[8]
    else:
        s, e, tc = t - L2 * inv, gi[9], L2 * inv + gi[9]
    wx, wy, wz = dx - t * ux, dy - t * uy, dz - t * uz
    rho2 = wx * wx + wy * wy + wz * wz
    h2 = max(r * r - e * e, 0.0)
    # the radial projection on the cap's sphere lies beyond the plane (r s / m > e) and the
    # point lies outside the rim's radius: the rim is the closest point
    if rho2 <= h2 or r * s <= e * math.sqrt(s * s + rho2):
        return -math.inf, 0.0, 0.0, 0.0
    k = math.sqrt(h2 / rho2)  # the rim's radius over rho
    px, py, pz = ax + tc * ux + k * wx, ay + tc * uy + k * wy, az + tc * uz + k * wz
    return math.sqrt((x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2), px, py, pz


@nb.njit(cache=True, inline="always")
def clip_value(gi, kj: int, gj) -> float:  # type: ignore[no-untyped-def]
    """The flat-end bound of :func:`clip_bounds`, its value only (-inf when it has none).

    Inlined, unlike :func:`clip_bounds`: as a call it made ``robot.distances``' kernel 3 to 5 %
    slower on the Panda (benchmarks/distances.py's loop, the two forms in one process), even
    where no capsule is clipped; its copies cost compile time instead (one per side in each
    inlined copy of :func:`dlsik.model._collision_kernels._value_below`)."""
    ux, uy, uz = gi[3] - gi[0], gi[4] - gi[1], gi[5] - gi[2]
    L = math.sqrt(ux * ux + uy * uy + uz * uz)
    if L == 0.0 or kj == PLANE:
        return -math.inf
    ux, uy, uz = ux / L, uy / L, uz / L
    best = -math.inf
    for end in range(2):
        sign = 1.0 if end == 0 else -1.0
        o = 0 if end == 0 else 3
        nx, ny, nz = sign * ux, sign * uy, sign * uz
        s = nx * gi[o] + ny * gi[o + 1] + nz * gi[o + 2] - gi[8 + end]
        h = _support(kj, gj, nx, ny, nz)[0]
        best = max(best, s - h)
    if kj == SPHERE or kj == CAPSULE:
        best = max(best, clipped_capsule(gi, gj)[0])
    return best


@nb.njit(cache=True, inline="always")
def segment_params(g1, g2):  # type: ignore[no-untyped-def]
    """(s, t) in [0, 1]^2: the closest points ``a1 + s (b1 - a1)`` and ``a2 + t (b2 - a2)`` of
    the two rows' segments (the clamps of :func:`dlsik.geometry._segments`)."""
    d1x, d1y, d1z = g1[3] - g1[0], g1[4] - g1[1], g1[5] - g1[2]
    d2x, d2y, d2z = g2[3] - g2[0], g2[4] - g2[1], g2[5] - g2[2]
    rx, ry, rz = g1[0] - g2[0], g1[1] - g2[1], g1[2] - g2[2]
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    tiny = POINT * POINT
    s = 0.0
    t = 0.0
    if a <= tiny and e <= tiny:
        pass
    elif a <= tiny:
        t = min(max(f / e, 0.0), 1.0)
    else:
        c = d1x * rx + d1y * ry + d1z * rz
        if e <= tiny:
            s = min(max(-c / a, 0.0), 1.0)
        else:
            b = d1x * d2x + d1y * d2y + d1z * d2z
            denom = a * e - b * b
            s = min(max((b * f - c * e) / denom, 0.0), 1.0) if denom > PARALLEL * a * e else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = min(max(-c / a, 0.0), 1.0)
            elif t > 1.0:
                t = 1.0
                s = min(max((b - c) / a, 0.0), 1.0)
    return s, t


@nb.njit(cache=True, inline="always")
def capsule_value(g1, g2) -> float:  # type: ignore[no-untyped-def]
    """Signed distance of two capsule or sphere rows (the value of swept_pair, nothing else)."""
    s, t = segment_params(g1, g2)
    wx = g1[0] - g2[0] + s * (g1[3] - g1[0]) - t * (g2[3] - g2[0])
    wy = g1[1] - g2[1] + s * (g1[4] - g1[1]) - t * (g2[4] - g2[1])
    wz = g1[2] - g2[2] + s * (g1[5] - g1[2]) - t * (g2[5] - g2[2])
    return math.sqrt(wx * wx + wy * wy + wz * wz) - g1[6] - g2[6]
