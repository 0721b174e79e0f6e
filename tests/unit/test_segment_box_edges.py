"""The segment-box distance visits only the box edges that can hold the closest point
(dlsik.geometry._boxes._segment_features), and a segment that misses the box skips the
separating-axis test: the same bits as the separating-axis test with all twelve edges, on
random segments around random boxes (separated, touching, crossing, parallel to a face,
degenerate)."""

from __future__ import annotations

import numba as nb
import numpy as np

from dlsik.geometry._boxes import _AXES, _sat, point_aabb, segment_aabb
from dlsik.geometry._segments import segment_distance
from dlsik.geometry._vec import add, axpy, div, norm, scale, sub


@nb.njit
def _all_edges(a, d, h):  # type: ignore[no-untyped-def]
    best, pa, _ = point_aabb(a, h)
    pb = a
    b = add(a, d)
    db, qb, _ = point_aabb(b, h)
    if db < best:
        best, pa, pb = db, qb, b
    best = max(best, 0.0)
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        for sj in (-1.0, 1.0):
            for sk in (-1.0, 1.0):
                start = axpy(-h[i], _AXES[i], axpy(sj * h[j], _AXES[j], scale(sk * h[k], _AXES[k])))
                edge = scale(2.0 * h[i], _AXES[i])
                dist, s, t = segment_distance(start, edge, a, d)
                if dist < best:
                    best, pa, pb = dist, axpy(s, edge, start), axpy(t, d, a)
    return best, pa, pb


@nb.njit
def _reference(a, b, h):  # type: ignore[no-untyped-def]
    """segment_aabb with the separating-axis test always and every edge visited."""
    d = sub(b, a)
    zero = (0.0, 0.0, 0.0)
    ld = norm(d)
    axes = (div(d, ld) if ld > 0.0 else _AXES[0], _AXES[1], _AXES[2])
    gap, n = _sat(scale(0.5, add(a, b)), h, axes, (0.5 * ld, 0.0, 0.0), (d, zero, zero))
    if gap > 0.0:
        dist, pa, pb = _all_edges(a, d, h)
        w = sub(pb, pa)
        lw = norm(w)
        return dist, pa, pb, (div(w, lw) if lw > 0.0 else n)
    shift = scale(-gap, n)
    _, pa, pb = _all_edges(add(a, shift), d, h)
    return gap, pa, sub(pb, shift), n


@nb.njit
def _differences(A, D, H):  # type: ignore[no-untyped-def]
    out = np.zeros(A.shape[0])
    for i in range(A.shape[0]):
        a = (A[i, 0], A[i, 1], A[i, 2])
        b = (A[i, 0] + D[i, 0], A[i, 1] + D[i, 1], A[i, 2] + D[i, 2])
        h = (H[i, 0], H[i, 1], H[i, 2])
        x, y = segment_aabb(a, b, h), _reference(a, b, h)
        m = abs(x[0] - y[0])
        for k in range(3):
            m = max(m, abs(x[1][k] - y[1][k]), abs(x[2][k] - y[2][k]), abs(x[3][k] - y[3][k]))
        out[i] = m
    return out


def test_the_pruned_edge_search_gives_the_full_searchs_bits() -> None:
    rng = np.random.default_rng(3)
    N = 50_000
    H = rng.uniform(0.01, 0.3, (N, 3))
    A = rng.uniform(-0.6, 0.6, (N, 3))
    D = rng.normal(0.0, 0.3, (N, 3)) * rng.choice([1.0, 1e-7, 0.0], (N, 1), p=[0.9, 0.05, 0.05])
    on_slab = rng.random(N) < 0.2
    A[on_slab, 0] = H[on_slab, 0] * rng.choice([-1.0, 1.0], on_slab.sum())  # on a face's plane
    D[rng.random(N) < 0.1, 1] = 0.0  # parallel to a face
    diff = _differences(A, D, H)
    assert np.count_nonzero(diff) == 0
    seps = np.array([segment_aabb(tuple(a), tuple(a + d), tuple(h))[0] > 0 for a, d, h in zip(A[:2000], D, H)])
    assert 0.2 < seps.mean() < 0.99  # both separated and overlapping segments were drawn
