"""Compiled lower priority levels of the servo step (docs/servo.md, section 3).

Each level is solved in an orthonormal basis Z of the null space the levels above leave on
the free joints (:mod:`dlsik.clik._null`), damped by its own schedule; joints it would push past
a bound are held, and its contribution is scaled to stay within the bounds.

Sizes: a level has m <= M rows (M = max(6, the largest m), any m >= 1: a level with more rows
than joints is a least-squares level) and works in r <= n null-space coordinates, so its
row-indexed scratch (the residual ``res``, ``Bz``) has M entries per column and its
coordinate-indexed scratch (``g``, ``y``, ``gains``, ``srt``, ``evc``, ``t``) has n; the main
level's null space is formed in the main task's m0-row blocks (``A``, ``G``, ``B``).
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._layout import (BOUND_TOL, G_P0, G_P1, R_DAMPING, R_DATA, R_KIND, R_M, S_WOFF, float_row,
                                int_row, level_blocks, lower_blocks, masked, masked_weighted)
from dlsik.clik._levels import JOINT_LIMITS, POSTURE, build_level
from dlsik.clik._null import complement, drop_joint, reduce_basis
from dlsik.clik._sns import gram_rows, jacobi_eig, kth_largest, level_gains, scale_factor
from dlsik.clik._rank_null import _free_count, rank_null
from dlsik.clik._tree_fast import chol_null, qr_null

__all__ = ["lower_levels"]


@nb.njit(cache=True, error_model="numpy")
def _level_eig(Jl: FloatArray, m: int, Z: FloatArray, r: int, n: int, Bz: FloatArray, C: FloatArray,
               V: FloatArray, evc: FloatArray, Bs: FloatArray) -> float:
    """B = Jl Z (m, r) into Bz, and the eigen-decomposition of B^T B (r, r); returns |Jl|_F^2."""
    ref = 0.0
    for i in range(m):
        for a in range(r):
            acc = 0.0
            for j in range(n):
                acc += Jl[i, j] * Z[j, a]
            Bz[i, a] = acc
        for j in range(n):
            ref += Jl[i, j] * Jl[i, j]
    _gram_eig(Bz, m, r, C, V, evc, Bs)
    return ref


@nb.njit(cache=True, error_model="numpy", inline="always")
def _gram_eig(Bz: FloatArray, m: int, r: int, C: FloatArray, V: FloatArray, evc: FloatArray, Bs: FloatArray) -> None:
    """C = B^T B (r, r) of Bz's (m, r) block and its eigen-decomposition V diag(evc) V^T. With
    one null-space direction (r = 1: a 7-joint arm under a 6-D task) it is the number itself, as
    the Jacobi sweeps started from I give it (the same bits, without their set-up)."""
    for a in range(r):
        for b in range(a, r):
            acc = 0.0
            for i in range(m):
                acc += Bz[i, a] * Bz[i, b]
            C[a, b] = acc
            C[b, a] = acc
    if r == 1:
        V[0, 0] = 1.0
        evc[0] = C[0, 0]
    else:
        jacobi_eig(C, V, evc, Bs, r, False)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _unit_row(kind: int, d: int, cfg: FloatArray, n: int, m: int, i: int) -> tuple[int, float]:
    """(joint, coefficient) of row i of a POSTURE level (rows w_i e_j) or a JOINT_LIMITS level
    (rows e_j): their one non-zero entry (:func:`dlsik.clik._levels.build_level`'s data)."""
    if kind == POSTURE:
        return int(cfg[d + 1 + n + i]), cfg[d + 1 + n + m + i]
    return int(cfg[d + i]), 1.0


@nb.njit(cache=True, error_model="numpy")
def _rows_eig(ci: IntArray, irow: int, cfg: FloatArray, Jl: FloatArray, m: int, Z: FloatArray, r: int, n: int,
              Bz: FloatArray, C: FloatArray, V: FloatArray, evc: FloatArray, Bs: FloatArray) -> float:
    """:func:`_level_eig` of the level at ci[irow]; a POSTURE or JOINT_LIMITS level's rows have one
    non-zero entry each, so B = Jl Z and |Jl|_F^2 take O(m r) (the same values: the dense sums
    only add zeros)."""
    kind = ci[irow + R_KIND]
    if kind != POSTURE and kind != JOINT_LIMITS:
        return _level_eig(Jl, m, Z, r, n, Bz, C, V, evc, Bs)
    d = ci[irow + R_DATA]
    ref = 0.0
    for i in range(m):
        j, w = _unit_row(kind, d, cfg, n, m, i)
        for a in range(r):
            Bz[i, a] = w * Z[j, a]
        ref += w * w
    _gram_eig(Bz, m, r, C, V, evc, Bs)
    return ref


@nb.njit(cache=True, error_model="numpy")
def _residual(ci: IntArray, irow: int, cfg: FloatArray, Jl: FloatArray, vl: FloatArray, m: int, n: int,
              dq: FloatArray, res: FloatArray) -> float:
    """res = vl - Jl dq (m,) (sparse for POSTURE and JOINT_LIMITS, as :func:`_rows_eig`); returns |res|^2."""
    kind = ci[irow + R_KIND]
    d = ci[irow + R_DATA]
    sparse = kind == POSTURE or kind == JOINT_LIMITS
    rn = 0.0
    for i in range(m):
        if sparse:
            j, w = _unit_row(kind, d, cfg, n, m, i)
            acc = w * dq[j]
        else:
            acc = 0.0
            for j in range(n):
                acc += Jl[i, j] * dq[j]
        res[i] = vl[i] - acc
        rn += res[i] * res[i]
    return rn


@nb.njit(cache=True, error_model="numpy")
def _chain(lev: int, free: FloatArray, J0: FloatArray, ci: IntArray, cfg: FloatArray, st: FloatArray,
           M: int, n: int, A: FloatArray, G: FloatArray, B: FloatArray, Q0: FloatArray, ev0: FloatArray,
           W: FloatArray, Z: FloatArray, Z2: FloatArray, t: FloatArray, Bz: FloatArray, C: FloatArray,
           V: FloatArray, evc: FloatArray, Bs: FloatArray, m0: int, short: bool, g: FloatArray,
           y: FloatArray, srt: FloatArray) -> int:
    """Basis Z of the null space of the main task (J0: m0 rows) and of levels 1..lev-1 on the
    free joints (``short``: by the QR of :func:`dlsik.clik._tree_fast.qr_null` when it can)."""
    woff = ci[S_WOFF]
    if woff > 0:  # the null space of the task rows that count (weights > 0), unweighted
        masked_weighted(J0, free, cfg, woff, n, False, A, m0)
    else:
        masked(J0, free, m0, n, A)
    r = -1
    if short:  # one null direction of a chain's task: by the Cholesky factor of A A^T where it is well
        # conditioned; else (and for a tree's stacked tips, whose QR costs about as much) by QR
        if m0 == 6 and _free_count(free, n) == m0 + 1:
            r = chol_null(A, G, gram_rows(A, m0, n, G), free, m0, n, Bs, W, Z, t, g)
        if r < 0:
            r = qr_null(A, free, m0, n, W, Z, t, srt, g, y)
    if r < 0:
        tr = gram_rows(A, m0, n, G)
        if short:  # a rank lost to rounding: the QR's shortcut of :mod:`dlsik.clik._rank_null` when it applies
            r = rank_null(A, G, tr, free, m0, n, W, Z, t, srt, g, y, Bs, C, False, ev0, ev0, False)
        if r < 0:
            jacobi_eig(G, Q0, ev0, B, m0, True)
            r = complement(A, Q0, ev0, tr, m0, n, free, W, Z, t, Z2)
    for h in range(1, lev):
        if r == 0:
            break
        m = ci[int_row(h) + R_M]
        Jh = level_blocks(st, h, n, M, m0).J
        ref = _rows_eig(ci, int_row(h), cfg, Jh, m, Z, r, n, Bz, C, V, evc, Bs)
        r = reduce_basis(Z, r, V, evc, ref, n, Z2)
    return r


@nb.njit(cache=True, error_model="numpy")
def lower_levels(q: FloatArray, J0: FloatArray, dq: FloatArray, free: FloatArray, lo: FloatArray, hi: FloatArray,
                 ci: IntArray, cfg: FloatArray, st: FloatArray, L: int, M: int, n: int, A: FloatArray,
                 G: FloatArray, B: FloatArray, Q0: FloatArray, ev0: FloatArray, grad: FloatArray, dz: FloatArray,
                 dzb: FloatArray, lam2s: FloatArray, scales: FloatArray, sigmas: FloatArray, cur: float,
                 m0: int, short: bool = False, proved: bool = False, tri_e: FloatArray | None = None,
                 tri: bool = False) -> int:
    """Levels 1..L-1, each in the null space of those above (Chiaverini 1997, damped). A joint a
    level would push past a bound is held (left out of that level's and the lower levels' free
    set) and the level's contribution is scaled to stay within the bounds. Returns 0, or the
    first level whose solve is not finite (finite input that overflows: |J_i|, v_i too large).
    ``short`` (the shortcut of :mod:`dlsik.clik._tree_fast`): the main task's
    null space by QR where its full rank is proved (Q0 may then hold an earlier cycle's vectors: the
    shortcut computes none). ``proved``: the main level's last SNS iteration (A's) proved its full
    rank (:func:`dlsik.clik._tree_fast.qr_null` does not prove it again). ``tri``: ev0 and tri_e
    hold the tridiagonal form of G (that iteration's :func:`dlsik.clik._tree_fast.min_eig`), which
    :func:`dlsik.clik._rank_null.rank_null` counts the small eigenvalues of."""
    w = lower_blocks(st, n, L, M, m0)
    Z = w.Z
    Z2 = w.Z2
    C = w.C
    V = w.V
    Bs = w.Bs
    W = w.W
    Bz = w.Bz
    evc = w.evc
    t = w.t
    g = w.g
    y = w.y
    gains = w.gains
    srt = w.srt
    res = w.res
    if cur >= 0.0:
        # (the QR of qr_null, and where G lost a rank to rounding, :mod:`dlsik.clik._rank_null`)
        r = -1
        if short:  # (one null direction of a proved full rank: chol_null, where it applies; else the QR)
            if proved:
                r = chol_null(A, G, cur, free, m0, n, Bs, W, Z, t, g)
            if r < 0:
                r = rank_null(A, G, cur, free, m0, n, W, Z, t, srt, g, y, Bs, C, proved, ev0, tri_e, tri)
        if r < 0:
            if short:  # Q0 may hold an earlier cycle's vectors (the shortcut computes none): exact ones
                jacobi_eig(G, Q0, ev0, B, m0, True)
            r = complement(A, Q0, ev0, cur, m0, n, free, W, Z, t, Z2)
    else:
        r = _chain(1, free, J0, ci, cfg, st, M, n, A, G, B, Q0, ev0, W, Z, Z2, t, Bz, C, V, evc, Bs, m0, short,
                   g, y, srt)
    for lev in range(1, L):
        irow = int_row(lev)
        frow = float_row(lev, n)
        m = ci[irow + R_M]
        lb = level_blocks(st, lev, n, M, m0)
        Jl = lb.J
        vl = lb.v
        build_level(ci, irow, cfg, frow, q, J0, grad, n, Jl, vl)
        best = 0.0
        lam2b = 0.0
        sigb = 0.0
        for j in range(n):
            dzb[j] = 0.0
        for _ in range(n + 1):
            if r == 0:
                break
            ref = _rows_eig(ci, irow, cfg, Jl, m, Z, r, n, Bz, C, V, evc, Bs)
            sigma = kth_largest(evc, r, min(m, r), srt)
            rn = _residual(ci, irow, cfg, Jl, vl, m, n, dq, res)
            for a in range(r):  # g = B^T res
                acc = 0.0
                for i in range(m):
                    acc += Bz[i, a] * res[i]
                g[a] = acc
            lam2 = level_gains(evc, r, ref, sigma, ci[irow + R_DAMPING], cfg[frow + G_P0], cfg[frow + G_P1],
                               math.sqrt(rn), False, 0.0, gains)
            for a in range(r):  # y = V diag(gains) V^T g
                acc = 0.0
                for b in range(r):
                    acc += V[b, a] * g[b]
                t[a] = acc * gains[a]
            for a in range(r):
                acc = 0.0
                for b in range(r):
                    acc += V[a, b] * t[b]
                y[a] = acc
            chk = ref * 0.0 + lam2 * 0.0 + sigma * 0.0
            for j in range(n):  # dz = Z y
                acc = 0.0
                for a in range(r):
                    acc += Z[j, a] * y[a]
                dz[j] = acc
                chk += acc * 0.0
            if chk != 0.0:  # NaN: an entry overflowed
                return lev
            s, crit = scale_factor(dz, dq, lo, hi, n, BOUND_TOL)
            if s > best:
                best = min(s, 1.0)
                lam2b = lam2
                sigb = sigma
                for j in range(n):
                    dzb[j] = dz[j]
            if s >= 1.0 or crit < 0:
                break
            free[crit] = 0.0
            r = drop_joint(Z, r, n, crit, t)
        for j in range(n):
            dq[j] = min(max(dq[j] + best * dzb[j], lo[j]), hi[j])
        lam2s[lev] = lam2b
        scales[lev] = best
        sigmas[lev] = sigb
        if r > 0 and lev + 1 < L:  # the directions this level used are no longer free below it
            ref = _rows_eig(ci, irow, cfg, Jl, m, Z, r, n, Bz, C, V, evc, Bs)
            r = reduce_basis(Z, r, V, evc, ref, n, Z2)
    return 0
