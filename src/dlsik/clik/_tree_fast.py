"""Compiled shortcuts of the servo step for a main task of more than 6 rows (a tree's stacked
frame tasks, m0 = 6 k; docs/trees.md, "One compiled call per cycle").

A chain's step (m0 = 6) never takes them: its results stay as they were, bit for bit. For
m0 > 6 the m0 x m0 eigen-decomposition of each SNS iteration is the step's largest cost; with
an isotropic damping (every direction damped by the same lam^2) and a Gram matrix of full rank
the solve does not need the eigenvectors, only the smallest eigenvalue (for the schedule):

- the Jacobi sweeps stop at a looser off-diagonal mass (:data:`EIG_LOOSE`): the eigenvalues
  are then exact to the square of it (second order), which is all the schedule reads; and
  they skip the rotations of entries too small to matter (:func:`jacobi_loose`);
- the damped solve ``x = A^T (A A^T + lam^2 I)^-1 r`` takes the Cholesky factor of
  ``A A^T + lam^2 I`` (:func:`chol_factor`, :func:`chol_apply`), exact to rounding whatever the
  accuracy of the eigenvectors;
- in the SNS iterations after the first (a joint saturated: G loses a column's share), the
  eigenvalues are not needed at all when the bound lambda_min >= 1 / trace(G^-1) (from the
  Cholesky factor, :func:`chol_inv_frob2`) already puts the smallest singular value where the
  schedule gives its far-from-singular lam^2 (SigmaBand: sigma >= eps; VelocityBound:
  sigma >= |v| / qd_max; Constant: any): the schedule's value is then known exactly;
- the lower levels' null-space basis of the main task is the trailing columns of the
  Householder QR of the free columns of A^T (:func:`qr_null`), with a bound on the smallest
  eigenvalue of A A^T (1 / trace((A A^T)^-1)) that proves the full rank the QR needs; when it
  does not, the caller falls back to the eigen-decomposition (:func:`dlsik.clik._null.complement`).

Both give, to rounding, what the eigen-decomposition gives: the same damped solve, and a basis
of the same null space (the lower levels' solution does not depend on the basis chosen).
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray
from dlsik.clik._sns import EIG_MAX_SWEEPS, RANK_RTOL, _orthonormalise, _qt_times, _rotate

__all__ = ["EIG_LOOSE", "chol_apply", "chol_factor", "chol_inv_frob2", "jacobi_loose", "qr_null"]

# off-diagonal mass, relative to the Frobenius norm, at which the Jacobi sweeps of the shortcut stop
EIG_LOOSE = 1e-7


@nb.njit(cache=True, error_model="numpy")
def chol_factor(G: FloatArray, lam2: float, m: int, Lf: FloatArray) -> bool:
    """Lower Cholesky factor Lf (m, m) of G + lam2 I; False when a pivot is not positive."""
    for j in range(m):
        d = G[j, j] + lam2
        for k in range(j):
            d -= Lf[j, k] * Lf[j, k]
        if not d > 0.0:
            return False
        d = math.sqrt(d)
        Lf[j, j] = d
        inv = 1.0 / d
        for i in range(j + 1, m):
            acc = G[i, j]
            for k in range(j):
                acc -= Lf[i, k] * Lf[j, k]
            Lf[i, j] = acc * inv
    return True


@nb.njit(cache=True, error_model="numpy")
def chol_apply(A: FloatArray, Lf: FloatArray, r: FloatArray, m: int, n: int, y: FloatArray,
               out: FloatArray) -> None:
    """out (n,) = A^T (Lf Lf^T)^-1 r: the damped least-squares solution of A x = r."""
    for i in range(m):  # Lf z = r
        acc = r[i]
        for k in range(i):
            acc -= Lf[i, k] * y[k]
        y[i] = acc / Lf[i, i]
    for i in range(m - 1, -1, -1):  # Lf^T y = z
        acc = y[i]
        for k in range(i + 1, m):
            acc -= Lf[k, i] * y[k]
        y[i] = acc / Lf[i, i]
    for j in range(n):
        out[j] = 0.0
    for i in range(m):
        yi = y[i]
        for j in range(n):
            out[j] += A[i, j] * yi


@nb.njit(cache=True, error_model="numpy")
def qr_null(A: FloatArray, free: FloatArray, m: int, n: int, X: FloatArray, Z: FloatArray, beta: FloatArray,
            idx: FloatArray, d: FloatArray, x: FloatArray) -> int:
    """Orthonormal basis Z (n, r) of {x : A x = 0, x_j = 0 for joints not free}, r = nf - m, from
    the Householder QR of the free columns of A^T (nf, m): A^T = Q R, Z = Q[:, m:] on the free
    joints. Returns r, or -1 when A A^T (m x m, A's non-free columns zero) is not proved of full
    rank: lambda_min >= 1 / trace((A A^T)^-1) = 1 / |R^-1|_F^2 must exceed RANK_RTOL trace(A A^T)
    (the rank test of :func:`dlsik.clik._null.complement`). Scratch: X (m, n) the columns of A^T
    as rows (then the reflectors), beta, idx, d, x (n,).
    """
    nf = 0
    tr = 0.0
    for j in range(n):
        if free[j] != 0.0:
            idx[nf] = j
            nf += 1
    if nf < m:
        return -1
    for k in range(m):
        for c in range(nf):
            v = A[k, int(idx[c])]
            X[k, c] = v
            tr += v * v
    for k in range(m):  # reflector k on X[k, k:nf] (column k of A^T below the diagonal)
        nrm = 0.0
        for i in range(k, nf):
            nrm += X[k, i] * X[k, i]
        nrm = math.sqrt(nrm)
        if not nrm > 0.0:
            return -1
        alpha = -nrm if X[k, k] >= 0.0 else nrm
        X[k, k] -= alpha  # v = x - alpha e_1, |v|^2 = 2 nrm (nrm + |x_0|)
        vv = 2.0 * nrm * (nrm + abs(X[k, k] + alpha))
        beta[k] = 2.0 / vv
        d[k] = alpha
        for j in range(k + 1, m):
            acc = 0.0
            for i in range(k, nf):
                acc += X[k, i] * X[j, i]
            f = beta[k] * acc
            for i in range(k, nf):
                X[j, i] -= f * X[k, i]
    # |R^-1|_F^2 column by column (R[i, j] = X[j, i] above the diagonal, d[i] on it)
    tiny = RANK_RTOL * tr + 1e-300
    inv2 = 0.0
    for j in range(m):
        for i in range(j, -1, -1):  # R x = e_j
            acc = 1.0 if i == j else 0.0
            for k in range(i + 1, j + 1):
                acc -= X[k, i] * x[k]
            x[i] = acc / d[i]
            inv2 += x[i] * x[i]
    if not inv2 * tiny < 1.0:
        return -1
    r = nf - m
    for c in range(r):  # Q e_(m + c) = H_0 H_1 ... H_(m-1) e_(m + c)
        for i in range(nf):
            x[i] = 1.0 if i == m + c else 0.0
        for k in range(m - 1, -1, -1):
            acc = 0.0
            for i in range(k, nf):
                acc += X[k, i] * x[i]
            f = beta[k] * acc
            for i in range(k, nf):
                x[i] -= f * X[k, i]
        for j in range(n):
            Z[j, c] = 0.0
        for i in range(nf):
            Z[int(idx[i]), c] = x[i]
    return r


@nb.njit(cache=True, error_model="numpy")
def chol_inv_frob2(Lf: FloatArray, m: int, x: FloatArray) -> float:
    """|Lf^-1|_F^2 = trace((Lf Lf^T)^-1): 1 / it bounds the smallest eigenvalue of Lf Lf^T from
    below (lambda_min >= 1 / sum_i 1 / lambda_i). x (m,) is scratch."""
    tot = 0.0
    for j in range(m):  # Lf x = e_j
        for i in range(j, m):
            acc = 1.0 if i == j else 0.0
            for k in range(j, i):
                acc -= Lf[i, k] * x[k]
            x[i] = acc / Lf[i, i]
            tot += x[i] * x[i]
    return tot


@nb.njit(cache=True, error_model="numpy")
def jacobi_loose(G: FloatArray, Q: FloatArray, ev: FloatArray, B: FloatArray, m: int, warm: bool) -> None:
    """:func:`dlsik.clik._sns.jacobi_eig` stopping at the off-diagonal mass EIG_LOOSE, as a
    threshold Jacobi: a rotation whose entry b_pr has b_pr^2 <= EIG_LOOSE^2 |diag B|^2 / m^2 is
    skipped (all of them together stay below the stopping mass), so that a warm start whose
    off-diagonal mass sits in a few pairs (near-equal eigenvalues) rotates only those."""
    if not warm:
        for i in range(m):
            for j in range(m):
                Q[i, j] = 1.0 if i == j else 0.0
    else:
        _orthonormalise(Q, m)
    for i in range(m):  # B = Q^T (G Q)
        for j in range(m):
            acc = 0.0
            for k in range(m):
                acc += G[i, k] * Q[k, j]
            B[i, j] = acc
    _qt_times(Q, B, ev, m)
    for i in range(m):  # symmetric to rounding
        for j in range(i + 1, m):
            x = 0.5 * (B[i, j] + B[j, i])
            B[i, j] = x
            B[j, i] = x
    rtol2 = EIG_LOOSE * EIG_LOOSE
    for _ in range(EIG_MAX_SWEEPS):
        off = 0.0
        tot = 0.0
        for i in range(m):
            tot += B[i, i] * B[i, i]
            for j in range(i + 1, m):
                off += B[i, j] * B[i, j]
        if off <= rtol2 * (tot + 2.0 * off) or not off > 0.0:
            break
        thr = rtol2 * tot / (m * m)
        for p in range(m - 1):
            for r in range(p + 1, m):
                if B[p, r] * B[p, r] > thr:
                    _rotate(B, Q, p, r, m)
    for i in range(m):
        ev[i] = B[i, i]
