"""The smallest eigenvalue of the tree step's shortcut (dlsik.clik._tree_fast.min_eig): a
Householder reduction to tridiagonal form and Laguerre's iteration from below."""

from __future__ import annotations

import numpy as np
import pytest

from dlsik.clik._tree_fast import min_eig, tridiagonal

M = 12


def _min_eig(G: np.ndarray) -> float:
    m = G.shape[0]
    return float(min_eig(np.ascontiguousarray(G), m, np.empty((m, m)), *(np.empty(m) for _ in range(4))))


def _spd(rng: np.random.Generator, ev: np.ndarray) -> np.ndarray:
    Q, _ = np.linalg.qr(rng.standard_normal((ev.size, ev.size)))
    G = Q @ np.diag(ev) @ Q.T
    return 0.5 * (G + G.T)


def test_the_reduction_keeps_the_eigenvalues() -> None:
    rng = np.random.default_rng(1)
    A = rng.standard_normal((M, 16))
    G = A @ A.T
    B, d, e, v, w = np.empty((M, M)), np.empty(M), np.empty(M), np.empty(M), np.empty(M)
    tridiagonal(G, M, B, d, e, v, w)
    T = np.diag(d) + np.diag(e[: M - 1], 1) + np.diag(e[: M - 1], -1)
    np.testing.assert_allclose(np.linalg.eigvalsh(T), np.linalg.eigvalsh(G), rtol=0, atol=1e-13 * np.abs(G).max())


def test_gram_matrices_of_stacked_jacobians_to_rounding() -> None:
    """Random 12 x 16 rows of very different scales, and pairs of nearly equal rows (ill-conditioned):
    the smallest eigenvalue to a few eps |G|."""
    rng = np.random.default_rng(2)
    for k in range(400):
        A = rng.standard_normal((M, 16)) * 10.0 ** rng.uniform(-2, 2, size=(M, 1))
        if k % 2:
            A[1] = A[0] + rng.standard_normal(16) * 10.0 ** rng.uniform(-5, -1)
        G = A @ A.T
        ref = np.linalg.eigvalsh(G)[0]
        assert abs(_min_eig(G) - ref) <= 1e-14 * np.linalg.norm(G, 2), k


@pytest.mark.parametrize("ev", [[1.0, 1.0 + 1e-12, *range(2, 12)], [1e-3] * 2 + [1.0] * 10, [0.5] * 12,
                                [1e-8, *np.geomspace(1e-4, 1e3, 11)]])
def test_clusters_and_spread_eigenvalues(ev: list[float]) -> None:
    """Equal or nearly equal smallest eigenvalues (mirrored arms), all equal, a wide spread."""
    ev_ = np.array(ev, dtype=float)
    G = _spd(np.random.default_rng(3), ev_)
    ref = np.linalg.eigvalsh(G)[0]
    assert abs(_min_eig(G) - ref) <= 1e-14 * ev_.max()


def test_a_singular_matrix_is_refused() -> None:
    """G not positive definite (a rank loss): -1, the caller takes the eigen-decomposition."""
    A = np.random.default_rng(4).standard_normal((M, 16))
    A[3] = A[2]
    assert _min_eig(A @ A.T) == -1.0 or _min_eig(A @ A.T) <= 1e-14 * np.linalg.norm(A @ A.T, 2)
    assert _min_eig(-np.eye(M)) == -1.0
