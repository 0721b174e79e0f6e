"""The compiled damped least-squares solve: weights, estimate, schedule, factor, solve in one call.

docs/theory.md sections 1-4. With Jt = W J Wq^+ (W = diag(task weights), Wq^+ the pseudoinverse of
diag(joint weights): 1/w_j, or 0 for a frozen joint) and vt = W v, restricted to the active
rows (task weight > 0) and columns (joint weight > 0), so that an ignored coordinate or a
frozen joint is not mistaken for a singularity:

    isotropic:  dq = Wq^+ Jt^T (Jt Jt^T + lam^2 I)^-1 vt
    filtered:   dq = Wq^+ Jt^T (Jt Jt^T + beta^2 I + sum_i lam_i^2 u_i u_i^T)^-1 vt

computed in the Gram space of Jt (K = Jt or Jt^T, p = min(m, n); see singular._linalg) by one
Cholesky factorisation and two triangular solves. For inverse iteration the estimator runs on
the factor of A + lam_prev^2 I; when the schedule then gives the same lam^2 (outside the band,
or at saturation) that factor is reused, otherwise A + lam^2 I is factored again. When the
damped matrix is numerically singular (lam = 0 at rank loss) the truncated-SVD path is used:
per direction gain s_i / (s_i^2 + lam_i^2), and 0 for s_i <= rcond s_1 without damping.

State: an int64 array ``iw`` and a float64 array ``ws`` whose headers and named blocks are laid
out in :mod:`dlsik.inverse._layout`, each followed by the estimator's state.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.damping import MANIPULABILITY, OPTIMAL, schedule_lam2
from dlsik.inverse._layout import (F_BETA2, F_LAM2, F_P0, F_P1, F_RCOND, I_FALLBACKS, I_FILTERED, I_KIND, I_M,
                                   I_MA, I_N, I_NA, I_PATH, I_WEIGHTED, PATH_FACTOR, PATH_SHARED, PATH_SVD,
                                   dls_blocks, dls_indices, iw_size, ws_size)
from dlsik.inverse._svd_path import (ERR_NONFINITE, ERR_RANGE, ERR_SHAPE, _extreme_solve, _finite_max_abs, _norm,
                                     _result_ok, svd_step)
from dlsik.singular._kernels import estimate
from dlsik.singular._layout import E_INTS, E_M, E_N, E_OUT, E_READY, est_blocks
from dlsik.singular.estimators import SCALE_HIGH, SCALE_LOW
from dlsik.singular._linalg import chol_solve, cholesky, gram
from dlsik.singular._views import all_finite, view1, view2

__all__ = ["dls_solve", "ERR_NONFINITE", "ERR_RANGE", "ERR_SHAPE", "PATH_SHARED", "PATH_FACTOR", "PATH_SVD"]

# With lam = 0, the Cholesky path is used only when s_min > CHOL_RCOND |J|_F (else the SVD).
CHOL_RCOND = 1e-4
# Outside [SCALE_LOW, SCALE_HIGH] of max |J_ij| the squares in J J^T could over/underflow:
# the solve then takes the exact-SVD path (_extreme_solve).


@nb.njit(cache=True, error_model="numpy")
def _manipulability(A: FloatArray, L2: FloatArray) -> float:
    """w = sqrt(det A) from a Cholesky factor (0 when A is numerically singular)."""
    if not cholesky(A, 0.0, L2):
        return 0.0
    w = 1.0
    for i in range(A.shape[0]):
        w /= L2[i, i]  # the factor's diagonal holds reciprocals
    return w


_SOLVE_SIG = nb.float64(nb.float64[:, ::1], nb.float64[::1], nb.int64[::1], nb.float64[::1],
                        nb.float64[::1], nb.float64[::1])


@nb.njit(cache=True, error_model="numpy")  # compiled on first use for _SOLVE_SIG only
def dls_solve(J: FloatArray, v: FloatArray, ibuf: IntArray, buf: FloatArray, dq: FloatArray,
              sig: FloatArray) -> float:
    """One damped solve: dq (n,) and sig (c,) are written; returns lam2.

    ``ibuf`` holds the inverse's ``iw`` followed by the estimator's ``ie``, ``buf`` the
    inverse's ``ws`` followed by the estimator's ``est`` (one array of each type: fewer
    arguments to convert per call). Returns ERR_SHAPE when the shapes differ from the ones the
    state was built for and ERR_NONFINITE when J or v holds NaN or infinity (nothing is written
    then); ERR_RANGE when the input is finite but the result is not representable (dq, lam2 or
    an estimate overflowed, or a velocity bound underflowed).
    """
    M, N = J.shape
    ws = view1(buf, 0, buf.shape[0])  # reference-count-free aliases of the arguments
    J = view2(J, 0, M, N)
    v = view1(v, 0, v.shape[0])
    dq = view1(dq, 0, dq.shape[0])
    sig = view1(sig, 0, sig.shape[0])
    iw = view1(ibuf, 0, ibuf.shape[0])
    m = iw[I_MA]
    n = iw[I_NA]
    if not (m > 0 and n > 0) or iw_size(m, n) + E_INTS > ibuf.shape[0]:
        return ERR_SHAPE
    o_est = ws_size(m, n)
    est = view1(buf, o_est, buf.shape[0] - o_est)
    ie = view1(ibuf, iw_size(m, n), ibuf.shape[0] - iw_size(m, n))
    if (M != iw[I_M] or N != iw[I_N] or v.shape[0] != M or dq.shape[0] != N
            or m != ie[E_M] or n != ie[E_N] or sig.shape[0] != ie[E_OUT]):
        return ERR_SHAPE
    amax = _finite_max_abs(J)
    if amax < 0.0 or not all_finite(v):
        return ERR_NONFINITE
    p = min(m, n)
    tall = m > n
    s = dls_blocks(ws, m, n)
    rows, cols = dls_indices(iw, m, n)
    jwi = s.jwi
    b = s.b
    lam2_dir = s.lam2_dir
    L = s.L
    L2 = s.L2
    weighted = iw[I_WEIGHTED] != 0
    Jt = J
    vt = v
    out = dq
    if weighted:  # Jt = W J Wq^+ on the active rows and columns only
        tw = s.tw
        Jw = s.Jt
        vw = s.vt
        for i in range(m):
            ri = rows[i]
            wi = tw[i]
            vw[i] = wi * v[ri]
            for j in range(n):
                Jw[i, j] = wi * J[ri, cols[j]] * jwi[j]
        Jt = Jw
        vt = vw
        out = s.dq_t
    K = Jt
    if tall:
        Kb = s.K
        for i in range(m):
            for j in range(n):
                Kb[j, i] = Jt[i, j]
        K = Kb
    if weighted:
        amax = _finite_max_abs(Jt)
    if amax > 0.0 and not (SCALE_LOW < amax < SCALE_HIGH):
        return _extreme_solve(K, tall, vt, iw, ws, ie, dq, sig, jwi, cols, weighted)
    A = s.A
    tr = gram(K, A)
    filtered = iw[I_FILTERED] != 0
    beta2 = ws[F_BETA2]
    shift = beta2 if filtered else ws[F_LAM2]
    c, used = estimate(Jt, K, A, tr, L, shift, ie, est)
    e = est_blocks(est, m, n)
    Q = e.Q
    sigma = e.sigma
    kind = iw[I_KIND]
    p0 = ws[F_P0]
    p1 = ws[F_P1]
    v_norm = _norm(vt)
    if tall:  # b = Jt^T vt
        for i in range(p):
            acc = 0.0
            for k in range(m):
                acc += K[i, k] * vt[k]
            b[i] = acc
    else:
        for i in range(p):
            b[i] = vt[i]
    for j in range(p):
        lam2_dir[j] = 0.0
    use_svd = False
    path = PATH_FACTOR
    lam2 = 0.0
    if kind == OPTIMAL:
        use_svd = True
    elif filtered:
        for j in range(c):
            lam2_dir[j] = schedule_lam2(kind, p0, p1, sigma[j], v_norm, 0.0)
            lam2 = max(lam2, lam2_dir[j])
        for i in range(p):
            for k in range(p):
                acc = A[i, k]
                for j in range(c):
                    acc += lam2_dir[j] * Q[i, j] * Q[k, j]
                L2[i, k] = acc  # the filtered matrix, factored into L below
        if not cholesky(L2, beta2, L):
            use_svd = True
    else:
        w = _manipulability(A, L2) if kind == MANIPULABILITY else 0.0
        lam2 = schedule_lam2(kind, p0, p1, sigma[0], v_norm, w)
        if lam2 == 0.0 and sigma[0] <= CHOL_RCOND * math.sqrt(tr):
            use_svd = True
        elif used >= 0.0 and used == lam2:
            path = PATH_SHARED
        elif not cholesky(A, lam2, L):
            use_svd = True
    if use_svd:
        lam2_iso = beta2 if filtered else lam2
        dqt, lam2_iso = svd_step(K, tall, vt, lam2_iso, view1(lam2_dir, 0, c), ws[F_RCOND], kind, p0)
        if kind == OPTIMAL:
            lam2 = lam2_iso
        else:
            iw[I_FALLBACKS] += 1
        path = PATH_SVD
        for j in range(n):
            out[j] = dqt[j]
    else:
        chol_solve(L, b, b)
        if tall:
            for j in range(n):
                out[j] = b[j]
        else:
            for j in range(n):
                out[j] = 0.0
            for k in range(p):
                bk = b[k]
                for j in range(n):
                    out[j] += K[k, j] * bk
    if weighted:  # dq = Wq^+ dq_t, scattered to the active joints; frozen joints stay 0
        for j in range(N):
            dq[j] = 0.0
        for j in range(n):
            dq[cols[j]] = jwi[j] * out[j]
    for j in range(c):
        sig[j] = sigma[j]
    if not _result_ok(dq, sig, lam2):
        ie[E_READY] = 0  # the estimator state may hold overflowed values: re-seed next time
        return ERR_RANGE
    ws[F_LAM2] = lam2
    iw[I_PATH] = path
    return lam2
