"""The lower levels' null-space basis where the main task's Gram matrix lost a rank to rounding
(dlsik.clik._rank_null): the space complement gives, from the QR and one inverse iteration."""

from __future__ import annotations

import numpy as np

from dlsik.clik._null import complement
from dlsik.clik._rank_null import rank_null, sturm_count
from dlsik.clik._sns import gram_rows, jacobi_eig
from dlsik.clik._tree_fast import tridiagonal

M, N = 6, 7


def _deficient(rng: np.random.Generator, free: np.ndarray, sigma: float) -> np.ndarray:
    """A (M, N) on the free joints whose smallest singular value is ``sigma``."""
    nf = int(free.sum())
    U, _ = np.linalg.qr(rng.standard_normal((M, M)))
    V, _ = np.linalg.qr(rng.standard_normal((nf, M)))
    s = np.linspace(2.0, 0.5, M)
    s[-1] = sigma
    A = np.zeros((M, N))
    A[:, free != 0.0] = U @ np.diag(s) @ V.T
    return A


def _complement(A: np.ndarray, free: np.ndarray) -> tuple[int, np.ndarray]:
    G = np.empty((M, M))
    tr = gram_rows(A, M, N, G)
    Q, ev = np.zeros((M, M)), np.empty(M)
    jacobi_eig(G, Q, ev, np.empty((M, M)), M, False)
    Z = np.zeros((N, N))
    r = complement(A, Q, ev, tr, M, N, free, np.empty((M, N)), Z, np.empty(N), np.empty((N, N)))
    return r, Z[:, :r].copy()


def _rank_null(A: np.ndarray, free: np.ndarray) -> tuple[int, np.ndarray]:
    G = np.empty((M, M))
    tr = gram_rows(A, M, N, G)
    Z = np.zeros((N, N))
    r = rank_null(A, G, tr, free, M, N, np.empty((M, N)), Z, *(np.empty(N) for _ in range(4)),
                  np.empty((N, N)), np.empty((N, N)), False, np.empty(M), np.empty(M), False)
    return r, Z[:, :r].copy()


def test_the_sturm_count_is_the_number_of_eigenvalues_below() -> None:
    rng = np.random.default_rng(1)
    X = rng.standard_normal((M, M))
    G = X @ X.T
    d, e = np.empty(M), np.empty(M)
    tridiagonal(G, M, np.empty((M, M)), d, e, np.empty(M), np.empty(M))
    ev = np.linalg.eigvalsh(G)
    for x in (0.5 * ev[0], 0.5 * (ev[2] + ev[3]), 2.0 * ev[-1]):
        assert sturm_count(d, e, M, x) == int((ev < x).sum())


def test_a_rank_lost_to_rounding_gives_complement_s_space() -> None:
    for seed, held in ((2, 3), (3, None), (4, 0)):
        rng = np.random.default_rng(seed)
        free = np.ones(N)
        if held is not None:
            free[held] = 0.0
        A = _deficient(rng, free, 1e-7)  # sigma^2 = 1e-14, below the rank test 1e-12 trace
        (r0, Z0), (r1, Z1) = _complement(A, free), _rank_null(A, free)
        assert r1 == r0 == int(free.sum()) - M + 1
        np.testing.assert_allclose(Z1.T @ Z1, np.eye(r1), atol=1e-14)
        np.testing.assert_allclose(Z1 @ Z1.T, Z0 @ Z0.T, atol=1e-12)
        assert np.all(Z1[free == 0.0] == 0.0)


def test_a_full_rank_gives_the_qr_s_basis() -> None:
    rng = np.random.default_rng(5)
    free = np.ones(N)
    A = _deficient(rng, free, 1e-5)  # sigma^2 = 1e-10: above the test 1e-12 trace
    (r0, Z0), (r1, Z1) = _complement(A, free), _rank_null(A, free)
    assert r1 == r0 == N - M
    np.testing.assert_allclose(Z1 @ Z1.T, Z0 @ Z0.T, atol=1e-12)


def test_two_ranks_lost_or_a_narrow_gap_are_refused() -> None:
    rng = np.random.default_rng(6)
    free = np.ones(N)
    A = _deficient(rng, free, 1e-7)
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    s[-2] = 2e-7  # two eigenvalues below the test
    assert _rank_null(U @ np.diag(s) @ Vt, free)[0] == -1
    s[-2] = 1e-5  # lambda_2 = 1e-10 > the test, but not 1e4 times it
    assert _rank_null(U @ np.diag(s) @ Vt, free)[0] == -1
