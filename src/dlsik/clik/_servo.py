"""The compiled servo step: bounds, SNS on the main task, prioritised lower levels (docs/servo.md).

One call per cycle. ``cfg`` holds the configuration and the per-cycle inputs Python writes
(custom tasks, the previous dq), ``st`` the scratch and the warm-start memory, ``out`` the
results. Layouts: :mod:`dlsik.clik._layout`.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._kernel import OK, WS_J, clik_prepare
from dlsik.clik._layout import (BOUND_TOL, C_ACC, C_BETA2, C_DT, C_FILT, C_H, C_KIND, C_L, C_LIMITS, C_M,
                                C_MARGIN, C_P0, C_P1, C_WARM, C_WOFF, O_INFO, iter_q_offset, masked,
                                masked_weighted)
from dlsik.clik._levels import main_sigma_grad
from dlsik.clik._lower import lower_levels
from dlsik.clik._sns import apply_inverse, gram_rows, jacobi_eig, kth_largest, level_gains, scale_factor
from dlsik.singular._views import view1, view2

__all__ = ["servo_step"]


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
        h = vel
        lw = -vel
        # a few ulps inside, so that q + dt dq never rounds past the limit; infinite limits bound nothing
        if math.isfinite(up):
            h = min(h, (up - mg - qj) / dt - 4e-16 * (abs(qj) + abs(up) + 1.0) / dt)
        if math.isfinite(low):
            lw = max(lw, (low + mg - qj) / dt + 4e-16 * (abs(qj) + abs(low) + 1.0) / dt)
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
def _gradient(J: FloatArray, Q0: FloatArray, ev0: FloatArray, weighted: bool, cfg: FloatArray, st: FloatArray,
              L: int, M: int, n: int, qo: int, flags_o: int, G: FloatArray, B: FloatArray, ev: FloatArray,
              srt: FloatArray, u: FloatArray, vmin: FloatArray, grad: FloatArray) -> None:
    """The SingularityAvoidance gradient of the unweighted J: from the main decomposition, or
    (weighted inverse) from J J^T's own, warm-started in the spare iteration slot n + 1."""
    if not weighted:
        main_sigma_grad(J, Q0, ev0, 0.0, cfg, L, M, n, srt, u, vmin, grad)
        return
    gram_rows(J, 6, n, G)
    Q = view2(st, qo + 36 * (n + 1), 6, 6)
    jacobi_eig(G, Q, ev, B, 6, st[flags_o + n + 1] != 0.0)
    st[flags_o + n + 1] = 1.0
    kth_largest(ev, 6, 1, srt)
    main_sigma_grad(J, Q, ev, 0.0, cfg, L, M, n, srt, u, vmin, grad)


@nb.njit(cache=True, error_model="numpy")
def servo_step(F: FloatArray, jtype: IntArray, q: FloatArray, T_des: FloatArray, twist_des: FloatArray,
               ws: FloatArray, cfg: FloatArray, st: FloatArray, out: FloatArray) -> int:
    """One servo cycle: writes into ``out`` dq, e, the info block, per-level lam2, scale and
    sigma, and (1.0 / 0.0) the saturated joints and the bound conflicts."""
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
    o += 2 * M * M
    A = view2(st, o, M, n)
    o += M * n
    gains = view1(st, o, M)
    y = view1(st, o + M, M)
    srt = view1(st, o + 2 * M, M)
    r = view1(st, o + 3 * M, M)
    o += 4 * M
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
    vmin = view1(st, o + 12 * n, n)
    conflict = view1(st, o + 13 * n, n)
    u = view1(st, o + 14 * n, 6)
    dqo = view1(out, 0, n)
    info = view1(out, n + 6, O_INFO)
    lam2s = view1(out, n + 6 + O_INFO, L)
    scales = view1(out, n + 6 + O_INFO + L, L)
    sigmas = view1(out, n + 6 + O_INFO + 2 * L, L)
    warm = cfg[C_WARM] != 0.0
    cfg[C_WARM] = 1.0
    ev0 = view1(st, M * M + M * n + M, M)
    qo = iter_q_offset(n, L, M)
    flags_o = qo + 36 * (n + 2)
    if not warm:
        for i in range(n + 2):
            st[flags_o + i] = 0.0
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
    woff = int(cfg[C_WOFF])
    weighted = woff > 0
    m_act = 6  # task rows that count (a zero task weight ignores its coordinate)
    vn = 0.0
    for i in range(6):
        wt = cfg[woff + i] if weighted else 1.0
        m_act -= 1 if wt == 0.0 else 0
        vn += (wt * v[i]) ** 2
    vn = math.sqrt(vn)
    for j in range(n):  # a joint with weight 0 is frozen: held at 0 like a saturated joint
        free[j] = 0.0 if weighted and cfg[woff + 6 + j] == 0.0 else 1.0
        dqn[j] = 0.0
        dq[j] = 0.0
        freeb[j] = free[j]
        grad[j] = 0.0
    Q0 = view2(st, qo, 6, 6)
    best = -1.0
    best_it = -1
    tr = 0.0
    lam2b = 0.0
    iters = 0
    for it in range(n + 1):
        iters = it + 1
        nf = masked_weighted(J, free, cfg, woff, n, True, A) if weighted else masked(J, free, 6, n, A)
        tr = gram_rows(A, 6, n, G)
        Q0 = view2(st, qo + 36 * it, 6, 6)
        jacobi_eig(G, Q0, ev0, B, 6, st[flags_o + it] != 0.0)
        st[flags_o + it] = 1.0
        sigma = kth_largest(ev0, 6, min(m_act, nf), srt)
        if it == 0:
            info[1] = sigma
            if L > 1:
                _gradient(J, Q0, ev0, weighted, cfg, st, L, M, n, qo, flags_o, G, B, gains, srt, u, vmin, grad)
        lam2 = level_gains(ev0, 6, tr, sigma, kind, p0, p1, vn, filt, beta2, gains)
        for i in range(6):  # the (weighted) twist W v
            r[i] = v[i] * cfg[woff + i] if weighted else v[i]
        apply_inverse(A, Q0, gains, r, 6, n, y, a)
        if it == 0:
            for j in range(n):
                b[j] = 0.0
        else:  # b = dq_N - (J W)# J dq_N: the saturated joints' share, compensated by the free ones
            for i in range(6):
                acc = 0.0
                for j in range(n):
                    acc += J[i, j] * dqn[j]
                r[i] = acc * cfg[woff + i] if weighted else acc
            apply_inverse(A, Q0, gains, r, 6, n, y, c)
        if weighted:  # dq = Wq^+ dq_t
            for j in range(n):
                a[j] *= cfg[woff + 6 + j]
                c[j] *= cfg[woff + 6 + j]
        if it > 0:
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
        if s >= 1.0 or crit < 0 or nf - 1 < m_act:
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
        # A, Q0, ev0 still hold the main level's decomposition when the best solve was the last one;
        # else the best iteration's own vectors are exact for its matrix (a warm start that is done)
        cur = tr if best_it == iters - 1 and not weighted else -1.0
        Qb = view2(st, qo + 36 * max(best_it, 0), 6, 6)
        lower_levels(q, J, dq, freeb, lo, hi, cfg, st, L, M, n, A, G, B, Qb, ev0, grad, dz, dzb, lam2s, scales,
                     sigmas, cur)
    for j in range(n):
        dqo[j] = dq[j]
        at_bound = (dq[j] >= hi[j] or dq[j] <= lo[j]) and math.isfinite(hi[j] - lo[j])
        out[n + 6 + O_INFO + 3 * L + j] = 1.0 if at_bound else 0.0
        out[n + 6 + O_INFO + 3 * L + n + j] = conflict[j]
        cfg[C_H + 4 * n + j] = dq[j]
    return OK
