"""The compiled servo step: bounds, SNS on the main task, prioritised lower levels (docs/servo.md).

One call per cycle. ``cfg`` holds the configuration and the per-cycle inputs Python writes
(custom tasks, the previous dq), ``st`` the scratch and the warm-start memory, ``out`` the
results. Layouts: see :mod:`dlsik.clik.servo` (offsets ``C_*``, ``O_*`` below).
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._kernel import OK, WS_J, clik_prepare
from dlsik.clik._levels import build_level, main_sigma_grad
from dlsik.clik._null import complement, reduce_basis
from dlsik.clik._sns import apply_inverse, gram_rows, jacobi_eig, kth_largest, level_gains, scale_factor
from dlsik.singular._views import view1, view2

__all__ = ["servo_step", "C_H", "C_ROW", "O_INFO", "st_size", "BOUND_TOL"]

# cfg header
C_DT, C_MARGIN, C_L, C_M, C_KIND, C_P0, C_P1, C_FILT, C_BETA2, C_LIMITS, C_ACC, C_WARM = range(12)
C_H = 16
C_ROW = 8  # per lower level: kind, m, gain, schedule kind, p0, p1, data offset, option
# out info block after dq (n) and e (6): task scale, sigma_min_est, infeasible, iterations
O_INFO = 4
# tolerance of the bound checks (the final dq is clipped exactly; this is rounding only)
BOUND_TOL = 1e-12


_EXTRA = 5  # n x n blocks of the lower levels: Z, Z2, C, V, scratch


@nb.njit(cache=True)
def st_size(n: int, L: int, M: int) -> int:
    """Length of the scratch array for n joints, L levels of at most M rows."""
    base = L * (M * M + M * n + 2 * M) + 3 * M * M + M * n + n * n + 5 * M + 15 * n + 12
    return base + 6 * n + M * n + _EXTRA * n * n + 8 * n


@nb.njit(cache=True, error_model="numpy")
def _bounds(q: FloatArray, cfg: FloatArray, n: int, lo: FloatArray, hi: FloatArray, conflict: FloatArray) -> None:
    """Speed bounds of the next sample from position, velocity and acceleration limits."""
    dt = cfg[C_DT]
    mg = cfg[C_MARGIN]
    base = C_H
    for j in range(n):
        low = cfg[base + j]
        up = cfg[base + n + j]
        vel = cfg[base + 2 * n + j]
        acc = cfg[base + 3 * n + j]
        prev = cfg[base + 4 * n + j]
        qj = q[j]
        # a few ulps inside, so that q + dt dq never rounds past the limit
        pad = 4e-16 * (abs(qj) + abs(up) + abs(low) + 1.0) / dt
        h = min(vel, (up - mg - qj) / dt - pad)
        lw = max(-vel, (low + mg - qj) / dt + pad)
        flag = 1.0 if (qj > up or qj < low) else 0.0
        if lw > h:  # far outside: back at the speed limit
            if qj + mg > up:
                lw = -vel
                h = -vel
            else:
                lw = vel
                h = vel
            flag = 1.0
        if cfg[C_ACC] != 0.0 and math.isfinite(acc):
            ha = min(h, prev + acc * dt)
            la = max(lw, prev - acc * dt)
            if la > ha:  # the brake the acceleration limit allows is too weak: positions win
                flag = 1.0
                if prev > h:
                    la = h
                    ha = h
                else:
                    la = lw
                    ha = lw
            h = ha
            lw = la
        lo[j] = lw
        hi[j] = h
        conflict[j] = flag


@nb.njit(cache=True, error_model="numpy")
def _masked(J: FloatArray, free: FloatArray, m: int, n: int, A: FloatArray) -> int:
    """A = J diag(free); returns the number of free joints."""
    nf = 0
    for j in range(n):
        nf += int(free[j])
        for i in range(m):
            A[i, j] = J[i, j] * free[j]
    return nf


@nb.njit(cache=True, error_model="numpy")
def servo_step(F: FloatArray, jtype: IntArray, q: FloatArray, T_des: FloatArray, twist_des: FloatArray,
               ws: FloatArray, cfg: FloatArray, st: FloatArray, out: FloatArray, flags: Any) -> int:
    """One servo cycle: writes dq, e, the info block, per-level lam2, scale and sigma into ``out``,
    and into the bool array ``flags`` (2 n,) the saturated joints and the bound conflicts."""
    n = jtype.shape[0]
    e = view1(out, n, 6)
    status = clik_prepare(F, jtype, q, T_des, twist_des, ws, e)
    if status != OK:
        return status
    L = int(cfg[C_L])
    M = int(cfg[C_M])
    J = view2(ws, WS_J, 6, n)
    v = view1(ws, WS_J + 6 * n, 6)
    o = L * (M * M + M * n + 2 * M)  # per-level blocks first: Q, J, v, ev
    G = view2(st, o, M, M)
    B = view2(st, o + M * M, M, M)
    Qs = view2(st, o + 2 * M * M, M, M)
    o += 3 * M * M
    A = view2(st, o, M, n)
    o += M * n
    P = view2(st, o, n, n)
    o += n * n
    gains = view1(st, o, M)
    y = view1(st, o + M, M)
    srt = view1(st, o + 2 * M, M)
    r = view1(st, o + 3 * M, M)
    evs = view1(st, o + 4 * M, M)
    o += 5 * M
    lo = view1(st, o + 0 * n, n)
    hi = view1(st, o + 1 * n, n)
    free = view1(st, o + 2 * n, n)
    freeb = view1(st, o + 3 * n, n)
    dqn = view1(st, o + 4 * n, n)
    a = view1(st, o + 5 * n, n)
    b = view1(st, o + 6 * n, n)
    c = view1(st, o + 7 * n, n)
    dq = view1(st, o + 8 * n, n)
    dz = view1(st, o + 9 * n, n)
    dzb = view1(st, o + 10 * n, n)
    grad = view1(st, o + 11 * n, n)
    w = view1(st, o + 12 * n, n)
    vmin = view1(st, o + 13 * n, n)
    u = view1(st, o + 14 * n, 6)
    dqo = view1(out, 0, n)
    info = view1(out, n + 6, O_INFO)
    lam2s = view1(out, n + 6 + O_INFO, L)
    scales = view1(out, n + 6 + O_INFO + L, L)
    sigmas = view1(out, n + 6 + O_INFO + 2 * L, L)
    conflict = view1(st, o + 14 * n + 6, n)
    warm = cfg[C_WARM] != 0.0
    cfg[C_WARM] = 1.0
    Q0 = view2(st, 0, M, M)
    ev0 = view1(st, M * M + M * n + M, M)
    if cfg[C_LIMITS] != 0.0:
        _bounds(q, cfg, n, lo, hi, conflict)
    else:
        for j in range(n):
            lo[j] = -math.inf
            hi[j] = math.inf
            conflict[j] = 0.0
    # ---- main task: SNS (Flacco, De Luca & Khatib 2015) with the damped inverse in every solve
    kind = int(cfg[C_KIND])
    p0 = cfg[C_P0]
    p1 = cfg[C_P1]
    filt = cfg[C_FILT] != 0.0
    beta2 = cfg[C_BETA2]
    vn = 0.0
    for i in range(6):
        vn += v[i] * v[i]
    vn = math.sqrt(vn)
    for j in range(n):
        free[j] = 1.0
        dqn[j] = 0.0
        dq[j] = 0.0
        freeb[j] = 1.0
        grad[j] = 0.0
    best = -1.0
    best_it = -1
    tr = 0.0
    lam2b = 0.0
    iters = 0
    for it in range(n + 1):
        iters = it + 1
        nf = _masked(J, free, 6, n, A)
        tr = gram_rows(A, 6, n, G)
        jacobi_eig(G, Q0, ev0, B, 6, warm or it > 0)
        sigma = kth_largest(ev0, 6, min(6, nf), srt)
        if it == 0:
            info[1] = sigma
            if L > 1:
                main_sigma_grad(J, Q0, ev0, tr, cfg, L, M, n, srt, u, vmin, grad)
        lam2 = level_gains(ev0, 6, tr, sigma, kind, p0, p1, vn, filt, beta2, gains)
        apply_inverse(A, Q0, gains, v, 6, n, y, a)
        if it == 0:
            for j in range(n):
                b[j] = 0.0
        else:  # b = dq_N - (J W)# J dq_N: the saturated joints' share, compensated by the free ones
            for i in range(6):
                acc = 0.0
                for j in range(n):
                    acc += J[i, j] * dqn[j]
                r[i] = acc
            apply_inverse(A, Q0, gains, r, 6, n, y, c)
            for j in range(n):
                b[j] = dqn[j] - c[j]
        s, crit = scale_factor(a, b, lo, hi, n, BOUND_TOL)
        if s > best:
            best = s
            best_it = it
            lam2b = lam2
            for j in range(n):
                dq[j] = s * a[j] + b[j]
                freeb[j] = free[j]
        if s >= 1.0 or crit < 0 or nf - 1 < 6:
            break
        # saturate the most critical joint at the bound its unscaled speed passes
        free[crit] = 0.0
        dqn[crit] = hi[crit] if a[crit] + b[crit] > hi[crit] else lo[crit]
    info[0] = max(best, 0.0)
    info[2] = 1.0 if best < 0.0 else 0.0
    info[3] = iters
    lam2s[0] = lam2b
    scales[0] = max(best, 0.0)
    sigmas[0] = info[1]
    for j in range(n):  # only rounding is removed here, unless no scale was feasible
        dq[j] = min(max(dq[j], lo[j]), hi[j])
    # ---- lower levels, each in the null space of those above (Chiaverini 1997, damped)
    if L > 1:
        # A, Q0, ev0 still hold the main level's decomposition when the best solve was the last one
        cur = tr if best_it == iters - 1 else -1.0
        _lower_levels(q, J, dq, freeb, lo, hi, cfg, st, L, M, n, A, G, B, Q0, ev0, grad, dz, dzb, lam2s, scales,
                      sigmas, cur)
    for j in range(n):
        dqo[j] = dq[j]
        flags[j] = (dq[j] >= hi[j] or dq[j] <= lo[j]) and math.isfinite(hi[j] - lo[j])
        flags[n + j] = conflict[j] != 0.0
        cfg[C_H + 4 * n + j] = dq[j]
    return OK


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
    _masked(J0, free, 6, n, A)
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
def _lower_levels(q: FloatArray, J0: FloatArray, dq: FloatArray, free: FloatArray, lo: FloatArray, hi: FloatArray,
                  cfg: FloatArray, st: FloatArray, L: int, M: int, n: int, A: FloatArray, G: FloatArray,
                  B: FloatArray, Q0: FloatArray, ev0: FloatArray, grad: FloatArray, dz: FloatArray,
                  dzb: FloatArray, lam2s: FloatArray, scales: FloatArray, sigmas: FloatArray, cur: float) -> None:
    """Levels 1..L-1, each in the null space of those above (Chiaverini 1997, damped). A joint a
    level would push past a bound is held (left out of that level's and the lower levels' free
    set) and the level's contribution is scaled to stay within the bounds."""
    o = st_size(n, L, M) - (6 * n + M * n + _EXTRA * n * n + 8 * n)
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
            if s > best or (s >= 1.0 and best >= 1.0):
                best = min(s, 1.0)
                lam2b = lam2
                sigb = sigma
                for j in range(n):
                    dzb[j] = dz[j]
            if s >= 1.0 or crit < 0:
                break
            free[crit] = 0.0
            r = _chain(lev, free, J0, cfg, st, M, n, A, G, B, Q0, ev0, W, Z, Z2, t, Bz, C, V, evc, Bs)
        for j in range(n):
            dq[j] = min(max(dq[j] + best * dzb[j], lo[j]), hi[j])
        lam2s[lev] = lam2b
        scales[lev] = best
        sigmas[lev] = sigb
        if r > 0 and lev + 1 < L:  # the directions this level used are no longer free below it
            ref = _level_eig(Jl, m, Z, r, n, Bz, C, V, evc, Bs)
            r = reduce_basis(Z, r, V, evc, ref, n, Z2)
