"""Compiled small dense linear algebra shared by the estimators and the damped solve.

Everything works on the *Gram space* of a matrix: for an m x n matrix J let p = min(m, n) and
K = J (m <= n) or K = J^T (m > n), so K is p x r with p <= r and A = K K^T (p, p) has the
eigenvalues s_i^2 of the p singular values of J. Every kernel trusts its input (shapes and
finiteness are checked at the public boundary).

Reference: docs/theory.md section 1 (Cholesky of J J^T + lam^2 I, two triangular solves) and
section 4 (inverse iteration with a 2x2 Rayleigh-Ritz step). One-sided Jacobi: _jacobi.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from dlsik._typing import FloatArray
from dlsik.singular._views import view1

__all__ = [
    "gram",
    "cholesky",
    "chol_solve",
    "chol_solve_columns",
    "sym2_eig",
    "block_inverse_iteration",
    "seed_from_svd",
]

# Reassociation and contraction only: NaN/inf semantics are kept (the kernels test finiteness).
FAST = {"reassoc", "contract", "nsz"}

# Relative pivot below which a Cholesky factorisation is declared failed (numerically singular).
CHOL_PIVOT_TOL = 1e-14


@nb.njit(cache=True, error_model="numpy", fastmath=FAST)
def gram(K: FloatArray, A: FloatArray) -> float:
    """A <- K K^T for K (p, r); returns trace(A) = |K|_F^2."""
    p, r = K.shape
    for i in range(p):
        for j in range(i + 1):
            acc = 0.0
            for k in range(r):
                acc += K[i, k] * K[j, k]
            A[i, j] = acc
            A[j, i] = acc
    tr = 0.0
    for i in range(p):
        tr += A[i, i]
    return tr


@nb.njit(cache=True, error_model="numpy", fastmath=FAST)
def cholesky(A: FloatArray, shift: float, L: FloatArray, pivot_tol: float = CHOL_PIVOT_TOL) -> bool:
    """Cholesky factor of A + shift I (p, p) into L, in the solve-ready form used here.

    L holds the strictly lower part of the factor and, on its diagonal, the *reciprocals* of
    the factor's diagonal (so the triangular solves multiply instead of divide); the upper
    triangle is not touched. Returns False when a pivot is not positive or falls below
    ``pivot_tol`` (default CHOL_PIVOT_TOL) times the largest diagonal entry (numerically
    singular); ``pivot_tol=0`` is the bare positive-definiteness test.
    """
    p = A.shape[0]
    dmax = 0.0
    for i in range(p):
        dmax = max(dmax, A[i, i] + shift)
    if not dmax > 0.0:
        return False
    tiny = pivot_tol * dmax
    for j in range(p):
        acc = A[j, j] + shift
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > tiny:
            return False
        inv = 1.0 / math.sqrt(acc)
        L[j, j] = inv
        for i in range(j + 1, p):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s * inv
    return True


@nb.njit(cache=True, error_model="numpy", fastmath=FAST)
def chol_solve(L: FloatArray, b: FloatArray, x: FloatArray) -> None:
    """x <- (L L^T)^-1 b by a forward and a backward triangular solve (x may alias b)."""
    p = L.shape[0]
    for i in range(p):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * x[k]
        x[i] = s * L[i, i]
    for i in range(p - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, p):
            s -= L[k, i] * x[k]
        x[i] = s * L[i, i]


@nb.njit(cache=True, error_model="numpy", fastmath=FAST)
def chol_solve_columns(L: FloatArray, Q: FloatArray, c: int) -> None:
    """Q[:, :c] <- (L L^T)^-1 Q[:, :c] in place, c <= 2 columns solved together (more ILP)."""
    p = L.shape[0]
    if c == 1:
        for i in range(p):
            s = Q[i, 0]
            for k in range(i):
                s -= L[i, k] * Q[k, 0]
            Q[i, 0] = s * L[i, i]
        for i in range(p - 1, -1, -1):
            s = Q[i, 0]
            for k in range(i + 1, p):
                s -= L[k, i] * Q[k, 0]
            Q[i, 0] = s * L[i, i]
        return
    for i in range(p):
        s0 = Q[i, 0]
        s1 = Q[i, 1]
        for k in range(i):
            lik = L[i, k]
            s0 -= lik * Q[k, 0]
            s1 -= lik * Q[k, 1]
        d = L[i, i]
        Q[i, 0] = s0 * d
        Q[i, 1] = s1 * d
    for i in range(p - 1, -1, -1):
        s0 = Q[i, 0]
        s1 = Q[i, 1]
        for k in range(i + 1, p):
            lki = L[k, i]
            s0 -= lki * Q[k, 0]
            s1 -= lki * Q[k, 1]
        d = L[i, i]
        Q[i, 0] = s0 * d
        Q[i, 1] = s1 * d


@nb.njit(cache=True, error_model="numpy")
def sym2_eig(a: float, b: float, d: float) -> tuple[float, float, float, float]:
    """Eigen-decomposition of [[a, b], [b, d]]: (theta_small, theta_large, c, s).

    The eigenvector of theta_small is (c, s), that of theta_large is (-s, c).
    """
    half = 0.5 * (a - d)
    rad = math.hypot(half, b)
    mid = 0.5 * (a + d)
    lo = mid - rad
    hi = mid + rad
    if b == 0.0:
        if a <= d:
            return lo, hi, 1.0, 0.0
        return lo, hi, 0.0, 1.0
    # (A - lo I) x = 0 -> x = (b, lo - a) or (lo - d, b); take the better conditioned one
    x0 = b
    x1 = lo - a
    y0 = lo - d
    y1 = b
    if x0 * x0 + x1 * x1 >= y0 * y0 + y1 * y1:
        nrm = math.hypot(x0, x1)
        return lo, hi, x0 / nrm, x1 / nrm
    nrm = math.hypot(y0, y1)
    return lo, hi, y0 / nrm, y1 / nrm


@nb.njit(cache=True, error_model="numpy")
def _normalise(W: FloatArray, j: int) -> float:
    """Scale column j of W to unit length (overflow-safe); returns its norm before scaling
    in units of its largest entry (0 for a zero or non-finite column, left unscaled)."""
    p = W.shape[0]
    amax = 0.0
    for i in range(p):
        amax = max(amax, abs(W[i, j]))
    if not (amax > 0.0 and math.isfinite(amax)):
        return 0.0
    inv = 1.0 / amax
    nrm = 0.0
    for i in range(p):
        W[i, j] *= inv
        nrm += W[i, j] * W[i, j]
    nrm = math.sqrt(nrm)
    inv = 1.0 / nrm
    for i in range(p):
        W[i, j] *= inv
    return nrm * amax


@nb.njit(cache=True, error_model="numpy", fastmath=FAST)
def block_inverse_iteration(
    A: FloatArray, L: FloatArray, Q: FloatArray, c: int, iterations: int, sigma: FloatArray,
    y: FloatArray, AQ: FloatArray,
) -> float:
    """Inverse iteration on M = L L^T for the c (1 or 2) smallest eigenpairs of A (p, p).

    Each iteration: W = M^-1 Q (two triangular solves per column), orthonormalise (Gram-
    Schmidt twice), then the c x c Rayleigh-Ritz problem Q^T A Q, whose eigenvectors rotate Q.
    sigma[:c] <- sqrt(Ritz values), smallest first. Q (p, >= c) is updated in place;
    y (p,) and AQ (p, 2) are scratch.

    Returns the largest residual |A q_j - theta_j q_j| (the self-check quantity), or -1 when
    the iteration broke down (a zero or non-finite iterate).
    """
    p = A.shape[0]
    for _ in range(iterations):
        chol_solve_columns(L, Q, c)
        if not _normalise(Q, 0) > 0.0:
            return -1.0
        if c == 2:
            if not _normalise(Q, 1) > 0.0:
                return -1.0
            for _twice in range(2):  # Gram-Schmidt twice is enough (Kahan)
                dot = 0.0
                for i in range(p):
                    dot += Q[i, 0] * Q[i, 1]
                for i in range(p):
                    Q[i, 1] -= dot * Q[i, 0]
                if not _normalise(Q, 1) > 1e-14:
                    return -1.0
    # AQ = A Q once; the Ritz rotation is applied to both Q and AQ (A is linear)
    for a in range(c):
        for i in range(p):
            acc = 0.0
            for k in range(p):
                acc += A[i, k] * Q[k, a]
            AQ[i, a] = acc
    g00 = 0.0
    g01 = 0.0
    g11 = 0.0
    for i in range(p):
        g00 += Q[i, 0] * AQ[i, 0]
    if c == 1:
        sigma[0] = math.sqrt(max(g00, 0.0))
        theta0 = g00
        theta1 = 0.0
    else:
        for i in range(p):
            g01 += 0.5 * (Q[i, 0] * AQ[i, 1] + Q[i, 1] * AQ[i, 0])
            g11 += Q[i, 1] * AQ[i, 1]
        theta0, theta1, cs, sn = sym2_eig(g00, g01, g11)
        for i in range(p):
            q0 = Q[i, 0]
            q1 = Q[i, 1]
            Q[i, 0] = cs * q0 + sn * q1
            Q[i, 1] = -sn * q0 + cs * q1
            a0 = AQ[i, 0]
            a1 = AQ[i, 1]
            AQ[i, 0] = cs * a0 + sn * a1
            AQ[i, 1] = -sn * a0 + cs * a1
        sigma[0] = math.sqrt(max(theta0, 0.0))
        sigma[1] = math.sqrt(max(theta1, 0.0))
    res = 0.0
    for a in range(c):
        theta = theta0 if a == 0 else theta1
        r2 = 0.0
        for i in range(p):
            d = AQ[i, a] - theta * Q[i, a]
            r2 += d * d
        res = max(res, r2)
    return math.sqrt(res)


@nb.njit(cache=True, error_model="numpy")
def seed_from_svd(K: FloatArray, Q: FloatArray, c: int, sigma: FloatArray) -> None:
    """Q[:, j] <- the left singular vector of K (p, r) of the (j+1)-th smallest value; sigma too."""
    p = K.shape[0]
    U, s, _ = np.linalg.svd(K, full_matrices=False)
    for j in range(c):
        col = p - 1 - j
        sigma[j] = s[col]
        for i in range(p):
            Q[i, j] = U[i, col]
