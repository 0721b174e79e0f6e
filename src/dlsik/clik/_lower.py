"""Compiled lower priority levels of the servo step (docs/servo.md, section 3).

Each level is solved in an orthonormal basis Z of the null space the levels above leave on
the free joints (:mod:`dlsik.clik._null`), damped by its own schedule; joints it would push past
a bound are held, and its contribution is scaled to stay within the bounds.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray
from dlsik.clik._layout import _EXTRA, BOUND_TOL, C_H, C_ROW, C_WOFF, iter_q_offset, masked, masked_weighted
from dlsik.clik._levels import build_level
from dlsik.clik._null import complement, drop_joint, reduce_basis
from dlsik.clik._sns import gram_rows, jacobi_eig, kth_largest, level_gains, scale_factor
from dlsik.singular._views import view1, view2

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
    for a in range(r):
        for b in range(a, r):
            acc = 0.0
            for i in range(m):
                acc += Bz[i, a] * Bz[i, b]
            C[a, b] = acc
            C[b, a] = acc
    jacobi_eig(C, V, evc, Bs, r, False)
    return ref


@nb.njit(cache=True, error_model="numpy")
def _chain(lev: int, free: FloatArray, J0: FloatArray, cfg: FloatArray, st: FloatArray, M: int, n: int,
           A: FloatArray, G: FloatArray, B: FloatArray, Q0: FloatArray, ev0: FloatArray, W: FloatArray,
           Z: FloatArray, Z2: FloatArray, t: FloatArray, Bz: FloatArray, C: FloatArray, V: FloatArray,
           evc: FloatArray, Bs: FloatArray) -> int:
    """Basis Z of the null space of the main task and of levels 1..lev-1 on the free joints."""
    woff = int(cfg[C_WOFF])
    if woff > 0:  # the null space of the task rows that count (weights > 0), unweighted
        masked_weighted(J0, free, cfg, woff, n, False, A)
    else:
        masked(J0, free, 6, n, A)
    tr = gram_rows(A, 6, n, G)
    jacobi_eig(G, Q0, ev0, B, 6, True)
    r = complement(A, Q0, ev0, tr, 6, n, free, W, Z, t)
    for h in range(1, lev):
        if r == 0:
            break
        m = int(cfg[C_H + 5 * n + (h - 1) * C_ROW + 1])
        Jh = view2(st, h * (M * M + M * n + 2 * M) + M * M, M, n)
        ref = _level_eig(Jh, m, Z, r, n, Bz, C, V, evc, Bs)
        r = reduce_basis(Z, r, V, evc, ref, n, Z2)
    return r


@nb.njit(cache=True, error_model="numpy")
def lower_levels(q: FloatArray, J0: FloatArray, dq: FloatArray, free: FloatArray, lo: FloatArray, hi: FloatArray,
                  cfg: FloatArray, st: FloatArray, L: int, M: int, n: int, A: FloatArray, G: FloatArray,
                  B: FloatArray, Q0: FloatArray, ev0: FloatArray, grad: FloatArray, dz: FloatArray,
                  dzb: FloatArray, lam2s: FloatArray, scales: FloatArray, sigmas: FloatArray, cur: float) -> None:
    """Levels 1..L-1, each in the null space of those above (Chiaverini 1997, damped). A joint a
    level would push past a bound is held (left out of that level's and the lower levels' free
    set) and the level's contribution is scaled to stay within the bounds."""
    o = iter_q_offset(n, L, M) - (6 * n + M * n + _EXTRA * n * n + 8 * n)
    Z = view2(st, o, n, n)
    Z2 = view2(st, o + n * n, n, n)
    C = view2(st, o + 2 * n * n, n, n)
    V = view2(st, o + 3 * n * n, n, n)
    Bs = view2(st, o + 4 * n * n, n, n)
    W = view2(st, o + 5 * n * n, n, 6)
    Bz = view2(st, o + 5 * n * n + 6 * n, M, n)
    o2 = o + _EXTRA * n * n + 6 * n + M * n
    evc = view1(st, o2, n)
    t = view1(st, o2 + n, n)
    g = view1(st, o2 + 2 * n, n)
    y = view1(st, o2 + 3 * n, n)
    gains = view1(st, o2 + 4 * n, n)
    srt = view1(st, o2 + 5 * n, n)
    res = view1(st, o2 + 6 * n, n)
    if cur >= 0.0:
        r = complement(A, Q0, ev0, cur, 6, n, free, W, Z, t)
    else:
        r = _chain(1, free, J0, cfg, st, M, n, A, G, B, Q0, ev0, W, Z, Z2, t, Bz, C, V, evc, Bs)
    for lev in range(1, L):
        row = C_H + 5 * n + (lev - 1) * C_ROW
        m = int(cfg[row + 1])
        blk = lev * (M * M + M * n + 2 * M)
        Jl = view2(st, blk + M * M, M, n)
        vl = view1(st, blk + M * M + M * n, M)
        build_level(cfg, row, q, J0, grad, n, Jl, vl)
        best = 0.0
        lam2b = 0.0
        sigb = 0.0
        for j in range(n):
            dzb[j] = 0.0
        for _ in range(n + 1):
            if r == 0:
                break
            ref = _level_eig(Jl, m, Z, r, n, Bz, C, V, evc, Bs)
            sigma = kth_largest(evc, r, min(m, r), srt)
            rn = 0.0
            for i in range(m):
                acc = 0.0
                for j in range(n):
                    acc += Jl[i, j] * dq[j]
                res[i] = vl[i] - acc
                rn += res[i] * res[i]
            for a in range(r):  # g = B^T res
                acc = 0.0
                for i in range(m):
                    acc += Bz[i, a] * res[i]
                g[a] = acc
            lam2 = level_gains(evc, r, ref, sigma, int(cfg[row + 3]), cfg[row + 4], cfg[row + 5], math.sqrt(rn),
                               False, 0.0, gains)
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
            for j in range(n):  # dz = Z y
                acc = 0.0
                for a in range(r):
                    acc += Z[j, a] * y[a]
                dz[j] = acc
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
            ref = _level_eig(Jl, m, Z, r, n, Bz, C, V, evc, Bs)
            r = reduce_basis(Z, r, V, evc, ref, n, Z2)
