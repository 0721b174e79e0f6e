"""A mesh enclosed by a few capsules: split along principal axes, one capsule per part.

One capsule around a whole link mesh is loose where the link is not a capsule (an elbow, a
motor housing across the link's axis). Here the mesh's surface is cut by planes into parts,
each part enclosed by its own capsule, and a cut is kept only when it closes enough of the gap.

- **Parts.** A cut is a plane through a part's points, normal to one of its three
  principal axes, at 20 % .. 80 % of its extent along that axis (:data:`CUTS`). Both sides are cut exactly
  (triangles that cross the plane are clipped, :func:`trimesh.intersections.slice_faces_plane`),
  so the union of the parts is the whole surface. Each part's capsule contains every point of
  its part (vertices and clipped corners), hence its convex hull; the union of the capsules
  contains the surface and, for a closed mesh, the solid (the solid on one side of a plane lies
  in the convex hull of the surface on that side). So the guarantee of one capsule holds for
  the union: a distance dlsik computes is never larger than the mesh's.
- **The capsule of a part.** For each of the part's principal axes u, the capsule on a line
  along u through the centre of the smallest circle enclosing the points projected on the
  plane normal to u (the least radius for that direction); then a short Nelder-Mead search
  (compiled whole, :func:`_direction_search`) over the direction (two angles) around the best axis, with the line through the projected
  smallest circle again; the ends are pulled in as far as the points allow
  (:func:`_axis_capsule`). The objective is the capsule's mean
  half-width ``r + L / 4``; the radius is recomputed at the end from the final segment.
- **The gap, and the count.** Probe points sit outside the surface, at 5 mm to 30 cm from
  points sampled on it along the faces' normals (seeded), the distances at which an obstacle
  or another link of the arm sees the link; the gap of a set of capsules is the mean over the
  probes of (distance to the surface - distance to the nearest capsule), the quantity a user's
  obstacle sees (a capsule's flat ends, :func:`flat_ends`, count), plus the **far-field gap**:
  the mean over directions n of how far the capsules' union reaches beyond the part's points
  along n, ``max_i h_i(n) - max_x n . x`` (h_i the support function of capsule i), which is
  what a shape far off in direction n loses (:func:`far_gap`). Without it a cut could trade a
  gain near the surface for a cap that bulges where the probes do not look. Cuts are
  added greedily (the one that lowers the gap most), up to :data:`MAX_PIECES` parts, while each
  lowers it by at least :data:`MIN_GAIN`. A cut on trial is judged with a shorter direction
  search (:data:`TRIAL_ITER`) than the final capsules (:data:`SEARCH_ITER`).
- **Kept.** :func:`fit_pieces` also returns its cuts, from which :func:`cut_parts` makes the
  parts again: the fit cache (:mod:`dlsik.model._mesh_cache`) keeps the cuts and capsules and
  checks them against the parts on every read.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.model._mesh_fit import _cost, _enclosing_radius, _frame

__all__ = ["fit_pieces", "cut_parts", "MAX_PIECES", "MIN_GAIN", "fit_parameters"]

MAX_PIECES = 6  # capsules per mesh at most
MIN_GAIN = 0.8e-3  # [m] a cut must lower the mean gap at the probes by this much
CUTS = (0.2, 0.35, 0.5, 0.65, 0.8)  # where a cut may lie along a part's extent
PROBES = 1500
PROBE_NEAR, PROBE_FAR = 0.005, 0.30  # [m] how far off the surface the probes sit
FAR_DIRECTIONS = 600  # directions of the far-field gap (seeded, uniform on the sphere)
SEARCH_ITER = 40  # Nelder-Mead iterations of the final direction search per part
TRIAL_ITER = 15  # the same, for the parts of a cut on trial


def fit_parameters() -> dict[str, object]:
    """The parameters a fit depends on (part of the fit cache's key, :mod:`dlsik.model._mesh_cache`)."""
    return {"max_pieces": MAX_PIECES, "min_gain": MIN_GAIN, "cuts": list(CUTS), "probes": PROBES, "probe_range": [PROBE_NEAR, PROBE_FAR],
            "far_directions": FAR_DIRECTIONS, "search_iter": SEARCH_ITER, "trial_iter": TRIAL_ITER}

Capsule3 = tuple[FloatArray, FloatArray, float]
Part = tuple[FloatArray, IntArray]  # vertices (N, 3), faces (F, 3)
Cut = tuple[int, FloatArray, FloatArray]  # (the part cut, the plane's unit normal u, a point of it)


def _hull_points(V: FloatArray) -> FloatArray:
    """The convex hull's vertices of V (all of V when it is flat or tiny), in a seeded random
    order (Welzl's expected linear time)."""
    if V.shape[0] >= 5:
        from scipy.spatial import ConvexHull

        try:
            V = V[ConvexHull(V).vertices]
        except Exception:  # flat point sets
            pass
    order = np.random.default_rng(0).permutation(V.shape[0])
    return np.ascontiguousarray(V[order], dtype=np.float64)


@nb.njit(cache=True)
def _axis_capsule(V: FloatArray, ux: float, uy: float, uz: float) -> tuple[float, float, float, float, float, float, float]:
    """(a, b, r) flattened: the enclosing capsule of V (N, 3) along the unit direction u, its
    line through the centre of the smallest circle enclosing V projected on the plane normal
    to u (Welzl's incremental form, in V's order), the ends pulled in as far as V allows."""
    if abs(ux) < 0.9:
        hx, hy, hz = 1.0, 0.0, 0.0
    else:
        hx, hy, hz = 0.0, 1.0, 0.0
    e1x, e1y, e1z = uy * hz - uz * hy, uz * hx - ux * hz, ux * hy - uy * hx
    s = math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
    e1x, e1y, e1z = e1x / s, e1y / s, e1z / s
    e2x, e2y, e2z = uy * e1z - uz * e1y, uz * e1x - ux * e1z, ux * e1y - uy * e1x
    N = V.shape[0]
    X = np.empty(N)
    Y = np.empty(N)
    for i in range(N):
        X[i] = V[i, 0] * e1x + V[i, 1] * e1y + V[i, 2] * e1z
        Y[i] = V[i, 0] * e2x + V[i, 1] * e2y + V[i, 2] * e2z
    cx, cy, r2 = X[0], Y[0], 0.0
    tol = 1e-14
    for i in range(1, N):
        if (X[i] - cx) ** 2 + (Y[i] - cy) ** 2 <= r2 + tol:
            continue
        cx, cy, r2 = X[i], Y[i], 0.0
        for j in range(i):
            if (X[j] - cx) ** 2 + (Y[j] - cy) ** 2 <= r2 + tol:
                continue
            cx, cy = 0.5 * (X[i] + X[j]), 0.5 * (Y[i] + Y[j])
            r2 = (X[i] - cx) ** 2 + (Y[i] - cy) ** 2
            for k in range(j):
                if (X[k] - cx) ** 2 + (Y[k] - cy) ** 2 <= r2 + tol:
                    continue
                bx, by = X[j] - X[i], Y[j] - Y[i]
                qx, qy = X[k] - X[i], Y[k] - Y[i]
                d = 2.0 * (bx * qy - by * qx)
                if abs(d) < 1e-300:  # collinear: keep the circle on the pair
                    continue
                b2, q2 = bx * bx + by * by, qx * qx + qy * qy
                cx, cy = X[i] + (qy * b2 - by * q2) / d, Y[i] + (bx * q2 - qx * b2) / d
                r2 = max((X[i] - cx) ** 2 + (Y[i] - cy) ** 2, (X[j] - cx) ** 2 + (Y[j] - cy) ** 2,
                         (X[k] - cx) ** 2 + (Y[k] - cy) ** 2)
    ox, oy, oz = cx * e1x + cy * e2x, cx * e1y + cy * e2y, cx * e1z + cy * e2z
    rmax2 = 0.0
    T = np.empty(N)
    R2 = np.empty(N)
    for i in range(N):
        t = (V[i, 0] - ox) * ux + (V[i, 1] - oy) * uy + (V[i, 2] - oz) * uz
        dx, dy, dz = V[i, 0] - ox - t * ux, V[i, 1] - oy - t * uy, V[i, 2] - oz - t * uz
        T[i] = t
        R2[i] = dx * dx + dy * dy + dz * dz
        rmax2 = max(rmax2, R2[i])
    t1, t0 = -math.inf, math.inf
    for i in range(N):
        reach = math.sqrt(max(rmax2 - R2[i], 0.0))
        t1 = max(t1, T[i] - reach)
        t0 = min(t0, T[i] + reach)
    if t0 > t1:  # a sphere suffices
        t0 = t1 = 0.5 * (t0 + t1)
    return (ox + t0 * ux, oy + t0 * uy, oz + t0 * uz, ox + t1 * ux, oy + t1 * uy, oz + t1 * uz, math.sqrt(rmax2))


def _on_axis(V: FloatArray, u: FloatArray) -> Capsule3:
    """The enclosing capsule of V along the direction u (unit), see :func:`_axis_capsule`."""
    c = _axis_capsule(V, float(u[0]), float(u[1]), float(u[2]))
    return np.array(c[:3]), np.array(c[3:6]), c[6]


def _axes(V: FloatArray) -> FloatArray:
    _, _, axes = np.linalg.svd(V - V.mean(axis=0), full_matrices=False)
    return axes


def quick_capsule(V: FloatArray) -> Capsule3:
    """The best of :func:`_on_axis` over V's principal axes."""
    if V.shape[0] == 1 or np.ptp(V, axis=0).max() == 0.0:
        return V[0].copy(), V[0].copy(), 0.0
    best = min((_on_axis(V, u) for u in _axes(V)), key=lambda c: _cost(*c))
    return best


@nb.njit(cache=True)
def _direction_cost(V: FloatArray, u0: FloatArray, e1: FloatArray, e2: FloatArray, x0: float, x1: float) -> float:
    """The objective r + L / 4 (:func:`dlsik.model._mesh_fit._cost`) of :func:`_axis_capsule`
    along the direction u0 + x0 e1 + x1 e2."""
    ux, uy, uz = u0[0] + x0 * e1[0] + x1 * e2[0], u0[1] + x0 * e1[1] + x1 * e2[1], u0[2] + x0 * e1[2] + x1 * e2[2]
    s = math.sqrt(ux * ux + uy * uy + uz * uz)
    ax, ay, az, bx, by, bz, r = _axis_capsule(V, ux / s, uy / s, uz / s)
    return r + 0.25 * math.sqrt((bx - ax) ** 2 + (by - ay) ** 2 + (bz - az) ** 2)


@nb.njit(cache=True)
def _direction_search(V: FloatArray, u0: FloatArray, e1: FloatArray, e2: FloatArray, iterations: int
                      ) -> tuple[float, float, float]:
    """(x0, x1, cost): Nelder-Mead over the two offsets of the direction u0 + x0 e1 + x1 e2
    (:func:`_direction_cost`), from the simplex (0, 0), (0.1, 0), (0, 0.1), with the standard
    coefficients (reflection 1, expansion 2, contraction 1/2, shrink 1/2), until the simplex
    is within 1e-4 in x and 1e-7 in cost of its best vertex or after ``iterations`` steps."""
    sim = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.1]])
    fs = np.empty(3)
    for k in range(3):
        fs[k] = _direction_cost(V, u0, e1, e2, sim[k, 0], sim[k, 1])
    _sort3(sim, fs)
    it = 1
    while it < iterations:
        spread_x = max(abs(sim[1, 0] - sim[0, 0]), abs(sim[1, 1] - sim[0, 1]), abs(sim[2, 0] - sim[0, 0]),
                       abs(sim[2, 1] - sim[0, 1]))
        if spread_x <= 1e-4 and max(abs(fs[0] - fs[1]), abs(fs[0] - fs[2])) <= 1e-7:
            break
        mx, my = 0.5 * (sim[0, 0] + sim[1, 0]), 0.5 * (sim[0, 1] + sim[1, 1])
        wx, wy = sim[2, 0], sim[2, 1]
        rx, ry = 2.0 * mx - wx, 2.0 * my - wy
        fr = _direction_cost(V, u0, e1, e2, rx, ry)
        shrink = False
        if fr < fs[0]:
            ex, ey = 3.0 * mx - 2.0 * wx, 3.0 * my - 2.0 * wy
            fe = _direction_cost(V, u0, e1, e2, ex, ey)
            if fe < fr:
                sim[2, 0], sim[2, 1], fs[2] = ex, ey, fe
            else:
                sim[2, 0], sim[2, 1], fs[2] = rx, ry, fr
        elif fr < fs[1]:
            sim[2, 0], sim[2, 1], fs[2] = rx, ry, fr
        elif fr < fs[2]:  # contraction outside
            cx, cy = 1.5 * mx - 0.5 * wx, 1.5 * my - 0.5 * wy
            fc = _direction_cost(V, u0, e1, e2, cx, cy)
            if fc <= fr:
                sim[2, 0], sim[2, 1], fs[2] = cx, cy, fc
            else:
                shrink = True
        else:  # contraction inside
            cx, cy = 0.5 * mx + 0.5 * wx, 0.5 * my + 0.5 * wy
            fc = _direction_cost(V, u0, e1, e2, cx, cy)
            if fc < fs[2]:
                sim[2, 0], sim[2, 1], fs[2] = cx, cy, fc
            else:
                shrink = True
        if shrink:
            for k in range(1, 3):
                sim[k, 0] = sim[0, 0] + 0.5 * (sim[k, 0] - sim[0, 0])
                sim[k, 1] = sim[0, 1] + 0.5 * (sim[k, 1] - sim[0, 1])
                fs[k] = _direction_cost(V, u0, e1, e2, sim[k, 0], sim[k, 1])
        it += 1
        _sort3(sim, fs)
    return sim[0, 0], sim[0, 1], fs[0]


@nb.njit(cache=True)
def _sort3(sim: FloatArray, fs: FloatArray) -> None:
    """Order the simplex's three vertices by cost, ties kept in place (insertion sort)."""
    for i in range(1, 3):
        j = i
        while j > 0 and fs[j] < fs[j - 1]:
            fs[j], fs[j - 1] = fs[j - 1], fs[j]
            for c in range(2):
                sim[j, c], sim[j - 1, c] = sim[j - 1, c], sim[j, c]
            j -= 1


def part_capsule(points: FloatArray, iterations: int = SEARCH_ITER) -> Capsule3:
    """:func:`quick_capsule` refined by a short search over the direction
    (:func:`_direction_search`); encloses every point."""
    V = _hull_points(points)
    a, b, r = quick_capsule(V)
    length = float(np.linalg.norm(b - a))
    if length > 0.0:
        u0 = (b - a) / length
        e1, e2 = _frame(u0)
        x0, x1, best = _direction_search(V, u0, e1, e2, iterations)
        if best < _cost(a, b, r):
            u = u0 + x0 * e1 + x1 * e2
            a, b, r = _on_axis(V, u / np.linalg.norm(u))
    return a, b, _enclosing_radius(V, a, b)


def flat_ends(points: FloatArray, cap: Capsule3) -> tuple[float, float]:
    """(e_a, e_b) in [0, r]: the distances from a and b to the planes normal to the axis through
    the points' extremes (rounded out by 1e-9 m; r when the capsule is a sphere)."""
    a, b, r = cap
    L = float(np.linalg.norm(b - a))
    if L == 0.0:
        return r, r
    u = (b - a) / L
    t = (points - a) @ u
    e_a = min(max(-float(t.min()), 0.0) + 1e-9, r)
    e_b = min(max(float(t.max()) - L, 0.0) + 1e-9, r)
    return e_a, e_b


def _segment_distance(X: FloatArray, cap: Capsule3, ends: tuple[float, float] | None = None) -> FloatArray:
    """Distance of the points X to the capsule, or the lower bound dlsik uses with flat ends."""
    a, b, r = cap
    d = b - a
    dd = float(d @ d)
    t = np.clip(((X - a) @ d) / dd, 0.0, 1.0) if dd > 0 else np.zeros(X.shape[0])
    g = X - (a + t[:, None] * d)
    out = np.sqrt(np.einsum("ij,ij->i", g, g)) - r
    if ends is not None and dd > 0:
        u = d / math.sqrt(dd)
        out = np.maximum(out, np.maximum(-ends[0] - (X - a) @ u, (X - b) @ u - ends[1]))
    return out


def probes(V: FloatArray, F: IntArray) -> tuple[FloatArray, FloatArray]:
    """Probe points X (K, 3) outside the surface and their distances to it (K,) (approximated
    by the nearest of a dense sample of the surface)."""
    import trimesh
    from scipy.spatial import cKDTree

    mesh = trimesh.Trimesh(V, F, process=False)
    rng = np.random.default_rng(0)
    pts, face = trimesh.sample.sample_surface(mesh, 6 * PROBES, seed=1)
    tree = cKDTree(np.vstack([pts, V]))
    k = rng.choice(len(pts), PROBES)
    delta = rng.uniform(PROBE_NEAR, PROBE_FAR, PROBES)
    X = pts[k] + delta[:, None] * mesh.face_normals[face[k]]
    dm, _ = tree.query(X)
    keep = dm >= 0.7 * delta  # in the open, not folded back into the surface
    return X[keep], dm[keep]


def _directions() -> FloatArray:
    """:data:`FAR_DIRECTIONS` unit vectors, seeded, uniform on the sphere."""
    n = np.random.default_rng(5).normal(size=(FAR_DIRECTIONS, 3))
    return n / np.linalg.norm(n, axis=1)[:, None]


def far_gap(caps: list[Capsule3], parts: list[FloatArray]) -> float:
    """The far-field gap [m]: the mean over directions n of ``max_i h_i(n) - max_x n . x``, the
    capsules' union's support function beyond the parts' points' (a shape far off along n
    sees the union that much nearer than the mesh; flat ends do not count there)."""
    N = _directions()
    reach = np.max([np.maximum(N @ a, N @ b) + r for a, b, r in caps], axis=0)
    mesh = np.max(np.vstack(parts) @ N.T, axis=0)
    return float(np.mean(reach - mesh))


def gap(caps: list[Capsule3], X: FloatArray, dm: FloatArray, parts: list[FloatArray] | None = None) -> float:
    """Mean over the probes of (surface distance - distance to the nearest capsule) [m]; with
    the parts' points, the capsules' flat ends count and the far-field gap (:func:`far_gap`)
    is added."""
    near = 0.0
    if X.shape[0] > 0:
        du = np.min([_segment_distance(X, c, None if parts is None else flat_ends(p, c))
                     for c, p in zip(caps, parts or [None] * len(caps))], axis=0)
        near = float(np.mean(np.maximum(dm - du, 0.0)))
    return near if parts is None else near + far_gap(caps, parts)


def _split(part: Part, u: FloatArray, point: FloatArray) -> list[Part] | None:
    """The two sides of a part cut by the plane through ``point`` normal to u (None if a side is empty)."""
    from trimesh.intersections import slice_faces_plane

    V, F = part
    out = []
    for sign in (1.0, -1.0):
        nv, nf = slice_faces_plane(V, F, sign * u, point)[:2]
        if len(nf) == 0:
            return None
        used = np.unique(nf)
        remap = np.full(len(nv), -1, dtype=np.int64)
        remap[used] = np.arange(len(used))
        out.append((np.asarray(nv)[used], remap[nf]))
    return out


def _best_cut(parts: list[Part], caps: list[Capsule3], X: FloatArray, dm: FloatArray
              ) -> tuple[float, int, list[Part], list[Capsule3], Cut] | None:
    best = None
    for i, (V, _) in enumerate(parts):
        if V.shape[0] < 4:
            continue
        centre = V.mean(axis=0)
        for u in _axes(V):
            t = (V - centre) @ u
            for f in CUTS:
                point = centre + (t.min() + f * (t.max() - t.min())) * u
                two = _split(parts[i], u, point)
                if two is None:
                    continue
                new = [part_capsule(p[0], TRIAL_ITER) for p in two]
                points = [p[0] for p in parts[:i] + parts[i + 1:] + two]
                g = gap(caps[:i] + caps[i + 1:] + new, X, dm, points)
                if best is None or g < best[0]:
                    best = (g, i, two, new, (i, u, point))
    return best


def cut_parts(V: FloatArray, F: IntArray, cuts: list[Cut]) -> list[Part] | None:
    """The parts of the surface (V, F) after the cuts, in the order :func:`fit_pieces` keeps
    them (None when a cut leaves a side empty)."""
    parts: list[Part] = [(V, F)]
    for i, u, point in cuts:
        if not 0 <= i < len(parts):
            return None
        two = _split(parts[i], u, point)
        if two is None:
            return None
        parts = parts[:i] + parts[i + 1:] + two
    return parts


def fit_pieces(V: FloatArray, F: IntArray) -> tuple[list[Capsule3], list[FloatArray], list[Cut]]:
    """Capsules (a, b, r) whose union encloses the surface (V, F), each one's points
    (:func:`flat_ends` gives each capsule's flat ends from them), and the cuts that made the
    parts (:func:`cut_parts` makes them again)."""
    parts: list[Part] = [(V, F)]
    cuts: list[Cut] = []
    caps = [part_capsule(V, TRIAL_ITER)]
    if F.shape[0] > 0:
        X, dm = probes(V, F)
        current = gap(caps, X, dm, [V])
        while len(parts) < MAX_PIECES:
            best = _best_cut(parts, caps, X, dm)
            if best is None or current - best[0] < MIN_GAIN:
                break
            current, i, two, new, cut = best
            parts = parts[:i] + parts[i + 1:] + two
            caps = caps[:i] + caps[i + 1:] + new
            cuts.append(cut)
    return [part_capsule(p[0]) for p in parts], [p[0] for p in parts], cuts
