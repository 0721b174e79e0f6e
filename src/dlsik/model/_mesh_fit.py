"""Conservative primitives for URDF geometry dlsik has no exact kernel for (meshes, cylinders).

The guarantee: the primitive contains the real shape, so a distance dlsik computes is never
larger than the true one.

- A mesh is read with trimesh (optional extra ``dlsik[collision]``); :func:`fitted_mesh` covers
  it with several capsules (:mod:`dlsik.model._mesh_pieces`). :func:`fit_capsule`, the single
  capsule the built-in robots' models were fitted with, reduces it to its convex hull's
  vertices and encloses them by the capsule of least mean half-width ``r + L / 4`` (its
  support function averaged over all directions: the mean gap to the hull, up to a constant)
  found by a Nelder-Mead search over its axis (two angles) and the axis line's position (two
  offsets), started from the hull's principal axes. For a given axis line the enclosing capsule is exact: the radius is
  the largest distance of a vertex from the line, and each end point is pulled in as far as
  the vertices beyond it allow (a vertex at axial position t and distance rho from the line
  needs an end at least at ``t - sqrt(r^2 - rho^2)``). Whatever the search finds, the final
  radius is recomputed as the largest vertex distance from the final segment, so the
  capsule contains every vertex, hence the hull, hence the mesh.
- A cylinder (radius r, length L) gets the enclosing capsule of least volume among those on
  its axis: radius R in [r, sqrt(r^2 + L^2 / 4)] with half segment ``L / 2 - sqrt(R^2 - r^2)``.

``margin`` of a fitted shape: the mean gap between its surface and the enclosed solid,
(shape volume - solid volume) / shape area [m].
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.errors import InputError

__all__ = ["load_vertices", "load_mesh", "fitted_mesh", "fit_capsule", "cylinder_capsule", "capsule_volume", "MeshReadError"]


MAX_ITER = 300  # Nelder-Mead iterations per start (the volume changes < 1e-3 relative after that)


class MeshReadError(InputError):
    """A collision mesh cannot be read (missing file, unknown format, no vertices)."""


def capsule_volume(a: FloatArray, b: FloatArray, r: float) -> float:
    return math.pi * r * r * float(np.linalg.norm(b - a)) + 4.0 / 3.0 * math.pi * r ** 3


def capsule_area(a: FloatArray, b: FloatArray, r: float) -> float:
    return 2.0 * math.pi * r * float(np.linalg.norm(b - a)) + 4.0 * math.pi * r * r


def load_vertices(path: str, scale: tuple[float, ...], what: str) -> tuple[FloatArray, float]:
    """(hull vertices (N, 3) [m] in the mesh frame, scaled; hull volume [m^3])."""
    try:
        import trimesh
    except ImportError as exc:
        raise MeshReadError(f"{what}: reading collision meshes needs trimesh: pip install 'dlsik[collision]'") from exc
    try:
        mesh = trimesh.load(path, force="mesh", process=False)
        vertices = np.asarray(mesh.vertices, dtype=np.float64) * np.asarray(scale)
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        raise MeshReadError(f"{what}: cannot read mesh {path!r}: {type(exc).__name__}: {exc}") from None
    if vertices.ndim != 2 or vertices.shape[0] == 0 or not np.isfinite(vertices).all():
        raise MeshReadError(f"{what}: cannot read mesh {path!r}: no finite vertices in it")
    if vertices.shape[0] < 4:
        return vertices, 0.0
    try:
        hull = trimesh.convex.convex_hull(vertices)
        return np.asarray(hull.vertices, dtype=np.float64), float(abs(hull.volume))
    except Exception:  # flat or degenerate point sets: keep every vertex
        return vertices, 0.0


def _frame(u: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Two unit vectors completing u (unit) to an orthonormal frame."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(u, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(u, e1)


def _capsule_on_line(V: FloatArray, origin: FloatArray, u: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """The least enclosing capsule of V (N, 3) whose segment lies on the line origin + t u."""
    rel = V - origin
    t = rel @ u
    rho2 = np.maximum(np.einsum("ij,ij->i", rel, rel) - t * t, 0.0)
    r2 = float(rho2.max())
    reach = np.sqrt(np.maximum(r2 - rho2, 0.0))
    t1 = float((t - reach).max())
    t0 = float((t + reach).min())
    if t0 > t1:  # a sphere suffices: any centre in [t1, t0] encloses
        t0 = t1 = 0.5 * (t0 + t1)
    return origin + t0 * u, origin + t1 * u, math.sqrt(r2)


def _params_line(x: FloatArray, centre: FloatArray, frame: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Axis direction and a point of the line for the search parameters (2 angles, 2 offsets)."""
    e0, e1, e2 = frame
    u = e0 + x[0] * e1 + x[1] * e2
    u /= np.linalg.norm(u)
    f1, f2 = _frame(u)
    return centre + x[2] * f1 + x[3] * f2, u


def fit_capsule(V: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """A capsule (a, b, r) containing every point of V (N, 3), of small mean half-width (see _cost)."""
    from scipy.optimize import minimize

    centre = V.mean(axis=0)
    if V.shape[0] == 1 or np.ptp(V, axis=0).max() == 0.0:
        return V[0].copy(), V[0].copy(), 0.0
    _, _, axes = np.linalg.svd(V - centre, full_matrices=False)
    best: tuple[float, FloatArray, FloatArray, float] | None = None
    span = float(np.ptp(V, axis=0).max())
    for k in range(axes.shape[0]):
        frame = np.vstack([axes[k], *_frame(axes[k])])

        def volume(x: FloatArray, frame: FloatArray = frame) -> float:
            origin, u = _params_line(x, centre, frame)
            a, b, r = _capsule_on_line(V, origin, u)
            return _cost(a, b, r)

        res = minimize(volume, np.zeros(4), method="Nelder-Mead",
                       options={"xatol": 1e-5, "fatol": 1e-12 * span ** 3, "maxiter": MAX_ITER, "initial_simplex":
                                np.vstack([np.zeros(4), 0.2 * np.eye(4) * [1, 1, 0.1 * span, 0.1 * span]])})
        origin, u = _params_line(res.x, centre, frame)
        a, b, r = _capsule_on_line(V, origin, u)
        vol = _cost(a, b, r)
        if best is None or vol < best[0]:
            best = (vol, a, b, r)
    assert best is not None
    _, a, b, _ = best
    return a, b, _enclosing_radius(V, a, b)


def _cost(a: FloatArray, b: FloatArray, r: float) -> float:
    """The fit's objective: the capsule's mean half-width r + |b - a| / 4 (its support
    function averaged over directions), i.e. the mean gap to the enclosed hull up to a constant."""
    return r + 0.25 * float(np.linalg.norm(b - a))


def _enclosing_radius(V: FloatArray, a: FloatArray, b: FloatArray) -> float:
    """The largest distance of a point of V from the segment a-b, rounded up by 1e-9 m."""
    d = b - a
    dd = float(d @ d)
    t = np.clip(((V - a) @ d) / dd, 0.0, 1.0) if dd > 0 else np.zeros(V.shape[0])
    gap = V - (a + t[:, None] * d)
    return float(np.sqrt(np.einsum("ij,ij->i", gap, gap)).max()) + 1e-9


def cylinder_capsule(radius: float, length: float) -> tuple[float, float, float]:
    """(half segment h, capsule radius R, margin) of the least-volume capsule on the axis
    (z, centred) containing the cylinder (radius, length)."""
    half = 0.5 * length
    if radius == 0.0 or half == 0.0:
        return (half, radius, 0.0) if radius == 0.0 else (0.0, radius, 0.0)
    R = np.linspace(radius, math.hypot(radius, half), 257)
    h = np.maximum(half - np.sqrt(np.maximum(R * R - radius * radius, 0.0)), 0.0)
    vol = math.pi * R * R * 2 * h + 4.0 / 3.0 * math.pi * R ** 3
    k = int(np.argmin(vol))
    R_k = float(R[k])
    h_k = max(half - math.sqrt(max(R_k * R_k - radius * radius, 0.0)), 0.0)
    R_k = math.hypot(radius, half - h_k) * (1.0 + 1e-12)  # the rim lies on the cap's sphere
    area = 2 * math.pi * R_k * 2 * h_k + 4 * math.pi * R_k * R_k
    margin = (math.pi * R_k ** 2 * 2 * h_k + 4 / 3 * math.pi * R_k ** 3 - math.pi * radius ** 2 * length) / area
    return h_k, R_k, margin


def margin(volume_shape: float, area_shape: float, volume_solid: float) -> float:
    return max(volume_shape - volume_solid, 0.0) / area_shape if area_shape > 0 else 0.0


def load_mesh(path: str, scale: tuple[float, ...], what: str) -> tuple[FloatArray, IntArray, float]:
    """(vertices (N, 3) [m], scaled; faces (F, 3), possibly none; the convex hull's volume [m^3])."""
    V, hull_volume = load_vertices(path, scale, what)
    import trimesh

    mesh = trimesh.load(path, force="mesh", process=True)  # readable: load_vertices read it
    faces = np.asarray(getattr(mesh, "faces", np.zeros((0, 3))), dtype=np.int64).reshape(-1, 3)
    vertices = np.asarray(mesh.vertices, dtype=np.float64) * np.asarray(scale)
    if faces.shape[0] == 0 or not np.isfinite(vertices).all():
        return V, np.zeros((0, 3), dtype=np.int64), hull_volume
    return vertices, faces, hull_volume


def fitted_mesh(path: str, scale: tuple[float, ...], what: str
                ) -> list[tuple[FloatArray, FloatArray, float, tuple[float, float], float]]:
    """[(a, b, r, (e_a, e_b), margin)]: the capsules whose union encloses a mesh, in the mesh
    frame, with their flat ends (:mod:`dlsik.model._mesh_pieces`); ``margin`` of each: the mean
    gap between the capsule and its part's convex hull (the flat ends not counted). A fit is
    kept on disk and read back checked (:mod:`dlsik.model._mesh_cache`)."""
    from dlsik.model import _mesh_cache
    from dlsik.model._mesh_pieces import fit_pieces, flat_ends

    V, F, _ = load_mesh(path, scale, what)
    key = _mesh_cache.fit_key(path, scale)
    hit = None if key is None else _mesh_cache.load(key, V, F)
    if hit is not None:
        caps, parts = hit
    else:
        caps, parts, cuts = fit_pieces(V, F)
        if key is not None:
            _mesh_cache.store(key, cuts, caps)
    out = []
    for (a, b, r), points in zip(caps, parts):
        volume = _hull_volume(points)
        out.append((a, b, r, flat_ends(points, (a, b, r)), margin(capsule_volume(a, b, r), capsule_area(a, b, r), volume)))
    return out


def _hull_volume(points: FloatArray) -> float:
    from scipy.spatial import ConvexHull

    try:
        return float(ConvexHull(points).volume) if points.shape[0] >= 4 else 0.0
    except Exception:  # flat parts
        return 0.0


def describe(shape: Any) -> str:  # pragma: no cover - a helper for messages
    return type(shape).__name__.lower()
