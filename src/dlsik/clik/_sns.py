"""Compiled building blocks of the servo step: a small symmetric eigensolver, the damped solve of
one priority level and the SNS task scale (docs/servo.md).

All functions work in place on caller-provided buffers (no allocation), on the leading
``m x n`` block of their arguments.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray
from dlsik.damping import MANIPULABILITY, schedule_lam2

__all__ = ["jacobi_eig", "jacobi_eig_tol", "gram_rows", "kth_largest", "level_gains", "apply_inverse", "scale_factor"]

# off-diagonal mass, relative to the Frobenius norm, at which the Jacobi sweeps stop
EIG_RTOL = 1e-13
EIG_MAX_SWEEPS = 30
# eigenvalues of A A^T below RANK_RTOL * trace count as zero (null directions of the level)
RANK_RTOL = 1e-12


@nb.njit(cache=True, error_model="numpy")
def jacobi_eig(G: FloatArray, Q: FloatArray, ev: FloatArray, B: FloatArray, m: int, warm: bool) -> None:
    """Eigen-decomposition G = Q diag(ev) Q^T of the symmetric m x m block of G (cyclic Jacobi).

    ``warm``: start from the Q given (the last cycle's vectors: one or two sweeps suffice),
    else from I. ev is not sorted; Q's columns follow it. B (m, m) is scratch.
    """
    jacobi_eig_tol(G, Q, ev, B, m, warm, EIG_RTOL)


@nb.njit(cache=True, error_model="numpy")
def jacobi_eig_tol(G: FloatArray, Q: FloatArray, ev: FloatArray, B: FloatArray, m: int, warm: bool,
                   rtol: float) -> None:
    """:func:`jacobi_eig`, the sweeps stopping at the off-diagonal mass ``rtol`` (relative)."""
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
    for _ in range(EIG_MAX_SWEEPS):
        off = 0.0
        tot = 0.0
        for i in range(m):
            tot += B[i, i] * B[i, i]
            for j in range(i + 1, m):
                off += B[i, j] * B[i, j]
        if off <= rtol * rtol * (tot + 2.0 * off) or not off > 0.0:
            break
        for p in range(m - 1):
            for r in range(p + 1, m):
                _rotate(B, Q, p, r, m)
    for i in range(m):
        ev[i] = B[i, i]


@nb.njit(cache=True, error_model="numpy")
def _orthonormalise(Q: FloatArray, m: int) -> None:
    """Modified Gram-Schmidt on the columns of Q: stops rounding drift of warm-started vectors."""
    for j in range(m):
        for i in range(j):
            d = 0.0
            for k in range(m):
                d += Q[k, i] * Q[k, j]
            for k in range(m):
                Q[k, j] -= d * Q[k, i]
        nrm = 0.0
        for k in range(m):
            nrm += Q[k, j] * Q[k, j]
        nrm = math.sqrt(nrm)
        if nrm < 1e-8:  # lost direction: restart from I
            for i in range(m):
                for k in range(m):
                    Q[i, k] = 1.0 if i == k else 0.0
            return
        for k in range(m):
            Q[k, j] /= nrm


@nb.njit(cache=True, error_model="numpy")
def _qt_times(Q: FloatArray, B: FloatArray, col: FloatArray, m: int) -> None:
    """B <- Q^T B (m x m), column by column with ``col`` as scratch."""
    for j in range(m):
        for i in range(m):
            col[i] = B[i, j]
        for i in range(m):
            acc = 0.0
            for k in range(m):
                acc += Q[k, i] * col[k]
            B[i, j] = acc


@nb.njit(cache=True, error_model="numpy", inline="always")
def _rotate(B: FloatArray, Q: FloatArray, p: int, r: int, m: int) -> None:
    """One Jacobi rotation zeroing B[p, r] (Golub & Van Loan, symmetric Schur 2x2)."""
    bpr = B[p, r]
    if bpr == 0.0:
        return
    theta = (B[r, r] - B[p, p]) / (2.0 * bpr)
    t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1.0))
    c = 1.0 / math.sqrt(t * t + 1.0)
    s = t * c
    B[p, p] -= t * bpr
    B[r, r] += t * bpr
    B[p, r] = 0.0
    B[r, p] = 0.0
    for k in range(m):
        if k != p and k != r:
            bkp = B[k, p]
            bkr = B[k, r]
            B[k, p] = c * bkp - s * bkr
            B[p, k] = B[k, p]
            B[k, r] = s * bkp + c * bkr
            B[r, k] = B[k, r]
        qkp = Q[k, p]
        qkr = Q[k, r]
        Q[k, p] = c * qkp - s * qkr
        Q[k, r] = s * qkp + c * qkr


@nb.njit(cache=True, error_model="numpy")
def gram_rows(A: FloatArray, m: int, n: int, G: FloatArray) -> float:
    """G = A A^T (m x m) for the m x n block of A; returns trace(G)."""
    tr = 0.0
    for i in range(m):
        for j in range(i, m):
            acc = 0.0
            for k in range(n):
                acc += A[i, k] * A[j, k]
            G[i, j] = acc
            G[j, i] = acc
        tr += G[i, i]
    return tr


@nb.njit(cache=True, error_model="numpy")
def kth_largest(ev: FloatArray, m: int, k: int, srt: FloatArray) -> float:
    """sqrt of the k-th largest eigenvalue among ev[:m] (k >= 1; 0 when k > m); srt is scratch."""
    if k < 1 or k > m:
        return 0.0
    for i in range(m):
        srt[i] = ev[i]
    for i in range(1, m):  # insertion sort, descending (m <= a few dozen)
        x = srt[i]
        j = i - 1
        while j >= 0 and srt[j] < x:
            srt[j + 1] = srt[j]
            j -= 1
        srt[j + 1] = x
    return math.sqrt(max(srt[k - 1], 0.0))


@nb.njit(cache=True, error_model="numpy")
def level_gains(ev: FloatArray, m: int, tr: float, sigma: float, kind: int, p0: float, p1: float,
                v_norm: float, filtered: bool, beta2: float, gains: FloatArray) -> float:
    """Per-direction gains g_i = 1 / (s_i^2 + lam_i^2) of the damped inverse; returns lam^2.

    Isotropic: lam_i^2 = lam^2 = schedule(sigma) for every direction. Filtered: each direction
    with s_i inside the band gets its own schedule(s_i), plus beta^2. A direction whose damped
    value is still below RANK_RTOL * trace (an undamped rank loss) gets gain 0: the truncated
    pseudoinverse.
    """
    w = 0.0
    if kind == MANIPULABILITY:
        w = 1.0
        for i in range(m):
            w *= math.sqrt(max(ev[i], 0.0))
    lam2 = schedule_lam2(kind, p0, p1, sigma, v_norm, w)
    tiny = RANK_RTOL * tr + 1e-300
    top = 0.0
    for i in range(m):
        d = max(ev[i], 0.0)
        if filtered:
            li = schedule_lam2(kind, p0, p1, math.sqrt(d), v_norm, w)
            top = max(top, li)
            d += beta2 + li
        else:
            d += lam2
        gains[i] = 1.0 / d if d > tiny else 0.0
    return top if filtered else lam2


@nb.njit(cache=True, error_model="numpy")
def apply_inverse(A: FloatArray, Q: FloatArray, gains: FloatArray, r: FloatArray, m: int, n: int,
                  y: FloatArray, out: FloatArray) -> None:
    """out (n,) = A^T Q diag(gains) Q^T r: the damped least-squares solution of A x = r."""
    for i in range(m):
        acc = 0.0
        for k in range(m):
            acc += Q[k, i] * r[k]
        y[i] = acc * gains[i]
    for j in range(n):
        out[j] = 0.0
    for i in range(m):
        acc = 0.0
        for k in range(m):
            acc += Q[i, k] * y[k]
        for j in range(n):
            out[j] += A[i, j] * acc


@nb.njit(cache=True, error_model="numpy")
def scale_factor(a: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray, n: int,
                 tol: float) -> tuple[float, int]:
    """The largest s in [0, 1] with lo <= s a + b <= hi (Flacco et al. 2015, task scaling factor).

    Returns (s, j): j is the joint whose bound fixes s (-1 when s = 1 is feasible or nothing
    limits s); s = -1 when no s in [0, 1] is feasible.
    """
    s_max = math.inf
    s_min = -math.inf
    crit = -1
    for j in range(n):
        low = lo[j] - b[j]
        high = hi[j] - b[j]
        aj = a[j]
        if aj > 0.0:
            smn = low / aj
            smx = high / aj
        elif aj < 0.0:
            smn = high / aj
            smx = low / aj
        else:
            if low > tol or high < -tol:
                return -1.0, j
            continue
        if smx < s_max:
            s_max = smx
            crit = j
        s_min = max(s_min, smn)
    if s_max >= 1.0:
        return (1.0, -1) if s_min <= 1.0 else (-1.0, crit)
    if s_min > s_max or s_max < 0.0:
        return -1.0, crit
    return s_max, crit
