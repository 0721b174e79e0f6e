"""Three-vectors as tuples of floats for the compiled geometry kernels (no allocation).

Every function is a numba kernel on ``(x, y, z)`` tuples; LLVM keeps them in registers.
"""

from __future__ import annotations

import math

import numba as nb

__all__ = ["div", "add", "sub", "scale", "dot", "cross", "norm", "axpy", "clamp01", "unit_or", "perpendicular",
           "load3", "store3", "mat_vec", "mat_t_vec"]

Vec = tuple[float, float, float]


@nb.njit(cache=True, inline="always")
def add(u: Vec, v: Vec) -> Vec:
    return (u[0] + v[0], u[1] + v[1], u[2] + v[2])


@nb.njit(cache=True, inline="always")
def sub(u: Vec, v: Vec) -> Vec:
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


@nb.njit(cache=True, inline="always")
def scale(s: float, u: Vec) -> Vec:
    return (s * u[0], s * u[1], s * u[2])


@nb.njit(cache=True, inline="always")
def axpy(s: float, u: Vec, v: Vec) -> Vec:
    """s u + v."""
    return (s * u[0] + v[0], s * u[1] + v[1], s * u[2] + v[2])


@nb.njit(cache=True, inline="always")
def dot(u: Vec, v: Vec) -> float:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@nb.njit(cache=True, inline="always")
def cross(u: Vec, v: Vec) -> Vec:
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


_SMALL = 1e-290  # below this squared length the plain formula may have lost digits to underflow


@nb.njit(cache=True, inline="always")
def norm(u: Vec) -> float:
    """|u|, without underflow for tiny u (rescaled by its largest entry then)."""
    s = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
    if s > _SMALL:
        return math.sqrt(s)
    m = max(abs(u[0]), abs(u[1]), abs(u[2]))
    if m == 0.0:
        return 0.0
    x, y, z = u[0] / m, u[1] / m, u[2] / m
    return m * math.sqrt(x * x + y * y + z * z)


@nb.njit(cache=True, inline="always")
def div(u: Vec, s: float) -> Vec:
    """u / s entry by entry (finite for |u_i| <= s even when 1 / s would overflow)."""
    return (u[0] / s, u[1] / s, u[2] / s)


@nb.njit(cache=True, inline="always")
def clamp01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@nb.njit(cache=True)
def perpendicular(u: Vec) -> Vec:
    """A unit vector perpendicular to u (any, if u is zero: +z)."""
    m = max(abs(u[0]), abs(u[1]), abs(u[2]))
    if m == 0.0:
        return (0.0, 0.0, 1.0)
    u = div(u, m)
    ax, ay, az = abs(u[0]), abs(u[1]), abs(u[2])
    if ax <= ay and ax <= az:  # cross with the axis u is least aligned with
        w = (0.0, -u[2], u[1])
    elif ay <= az:
        w = (u[2], 0.0, -u[0])
    else:
        w = (-u[1], u[0], 0.0)
    return div(w, norm(w))


@nb.njit(cache=True)
def unit_or(u: Vec, fallback: Vec) -> Vec:
    """u / |u|, or ``fallback`` when |u| is zero or not finite."""
    n = norm(u)
    if n > 0.0 and n < math.inf:
        return div(u, n)
    return fallback


@nb.njit(cache=True, inline="always")
def load3(a, i: int) -> Vec:  # type: ignore[no-untyped-def]
    return (a[i], a[i + 1], a[i + 2])


@nb.njit(cache=True, inline="always")
def store3(a, i: int, u: Vec) -> None:  # type: ignore[no-untyped-def]
    a[i] = u[0]
    a[i + 1] = u[1]
    a[i + 2] = u[2]


@nb.njit(cache=True, inline="always")
def mat_vec(g, u: Vec) -> Vec:  # type: ignore[no-untyped-def]
    """R u with R (3, 3) stored row-major in g[0:9]."""
    return (g[0] * u[0] + g[1] * u[1] + g[2] * u[2],
            g[3] * u[0] + g[4] * u[1] + g[5] * u[2],
            g[6] * u[0] + g[7] * u[1] + g[8] * u[2])


@nb.njit(cache=True, inline="always")
def mat_t_vec(g, u: Vec) -> Vec:  # type: ignore[no-untyped-def]
    """R^T u with R (3, 3) stored row-major in g[0:9]."""
    return (g[0] * u[0] + g[3] * u[1] + g[6] * u[2],
            g[1] * u[0] + g[4] * u[1] + g[7] * u[2],
            g[2] * u[0] + g[5] * u[1] + g[8] * u[2])
