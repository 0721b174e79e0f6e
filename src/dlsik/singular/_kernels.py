"""Compiled estimator updates: one kernel serves the standalone estimators and the damped solve.

An estimator's state is an int64 header ``ie`` and a float64 array ``est`` whose named blocks
(Q, V, sigma and scratch) are laid out in :mod:`dlsik.singular._layout`; kernels read them as
``s = est_blocks(est, m, n)``, ``s.Q``, ``s.sigma``.

Gram space: K = J (m <= n) or J^T (m > n), p = min(m, n), A = K K^T (see _linalg).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.singular._jacobi import jacobi_sweep
from dlsik.singular._layout import (E_COUNT, E_ITERS, E_KIND, E_READY, E_RESEEDS, E_SWEEPS, F_CERT_TOL,
                                    F_CHECK, F_CHECK_TOL, EstBlocks, est_blocks)
from dlsik.singular._linalg import block_inverse_iteration, cholesky, seed_from_svd

__all__ = ["estimate", "certified", "EXACT", "INCREMENTAL", "INVERSE_ITERATION"]

EXACT = 0
INCREMENTAL = 1
INVERSE_ITERATION = 2

# Shift of the estimator's factorisation, relative to trace(A) / p, when J J^T itself is singular.
DELTA_REL = 1e-12
# Floor of the certificate's tolerance on sigma^2, relative to trace(A): below it the rounding
# of a p x p Cholesky factorisation (about p eps trace(A)) decides, not the estimate.
CERT_ABS = 1e-14
# Inverse iterations tried after a failed certificate before the full SVD re-seed.
CERT_EXTRA_ITERATIONS = 4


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
def _incremental(Jt: FloatArray, ie: IntArray, est: FloatArray, s: EstBlocks, reseed: bool) -> None:
    """Warm-started one-sided Jacobi (Maciejewski & Klein 1989) on B = Jt V; sigma ascending."""
    m, n = Jt.shape
    p = min(m, n)
    tol = est[F_CHECK_TOL]
    Q = s.Q
    V = s.V
    sigma = s.sigma
    B = s.B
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
        while worst > tol and sweeps < ie[E_SWEEPS]:
            worst = jacobi_sweep(B, V, 1e-3 * tol)
            sweeps += 1
        if worst <= tol or reseed or attempt == 1:
            break
        ie[E_RESEEDS] += 1
    est[F_CHECK] = worst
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
             shift: float, ie: IntArray, est: FloatArray) -> tuple[int, float]:
    """Update the estimator state (``ie``, ``est``) for the matrix Jt (Gram factor K, Gram matrix A).

    Returns (c, shift_used): c estimated values are in sigma[:c] (smallest first); for inverse
    iteration L holds the Cholesky factor of A + shift_used I (shift_used = ``shift`` when that
    factorisation succeeded, a small relative shift otherwise); shift_used = -1 when L was not
    formed (exact and incremental estimators).
    """
    m, n = Jt.shape
    p = K.shape[0]
    kind = ie[E_KIND]
    s = est_blocks(est, m, n)
    Q = s.Q
    sigma = s.sigma
    fresh = ie[E_READY] == 0
    ie[E_READY] = 1
    if kind == EXACT:
        seed_from_svd(K, Q, p, sigma)
        est[F_CHECK] = 0.0
        return p, -1.0
    if kind == INCREMENTAL:
        _incremental(Jt, ie, est, s, fresh)
        return p, -1.0
    c = min(ie[E_COUNT], p)
    used = shift
    if not cholesky(A, shift, L):
        used = max(shift, DELTA_REL * trace / p + 1e-300)
        if not cholesky(A, used, L):
            used = -1.0
    if fresh or used < 0.0:
        seed_from_svd(K, Q, c, sigma)
        est[F_CHECK] = 0.0
        return c, used
    res = block_inverse_iteration(A, L, Q, c, ie[E_ITERS], sigma, s.y, s.AQ)
    cert = est[F_CERT_TOL]
    if cert > 0.0 and res >= 0.0:
        # a lagging estimate (smooth motion, close values) usually certifies after a few more
        # iterations, each far cheaper than the full SVD of a re-seed
        extra = 0
        while not certified(A, sigma[0] * sigma[0], trace, cert, s.S):
            if extra == CERT_EXTRA_ITERATIONS:
                res = -1.0
                break
            res = block_inverse_iteration(A, L, Q, c, 1, sigma, s.y, s.AQ)
            extra += 1
            if res < 0.0:
                break
    est[F_CHECK] = res
    if res < 0.0 or res > est[F_CHECK_TOL] * (trace + 1e-300):
        ie[E_RESEEDS] += 1
        seed_from_svd(K, Q, c, sigma)
    return c, used
