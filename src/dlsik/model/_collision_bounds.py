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

**Pre-test.** Each placed shape has a bounding sphere (a capsule: centre (a + b) / 2, radius
r + |b - a| / 2; a box: its centre, the half diagonal; a plane: none), and a shape pair's
distance is at least ``|c_i - c_j| - R_i - R_j``.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik.geometry._layout import BOX, PLANE

__all__ = ["CLIPPED", "bound_sphere", "sphere_bound", "clip_bounds"]

CLIPPED = 7  # the row entry flagging flat ends


@nb.njit(cache=True, inline="always")
def bound_sphere(kind: int, g):  # type: ignore[no-untyped-def]
    """(cx, cy, cz, R) of a placed row; R = inf for a plane."""
    if kind == BOX:
        return g[9], g[10], g[11], math.sqrt(g[12] * g[12] + g[13] * g[13] + g[14] * g[14])
    if kind == PLANE:
        return 0.0, 0.0, 0.0, math.inf
    dx, dy, dz = g[3] - g[0], g[4] - g[1], g[5] - g[2]
    return (0.5 * (g[0] + g[3]), 0.5 * (g[1] + g[4]), 0.5 * (g[2] + g[5]),
            g[6] + 0.5 * math.sqrt(dx * dx + dy * dy + dz * dz))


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
