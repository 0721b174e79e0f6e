"""The Cholesky and QR pieces of the tree step's shortcut (dlsik.clik._tree_fast): the bound of
the inverse factor, the two-sided solve and the null-space basis with a proof given."""

from __future__ import annotations

import numpy as np

from dlsik.clik._tree_fast import chol_apply, chol_apply2, chol_factor, chol_inv_frob2, qr_null

M, N = 12, 16


def _factor(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    A = rng.standard_normal((M, N))
    G = A @ A.T
    Lf = np.zeros((M, M))
    assert chol_factor(G, 0.0, M, Lf)
    return A, G, Lf


def test_the_inverse_factor_bound_is_the_trace_of_the_inverse() -> None:
    _, G, Lf = _factor(np.random.default_rng(3))
    tot = chol_inv_frob2(Lf, M, np.empty(M))
    assert abs(tot - np.trace(np.linalg.inv(G))) <= 1e-12 * tot


def test_the_inverse_factor_bound_leaves_the_factor_s_lower_triangle() -> None:
    _, _, Lf = _factor(np.random.default_rng(4))
    low = np.tril(Lf).copy()
    chol_inv_frob2(Lf, M, np.empty(M))
    np.testing.assert_array_equal(np.tril(Lf), low)


def test_two_right_hand_sides_solve_bit_for_bit_as_each_alone() -> None:
    rng = np.random.default_rng(5)
    A, _, Lf = _factor(rng)
    r, s = rng.standard_normal(M), rng.standard_normal(M)
    one, two = np.empty(N), np.empty(N)
    chol_apply(A, Lf, r, M, N, np.empty(M), one)
    chol_apply(A, Lf, s, M, N, np.empty(M), two)
    out, out2 = np.empty(N), np.empty(N)
    chol_apply2(A, Lf, r, s, M, N, np.empty(M), np.empty(M), out, out2)
    np.testing.assert_array_equal(out, one)
    np.testing.assert_array_equal(out2, two)


def test_a_proved_rank_gives_the_same_null_space_basis() -> None:
    rng = np.random.default_rng(6)
    A = rng.standard_normal((M, N))
    free = np.ones(N)
    free[[2, 9]] = 0.0
    A[:, free == 0.0] = 0.0

    def basis(proved: bool) -> tuple[int, np.ndarray]:
        Z = np.zeros((N, N))
        r = qr_null(A, free, M, N, np.empty((M, N)), Z, *(np.empty(N) for _ in range(4)), proved)
        return r, Z[:, :r].copy()

    (r0, Z0), (r1, Z1) = basis(False), basis(True)
    assert r0 == r1 == N - 2 - M
    np.testing.assert_array_equal(Z1, Z0)
    assert np.abs(A @ Z1).max() < 1e-12


def test_an_unproved_rank_loss_still_refuses_the_qr() -> None:
    rng = np.random.default_rng(7)
    A = rng.standard_normal((M, N))
    A[-1] = A[0]  # two equal rows: A A^T singular
    Z = np.zeros((N, N))
    assert qr_null(A, np.ones(N), M, N, np.empty((M, N)), Z, *(np.empty(N) for _ in range(4))) == -1
