"""Compiled estimator updates: one kernel serves the standalone estimators and the damped solve.

An estimator's whole state lives in one float64 array ``est`` (so that the damped solve can
update it inside the same compiled call):

    est[0:H]          header (see the H_* indices)
    est[H : H+p*p]    Q (p, p): estimated Gram-space singular directions, smallest first
    next n*n          V (n, n): right rotations of the incremental SVD
    next p            sigma (p,): the estimated singular values, smallest first
    then scratch      y (p,), AQ (p, 2), A, L (p, p), K (p, r), B (m, n), S (p, p)

Blocks are taken as reference-count-free views (``view1``/``view2``).

Gram space: K = J (m <= n) or J^T (m > n), p = min(m, n), A = K K^T (see _linalg).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dlsik._typing import FloatArray
from dlsik.singular._jacobi import jacobi_sweep
from dlsik.singular._linalg import block_inverse_iteration, cholesky, seed_from_svd
from dlsik.singular._views import view1, view2

__all__ = ["estimate", "est_views", "est_scratch", "est_size", "EXACT", "INCREMENTAL", "INVERSE_ITERATION"]

EXACT = 0
INCREMENTAL = 1
INVERSE_ITERATION = 2

H_KIND, H_COUNT, H_ITERS, H_CHECK_TOL, H_SWEEPS = 0, 1, 2, 3, 4
H_RESEEDS, H_READY, H_CHECK, H_M, H_N, H_OUT, H_CERT_TOL = 5, 6, 7, 8, 9, 10, 11
H = 12

# Shift of the estimator's factorisation, relative to trace(A) / p, when J J^T itself is singular.
DELTA_REL = 1e-12
# Floor of the certificate's tolerance on sigma^2, relative to trace(A): below it the rounding
# of a p x p Cholesky factorisation (about p eps trace(A)) decides, not the estimate.
CERT_ABS = 1e-14
# Inverse iterations tried after a failed certificate before the full SVD re-seed.
CERT_EXTRA_ITERATIONS = 4


def est_size(m: int, n: int) -> int:
    """Length of the state array of an estimator for an m x n matrix."""
    p, r = min(m, n), max(m, n)
    return H + p * p + n * n + p + 3 * p + 2 * p * p + p * r + m * n + p * p


@nb.njit(cache=True, error_model="numpy", inline="always")
def est_views(est: FloatArray, p: int, n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(Q (p, p), V (n, n), sigma (p,)) views into the state array."""
    return view2(est, H, p, p), view2(est, H + p * p, n, n), view1(est, H + p * p + n * n, p)


@nb.njit(cache=True, error_model="numpy", inline="always")
def est_scratch(est: FloatArray, p: int, n: int, m: int):  # noqa: ANN201 - views
    """(y (p,), AQ (p, 2), A (p, p), L (p, p), K (p, r), B (m, n)) scratch views."""
    r = max(m, n)
    o = H + p * p + n * n + p
    y = view1(est, o, p)
    o += p
    AQ = view2(est, o, p, 2)
    o += 2 * p
    A = view2(est, o, p, p)
    o += p * p
    L = view2(est, o, p, p)
    o += p * p
    K = view2(est, o, p, r)
    o += p * r
    return y, AQ, A, L, K, view2(est, o, m, n)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _cert_scratch(est: FloatArray, p: int, n: int, m: int) -> FloatArray:
    """The (p, p) scratch of the certificate, after the other blocks."""
    r = max(m, n)
    return view2(est, H + p * p + n * n + p + 3 * p + 2 * p * p + p * r + m * n, p, p)


@nb.njit(cache=True, error_model="numpy")
def certified(A: FloatArray, theta: float, trace: float, rel: float, S: FloatArray) -> bool:
    """Whether sqrt(theta) is within ``rel`` of sqrt(lambda_min(A)), relatively (Sylvester's inertia).

    theta is a Ritz value (a Rayleigh quotient) of the Gram matrix A (p, p), so lambda_min <=
    theta always; A - cut I positive definite (its Cholesky factorisation succeeds, into the
    scratch S) proves lambda_min > cut. With cut = theta / (1 + rel)^2 that is
    sqrt(theta) - sigma_min < rel sigma_min. Below the rounding floor CERT_ABS trace(A) on
    sigma_min^2 the cut is lowered to theta - CERT_ABS trace(A).
    """
    cut = min(theta / ((1.0 + rel) * (1.0 + rel)), theta - CERT_ABS * trace)
    # lambda_min >= 0 > cut needs no proof; otherwise A - cut I must factor with positive pivots
    return cut <= 0.0 or cholesky(A, -cut, S, 0.0)


@nb.njit(cache=True, error_model="numpy")
def _largest_ascending(x: FloatArray, p: int) -> np.ndarray:
    """Indices of the p largest entries of x, smallest of them first (ties: the later index first).

    Equal to ``np.argsort(-x, kind="stable")[:p][::-1]``, by insertion sort: n is a joint count,
    and numba's quicksort would cost seconds of first-use compilation.
    """
    n = x.shape[0]
    idx = np.empty(n, dtype=np.int64)
    for i in range(n):  # sort indices by decreasing x, stable
        j = i
        while j > 0 and x[idx[j - 1]] < x[i]:
            idx[j] = idx[j - 1]
            j -= 1
        idx[j] = i
    out = np.empty(p, dtype=np.int64)
    for a in range(p):
        out[a] = idx[p - 1 - a]
    return out


@nb.njit(cache=True, error_model="numpy")
def _incremental(Jt: FloatArray, K: FloatArray, est: FloatArray, Q: FloatArray, V: FloatArray,
                 sigma: FloatArray, reseed: bool) -> None:
    """Warm-started one-sided Jacobi (Maciejewski & Klein 1989) on B = Jt V; sigma ascending."""
    m, n = Jt.shape
    p = min(m, n)
    tol = est[H_CHECK_TOL]
    B = est_scratch(est, p, n, m)[5]
    for attempt in range(2):
        if reseed or attempt == 1:
            _, _, Vt = np.linalg.svd(Jt, full_matrices=True)
            for i in range(n):
                for j in range(n):
                    V[i, j] = Vt[j, i]
        for i in range(m):
            for j in range(n):
                acc = 0.0
                for k in range(n):
                    acc += Jt[i, k] * V[k, j]
                B[i, j] = acc
        worst = jacobi_sweep(B, V, 1e-3 * tol)
        sweeps = 1
        while worst > tol and sweeps < int(est[H_SWEEPS]):
            worst = jacobi_sweep(B, V, 1e-3 * tol)
            sweeps += 1
        if worst <= tol or reseed or attempt == 1:
            break
        est[H_RESEEDS] += 1.0
    est[H_CHECK] = worst
    norms = np.empty(n)
    for j in range(n):
        acc = 0.0
        for i in range(m):
            acc += B[i, j] * B[i, j]
        norms[j] = math.sqrt(acc)
    order = _largest_ascending(norms, p)  # the p largest column norms, smallest first
    for a in range(p):
        j = order[a]
        sigma[a] = norms[j]
        if m > n:  # Gram space is the joint space: the direction is v_j
            for i in range(p):
                Q[i, a] = V[i, j]
        elif norms[j] > 0.0:
            for i in range(p):
                Q[i, a] = B[i, j] / norms[j]


@nb.njit(cache=True, error_model="numpy")
def estimate(Jt: FloatArray, K: FloatArray, A: FloatArray, trace: float, L: FloatArray,
             shift: float, est: FloatArray) -> tuple[int, float]:
    """Update the estimator state ``est`` for the matrix Jt (Gram factor K, Gram matrix A).

    Returns (c, shift_used): c estimated values are in sigma[:c] (smallest first); for inverse
    iteration L holds the Cholesky factor of A + shift_used I (shift_used = ``shift`` when that
    factorisation succeeded, a small relative shift otherwise); shift_used = -1 when L was not
    formed (exact and incremental estimators).
    """
    m, n = Jt.shape
    p = K.shape[0]
    kind = int(est[H_KIND])
    Q, V, sigma = est_views(est, p, n)
    fresh = est[H_READY] == 0.0
    est[H_READY] = 1.0
    if kind == EXACT:
        seed_from_svd(K, Q, p, sigma)
        est[H_CHECK] = 0.0
        return p, -1.0
    if kind == INCREMENTAL:
        _incremental(Jt, K, est, Q, V, sigma, fresh)
        return p, -1.0
    c = min(int(est[H_COUNT]), p)
    used = shift
    if not cholesky(A, shift, L):
        used = max(shift, DELTA_REL * trace / p + 1e-300)
        if not cholesky(A, used, L):
            used = -1.0
    if fresh or used < 0.0:
        seed_from_svd(K, Q, c, sigma)
        est[H_CHECK] = 0.0
        return c, used
    y, AQ, _, _, _, _ = est_scratch(est, p, n, m)
    res = block_inverse_iteration(A, L, Q, c, int(est[H_ITERS]), sigma, y, AQ)
    cert = est[H_CERT_TOL]
    if cert > 0.0 and res >= 0.0:
        # a lagging estimate (smooth motion, close values) usually certifies after a few more
        # iterations, each far cheaper than the full SVD of a re-seed
        S = _cert_scratch(est, p, n, m)
        extra = 0
        while not certified(A, sigma[0] * sigma[0], trace, cert, S):
            if extra == CERT_EXTRA_ITERATIONS:
                res = -1.0
                break
            res = block_inverse_iteration(A, L, Q, c, 1, sigma, y, AQ)
            extra += 1
            if res < 0.0:
                break
    est[H_CHECK] = res
    if res < 0.0 or res > est[H_CHECK_TOL] * (trace + 1e-300):
        est[H_RESEEDS] += 1.0
        seed_from_svd(K, Q, c, sigma)
    return c, used
