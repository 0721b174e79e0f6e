"""The exact-SVD paths of the damped solve: the truncated-SVD step, the pseudoinverse, and the
solve of a badly scaled J (docs/theory.md sections 1-4; used by :mod:`dlsik.inverse._kernels`).

``svd_step`` is taken when the damped matrix is numerically singular (lam = 0 at rank loss)
or the schedule needs the exact values (OptimalVelocityBound); ``_extreme_solve`` when max |J_ij|
is outside [SCALE_LOW, SCALE_HIGH], where the squares in J J^T could over- or underflow.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.damping import OPTIMAL, VELOCITY_BOUND, optimal_lam2, schedule_lam2
from dlsik.inverse._layout import (F_BETA2, F_LAM2, F_P0, F_P1, F_RCOND, I_FALLBACKS, I_FILTERED, I_KIND, I_PATH,
                                   PATH_SVD)
from dlsik.singular._layout import E_READY

__all__ = ["svd_step", "pinv_kernel", "ERR_NONFINITE", "ERR_SHAPE", "ERR_RANGE"]


@nb.njit(cache=True, error_model="numpy")
def svd_step(K: FloatArray, tall: bool, vt: FloatArray, lam2_iso: float, lam2_dir: FloatArray,
             rcond: float, kind: int, qd_max: float) -> tuple[FloatArray, float]:
    """The SVD path: dq_t = sum_i s_i / (s_i^2 + lam2_iso + lam2_dir[i]) (u_i^T vt) v_i.

    lam2_dir[j] damps the (j+1)-th smallest value (filtered mode); for kind == OPTIMAL lam2_iso
    is replaced by the least damping meeting |dq_t| <= qd_max. Undamped directions with
    s_i <= rcond s_1 are dropped (truncated pseudoinverse). Returns (dq_t (n,), lam2_iso).
    """
    p, r = K.shape
    U, s, Vt = np.linalg.svd(K, full_matrices=False)
    g = np.empty(p)  # g = (left singular vectors of Jt)^T vt
    for i in range(p):
        acc = 0.0
        if tall:  # Jt = Vt^T S U^T: left vectors are the rows of Vt
            for k in range(r):
                acc += Vt[i, k] * vt[k]
        else:
            for k in range(p):
                acc += U[k, i] * vt[k]
        g[i] = acc
    if kind == OPTIMAL:
        lam2_iso = optimal_lam2(s, g, qd_max, rcond)
    cut = rcond * s[0] if p > 0 else 0.0
    nq = p if tall else r
    dq = np.zeros(nq)
    for i in range(p):
        extra = lam2_iso + (lam2_dir[p - 1 - i] if p - 1 - i < lam2_dir.shape[0] else 0.0)
        if not s[i] > 0.0 or (extra == 0.0 and s[i] <= cut):
            continue
        gain = g[i] / (s[i] + extra / s[i])  # = s / (s^2 + lam^2), without squaring s
        if tall:
            for k in range(p):
                dq[k] += gain * U[k, i]
        else:
            for k in range(r):
                dq[k] += gain * Vt[i, k]
    return dq, lam2_iso


@nb.njit(cache=True, error_model="numpy")
def pinv_kernel(J: FloatArray, rcond: float) -> FloatArray:
    """Truncated pseudoinverse J^+ (n, m): singular values <= rcond s_1 are dropped."""
    m, n = J.shape
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    k = s.shape[0]
    out = np.zeros((n, m))
    cut = rcond * s[0] if k > 0 else 0.0
    for i in range(k):
        if s[i] <= cut or s[i] == 0.0:
            continue
        inv = 1.0 / s[i]
        for a in range(n):
            va = Vt[i, a] * inv
            for b in range(m):
                out[a, b] += va * U[b, i]
    return out


ERR_NONFINITE = -1.0
ERR_SHAPE = -2.0
ERR_RANGE = -3.0  # finite input whose result is not representable (overflow / underflow)
# Bound of the velocity-bound schedules checked on the exact-SVD path: |dq_t| <= qd_max (1 + this).
BOUND_RTOL = 1e-9


@nb.njit(cache=True, error_model="numpy")
def _result_ok(dq: FloatArray, sig: FloatArray, lam2: float) -> bool:
    """dq, the estimates and lam2 are all finite (so the solve returns them, else ERR_RANGE)."""
    if not (0.0 <= lam2 <= 1.7976931348623157e308):
        return False
    for j in range(dq.shape[0]):
        if not abs(dq[j]) <= 1.7976931348623157e308:
            return False
    for j in range(sig.shape[0]):
        if not (0.0 <= sig[j] <= 1.7976931348623157e308):
            return False
    return True


@nb.njit(cache=True, error_model="numpy")
def _finite_max_abs(X: FloatArray) -> float:
    """max |X_ij| of a 2-D array, or -1 when an entry is NaN or infinite (one pass)."""
    big = 0.0
    for i in range(X.shape[0]):
        for j in range(X.shape[1]):
            a = abs(X[i, j])
            if not a <= 1.7976931348623157e308:
                return -1.0
            big = max(big, a)
    return big


@nb.njit(cache=True, error_model="numpy")
def _norm(x: FloatArray) -> float:
    """|x| without overflow or underflow of the squares."""
    acc = 0.0
    for i in range(x.shape[0]):
        acc += x[i] * x[i]
    if 1e-290 < acc < 1e290:
        return math.sqrt(acc)
    big = 0.0
    for i in range(x.shape[0]):
        big = max(big, abs(x[i]))
    if not big > 0.0:
        return 0.0
    acc = 0.0
    for i in range(x.shape[0]):
        acc += (x[i] / big) ** 2
    return big * math.sqrt(acc)


@nb.njit(cache=True, error_model="numpy")
def _extreme_solve(K: FloatArray, tall: bool, vt: FloatArray, iw: IntArray, ws: FloatArray,
                   ie: IntArray, dq: FloatArray, sig: FloatArray, jwi: FloatArray, cols: IntArray,
                   weighted: bool) -> float:
    """Entries of J beyond [SCALE_LOW, SCALE_HIGH]: exact SVD, scale-safe gains (rare path).

    The estimator is told to re-seed on the next call; the result is the same damped least
    squares (same schedule, same mode) computed without squaring J.
    """
    p = K.shape[0]
    s = np.linalg.svd(K, full_matrices=False)[1]
    c = sig.shape[0]
    for j in range(c):
        sig[j] = s[p - 1 - j]
    kind = iw[I_KIND]
    p0 = ws[F_P0]
    p1 = ws[F_P1]
    v_norm = _norm(vt)
    lam2_dir = np.zeros(c)
    lam2 = 0.0
    lam2_iso = 0.0
    if iw[I_FILTERED] != 0:
        lam2_iso = ws[F_BETA2]
        for j in range(c):
            lam2_dir[j] = schedule_lam2(kind, p0, p1, sig[j], v_norm, 0.0)
            lam2 = max(lam2, lam2_dir[j])
    elif kind != OPTIMAL:
        w = 1.0
        for i in range(p):
            if s[i] == 0.0:  # rank-deficient: w = 0 (not inf * 0 = NaN when the others are huge)
                w = 0.0
                break
            w *= s[i]
        lam2 = schedule_lam2(kind, p0, p1, sig[0], v_norm, w)
        lam2_iso = lam2
    dqt, lam2_iso = svd_step(K, tall, vt, lam2_iso, lam2_dir, ws[F_RCOND], kind, p0)
    if kind == OPTIMAL:
        lam2 = lam2_iso
    N = dq.shape[0]
    if weighted:
        for j in range(N):
            dq[j] = 0.0
        for j in range(dqt.shape[0]):
            dq[cols[j]] = jwi[j] * dqt[j]
    else:
        for j in range(N):
            dq[j] = dqt[j]
    ie[E_READY] = 0
    if not _result_ok(dq, sig, lam2):
        return ERR_RANGE
    if kind == VELOCITY_BOUND or kind == OPTIMAL:  # exact s here: the bound must hold
        if _norm(dqt) > p0 * (1.0 + BOUND_RTOL):
            return ERR_RANGE  # lam^2 under- or overflowed: the bound is not representable
    ws[F_LAM2] = lam2
    iw[I_PATH] = PATH_SVD
    iw[I_FALLBACKS] += 1
    return lam2
