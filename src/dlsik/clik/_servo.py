"""The compiled servo step: bounds, SNS on the main task, prioritised lower levels (docs/servo.md).

One call per cycle. ``ci`` and ``cfg`` hold the configuration (integers and floats) and the
per-cycle inputs Python writes (custom tasks, the previous dq), ``st`` the scratch and the
warm-start memory, ``out`` the results. Layouts: :mod:`dlsik.clik._layout` (the blocks are
inlined here: numba's cache watches this file only, so a layout change also edits this one;
the main task's blocks have m0 rows, a lower level's M).

Two entries share one step (:func:`_step`): :func:`servo_step` for a serial chain, whose main
task is the tip's frame task (m0 = 6, passed as a constant), and :func:`tree_servo_step` for a
kinematic tree, whose main task stacks the frame tasks of k tips (m0 = 6 k; docs/trees.md).
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._kernel import BAD_RANGE, OK, RANGE_LEVEL, WS_J, clik_prepare
from dlsik.clik._tree_prepare import TW_J, tree_prepare
from dlsik.clik._layout import (BOUND_TOL, C_BETA2, C_DT, C_H, C_MARGIN, C_P0, C_P1, O_INFEASIBLE, O_ITERS,
                                O_SCALE, O_SIGMA, S_ACC, S_CI, S_FILT, S_KIND, S_L, S_LIMITS, S_M, S_M0, S_NE, S_NR,
                                S_NRUSE,
                                S_WARM, S_WOFF, StepBlocks, iteration_q, level_blocks, masked, masked_weighted,
                                out_blocks, row_blocks, row_flags, step_blocks, warm_flags)
from dlsik.clik._levels import main_sigma_grad
from dlsik.clik._lower import lower_levels
from dlsik.clik._collide import collision_rows
from dlsik.clik._tree_collide import tree_collision_rows
from dlsik.clik._sns import RANK_RTOL
from dlsik.clik._rows import clear_rows, escape_step, project_rows, row_scale, row_value, rows_dz_scale
from dlsik.clik._sns import apply_inverse, gram_rows, jacobi_eig, kth_largest, level_gains
from dlsik.clik._tree_fast import chol_apply, chol_apply2, chol_factor, chol_inv_frob2, gram_fast, min_eig
from dlsik.clik._levels import SINGULARITY
from dlsik.clik._layout import R_KIND, int_row
from dlsik.damping import MANIPULABILITY, SIGMA_BAND, VELOCITY_BOUND, schedule_lam2
from dlsik.singular._views import view1, view2

__all__ = ["servo_step", "tree_servo_step", "tree_entry", "ACC_SHARE"]

# with acceleration limits, the share of a joint's change of speed per cycle (a T) that the lower
# levels may use: they stay within ACC_SHARE a T of the main task's command (docs/servo.md)
ACC_SHARE = 0.5


@nb.njit(cache=True, error_model="numpy", inline="always")
def _fixed(cfg: FloatArray, n: int, j: int, qj: float) -> bool:
    """Joint j's position range (less the margin) is too narrow to move in: lower == upper (a
    zero-width limit), or a width below the rounding that the bounds keep from each limit."""
    low = cfg[C_H + j]
    up = cfg[C_H + n + j]
    mg = cfg[C_MARGIN]
    return math.isfinite(up - low) and (up - mg) - (low + mg) <= 8e-16 * (abs(qj) + abs(up) + abs(low) + 1.0)


@nb.njit(cache=True, error_model="numpy")
def _bounds(q: FloatArray, acc_on: bool, cfg: FloatArray, n: int, lo: FloatArray, hi: FloatArray,
            conflict: FloatArray) -> None:
    """Speed bounds of the next sample from position, velocity and acceleration limits. A joint
    with no room between its limits (:func:`_fixed`) is held: lo = hi = 0 (a conflict when it
    is not at that position)."""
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
        if _fixed(cfg, n, j, qj):
            lo[j] = 0.0
            hi[j] = 0.0
            conflict[j] = 1.0 if (qj > up or qj < low) else 0.0
            continue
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
        if acc_on and math.isfinite(acc):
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
def _lower_box(dq: FloatArray, lo: FloatArray, hi: FloatArray, cfg: FloatArray, n: int, llo: FloatArray,
               lhi: FloatArray) -> None:
    """The lower levels' bounds with acceleration limits a: [lo, hi] and within ACC_SHARE a T of the
    main task's command dq, so that the main task, whose next solve starts afresh (without the
    lower levels' motion), keeps (1 - ACC_SHARE) a T of every joint's change of speed for itself
    in the next cycle (docs/servo.md, section 3)."""
    dt = cfg[C_DT]
    for j in range(n):
        acc = cfg[C_H + 3 * n + j]
        w = ACC_SHARE * acc * dt  # inf (no bound) for a joint without an acceleration limit
        llo[j] = max(lo[j], dq[j] - w)
        lhi[j] = min(hi[j], dq[j] + w)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _finite2(a: FloatArray, b: FloatArray, x: float, n: int) -> bool:
    """a[:n], b[:n] and x are all finite."""
    acc = x * 0.0
    for j in range(n):
        acc += a[j] * 0.0 + b[j] * 0.0  # NaN as soon as one entry is NaN or infinite
    return acc == 0.0


@nb.njit(cache=True, error_model="numpy")
def _scaled_norm(v: FloatArray, cfg: FloatArray, woff: int, weighted: bool, m0: int) -> float:
    """|W v| (m0,) without overflow of the squares (the plain sum overflowed: |v_i| above ~1e154)."""
    big = 0.0
    for i in range(m0):
        big = max(big, abs(v[i] * (cfg[woff + i] if weighted else 1.0)))
    if not big < math.inf:
        return big
    acc = 0.0
    for i in range(m0):
        acc += (v[i] * (cfg[woff + i] if weighted else 1.0) / big) ** 2
    return big * math.sqrt(acc)


@nb.njit(cache=True, error_model="numpy")
def _gradient(J: FloatArray, Q0: FloatArray, ev0: FloatArray, weighted: bool, ci: IntArray, st: FloatArray,
              L: int, M: int, n: int, flags: IntArray, sb: StepBlocks, m0: int) -> None:
    """The SingularityAvoidance gradient of the unweighted J (m0, n): from the main decomposition,
    or (weighted inverse) from J J^T's own, warm-started in the spare iteration slot n + 1."""
    if not weighted:
        main_sigma_grad(J, Q0, ev0, 0.0, ci, L, M, n, sb.srt, sb.u, sb.vmin, sb.grad, m0)
        return
    gram_rows(J, m0, n, sb.G)
    Q = iteration_q(st, n + 1, n, L, M, m0)
    jacobi_eig(sb.G, Q, sb.gains, sb.B, m0, flags[n + 1] != 0)
    flags[n + 1] = 1
    kth_largest(sb.gains, m0, 1, sb.srt)
    main_sigma_grad(J, Q, sb.gains, 0.0, ci, L, M, n, sb.srt, sb.u, sb.vmin, sb.grad, m0)


@nb.njit(cache=True, error_model="numpy")
def servo_step(F: FloatArray, jtype: IntArray, q: FloatArray, T_des: FloatArray, twist_des: FloatArray,
               ws: FloatArray, ci: IntArray, cfg: FloatArray, st: FloatArray, out: FloatArray) -> int:
    """One servo cycle: writes into ``out`` dq, e, the info block, per-level lam2, scale and
    sigma, and (1.0 / 0.0) the saturated joints and the bound conflicts. Returns OK, a bad-input
    status of :func:`clik_prepare`, BAD_RANGE (the main solve overflows: v = v_d + K e too large)
    or RANGE_LEVEL + i (lower level i + 1, ``tasks[i]``, overflows); then ``out`` and the
    previous dq are not updated as a result (the warm-start memory stays valid)."""
    n = jtype.shape[0]
    res = out_blocks(out, n, ci[S_L])
    status = clik_prepare(F, jtype, q, T_des, twist_des, ws, res.e)
    if status != OK:
        return status
    return _step(F, jtype, q, view2(ws, WS_J, 6, n), view1(ws, WS_J + 6 * n, 6), ci, cfg, st, out, 6, 6, None)


@nb.njit(cache=True, error_model="numpy")
def tree_servo_step(P: FloatArray, jtype: IntArray, q: FloatArray, T_des: FloatArray, twist_des: FloatArray,
                    ws: FloatArray, ci: IntArray, cfg: FloatArray, st: FloatArray, out: FloatArray) -> int:
    """One servo cycle of a kinematic tree (the packed tree P, :mod:`dlsik.model._tree_kernels`):
    the main task stacks the frame tasks of the k0 bodies listed in ``ws`` (m0 = 6 k0 rows;
    T_des (K, 4, 4), twist_des (K, 6) for all K frame bodies, the main task's first, then those
    of the lower frame levels, :mod:`dlsik.clik._tree_prepare`). Outputs and statuses as
    :func:`servo_step` (e holds the k0 tips' errors, 6 each)."""
    n = jtype.shape[0]
    m0 = ci[S_M0]
    ne = ci[S_NE]
    res = out_blocks(out, n, ci[S_L], ne)
    status = tree_prepare(P, q, T_des, twist_des, ws, ci, cfg, st, res.e, n, m0)
    if status != OK:
        return status
    return _step(None, jtype, q, view2(ws, TW_J, m0, n), view1(ws, TW_J + m0 * n, m0), ci, cfg, st, out, m0, ne, P)


@nb.njit(cache=True, error_model="numpy")
def _step(F: object, jtype: IntArray, q: FloatArray, J: FloatArray, v: FloatArray, ci: IntArray,
          cfg: FloatArray, st: FloatArray, out: FloatArray, m0: int, ne: int, tree: object) -> int:
    """The step after the main task's rows J (m0, n) and commanded twist v (m0,) are formed (F,
    jtype: the chain, for collision rows, F None for a tree; ne: the error rows in ``out``;
    ``tree``: None for a chain, else the packed tree P, whose collision rows follow its paths,
    :mod:`dlsik.clik._tree_collide`).

    Exactly one of F and tree is None: numba prunes a branch on ``x is None`` before typing only
    when x is an argument of type None (it cannot decide ``array is None``), so each variant
    tests the argument that is None in the other and compiles its own collision rows alone."""
    n = jtype.shape[0]
    L = ci[S_L]
    res = out_blocks(out, n, L, ne)
    M = ci[S_M]
    sb = step_blocks(st, n, L, M, m0)
    G = sb.G
    B = sb.B
    A = sb.A
    gains = sb.gains
    y = sb.y
    srt = sb.srt
    r = sb.r
    lo = sb.lo
    hi = sb.hi
    free = sb.free
    freeb = sb.freeb
    dqn = sb.dqn
    a = sb.a
    b = sb.b
    c = sb.c
    dq = sb.dq
    info = res.info
    warm = ci[S_WARM] != 0
    ci[S_WARM] = 1
    ev0 = level_blocks(st, 0, n, M, m0).ev
    flags = warm_flags(ci, n, L)
    if not warm:
        for i in range(n + 2):
            flags[i] = 0
    if ci[S_LIMITS] != 0:
        _bounds(q, ci[S_ACC] != 0, cfg, n, lo, hi, sb.conflict)
    else:
        for j in range(n):
            lo[j] = -math.inf
            hi[j] = math.inf
            sb.conflict[j] = 0.0
    # ---- main task: SNS (Flacco, De Luca & Khatib 2015) with the damped inverse in every solve
    kind = ci[S_KIND]
    p0 = cfg[C_P0]
    p1 = cfg[C_P1]
    filt = ci[S_FILT] != 0
    beta2 = cfg[C_BETA2]
    woff = ci[S_WOFF]
    weighted = woff > 0
    m_act = m0  # task rows that count (a zero task weight ignores its coordinate)
    vn = 0.0
    for i in range(m0):
        wt = cfg[woff + i] if weighted else 1.0
        m_act -= 1 if wt == 0.0 else 0
        vn += (wt * v[i]) ** 2
    vn = math.sqrt(vn) if vn < math.inf else _scaled_norm(v, cfg, woff, weighted, m0)
    limits_on = ci[S_LIMITS] != 0
    for j in range(n):  # a joint with weight 0, or a fixed one, is frozen: held at 0 like a saturated joint
        frozen = (weighted and cfg[woff + m0 + j] == 0.0) or (limits_on and _fixed(cfg, n, j, q[j]))
        free[j] = 0.0 if frozen else 1.0
        dqn[j] = 0.0
        dq[j] = 0.0
        freeb[j] = free[j]
        sb.grad[j] = 0.0
    R = ci[S_NR]
    nr = ci[S_NRUSE] if R > 0 else 0
    rb = row_blocks(ci, cfg, st, n, L, M, m0)
    clear_rows(rb, R)
    dmin = math.inf
    if ci[S_CI] > 0:  # the collision pairs within the influence distance become rows
        if F is not None:  # (pruned in the tree's variant)
            dmin = collision_rows(F, jtype, q, ci, cfg, st, rb, n, lo, hi)
        if tree is not None:  # (pruned in the chain's)
            dmin = tree_collision_rows(tree, q, ci, cfg, st, rb, n, lo, hi)
        nr = ci[S_NRUSE]
    na = 0  # rows held at a bound
    na_best = 0
    # a main task of 6 rows (a chain's tip, or a tree's one tip), or of more (a tree's stacked tips)
    # with no constraint row in use this cycle (collision rows only for the pairs within the
    # influence distance: with none, the step is the one without collision); isotropic damping and
    # no weights: the smallest eigenvalue alone for the schedule, the solve by Cholesky
    # (_tree_fast), in every SNS iteration (one that holds rows solves A = J P the same way)
    short = (m0 == 6 or nr == 0) and not weighted and not filt and kind != MANIPULABILITY
    if short and L > 1:  # the SingularityAvoidance gradient reads the eigenvectors: exact ones
        for lev in range(1, L):
            short = short and ci[int_row(lev) + R_KIND] != SINGULARITY
    chol = False
    Q0 = iteration_q(st, 0, n, L, M, m0)
    best = -1.0
    best_it = -1
    tr = 0.0
    lam2b = 0.0
    iters = 0
    # the smallest singular value from which the schedule's lam^2 no longer depends on it
    s_free = p0 if kind == SIGMA_BAND else (vn / p0 if kind == VELOCITY_BOUND else 0.0)
    lam2_free = schedule_lam2(kind, p0, p1, math.inf, vn, 0.0)
    tri = False
    proved = False  # the last iteration proved A A^T of full rank (a margin of 1e3 over the rank test)
    for it in range(n + 1):
        iters = it + 1
        nf = masked_weighted(J, free, cfg, woff, n, True, A, m0) if weighted else masked(J, free, m0, n, A)
        base = dqn
        if na > 0:  # A = J P and the held rows' particular solution (never with a weighted inverse)
            nf -= project_rows(J, free, dqn, rb, na, n, A, rb.dqs)
            base = rb.dqs
        sh = short
        # (6 rows: the sums in order, the same in every compiled caller; reassociated ones round by
        # how the caller's compilation vectorised them)
        tr = gram_fast(A, m0, n, G) if sh and m0 > 6 else gram_rows(A, m0, n, G)
        Q0 = iteration_q(st, it, n, L, M, m0)
        chol = False
        skip = False
        tri = False  # ev0, gains hold the tridiagonal form of this G (min_eig's d, e)
        # no smallest eigenvalue either when it is proved below the full-rank margin (G not positive
        # definite to rounding, or lambda_min <= m0 lb as trace(G^-1) <= m0 / lambda_min) and no damping
        # of the schedule can exceed that margin (its largest, at sigma = 0): the eigen path decides then.
        # With a larger damping the smallest eigenvalue may still take the Cholesky solve below.
        hopeless = False
        if sh and it > 0 and nf >= m0 and m_act == m0:
            margin = 1e3 * (RANK_RTOL * tr + 1e-300)
            undamped = schedule_lam2(kind, p0, p1, 0.0, vn, 0.0) <= margin
            if chol_factor(G, 0.0, m0, B):
                lb = 1.0 / chol_inv_frob2(B, m0, y)  # lambda_min >= lb
                skip = lb > margin and math.sqrt(lb) >= s_free
                hopeless = m0 * lb <= margin and undamped
            else:
                hopeless = undamped
        if skip:  # full rank, sigma >= s_free: lam^2 is the schedule's far value; no eigenvalues
            lam2 = lam2_free
            chol = lam2 == 0.0 or chol_factor(G, lam2, m0, B)
            skip = chol
        emin = -1.0
        if not skip and sh and not hopeless and nf >= m0 and m_act == m0:  # the smallest eigenvalue alone
            emin = min_eig(G, m0, B, ev0, gains, srt, y)
            tri = True
        if not skip and emin >= 0.0:  # full rank, with a margin over complement's rank test, or damped
            # so that no direction's gain is cut (every s_i^2 + lam^2 above it): the eigen path's solve
            sigma = math.sqrt(emin)
            lam2 = schedule_lam2(kind, p0, p1, sigma, vn, 0.0)
            cut = 1e3 * (RANK_RTOL * tr + 1e-300)
            chol = emin > cut or lam2 > cut
            if chol and it == 0:  # (no SingularityAvoidance gradient with the shortcut)
                info[O_SIGMA] = sigma
        proved = skip or emin > 1e3 * (RANK_RTOL * tr + 1e-300)
        if not skip and not chol:  # the eigenvectors decide: exact ones
            tri = False
            jacobi_eig(G, Q0, ev0, B, m0, flags[it] != 0)
            flags[it] = 1
            sigma = kth_largest(ev0, m0, min(m_act, nf), srt)
            if it == 0:
                info[O_SIGMA] = sigma
                if L > 1:
                    _gradient(J, Q0, ev0, weighted, ci, st, L, M, n, flags, sb, m0)
            lam2 = level_gains(ev0, m0, tr, sigma, kind, p0, p1, vn, filt, beta2, gains)
        if chol and not skip:  # B (Jacobi's scratch) holds the factor of A A^T + lam^2 I
            chol = chol_factor(G, lam2, m0, B)
            if not chol:  # pragma: no cover - a positive definite G + lam^2 I factors
                tri = False
                jacobi_eig(G, Q0, ev0, B, m0, True)
                sigma = kth_largest(ev0, m0, min(m_act, nf), srt)
                lam2 = level_gains(ev0, m0, tr, sigma, kind, p0, p1, vn, filt, beta2, gains)
        for i in range(m0):  # the (weighted) twist W v
            r[i] = v[i] * cfg[woff + i] if weighted else v[i]
        both = chol and it > 0  # (never weighted) both solves with the one factor, side by side
        if both:
            for i in range(m0):
                acc = 0.0
                for j in range(n):
                    acc += J[i, j] * base[j]
                sb.u[i] = acc
            chol_apply2(A, B, r, sb.u, m0, n, y, srt, a, c)
        elif chol:
            chol_apply(A, B, r, m0, n, y, a)
        else:
            apply_inverse(A, Q0, gains, r, m0, n, y, a)
        if it == 0:
            for j in range(n):
                b[j] = 0.0
        elif not both:  # b = dq_S - (J W)# J dq_S: the saturated joints' and held rows' share, compensated
            for i in range(m0):
                acc = 0.0
                for j in range(n):
                    acc += J[i, j] * base[j]
                r[i] = acc * cfg[woff + i] if weighted else acc
            apply_inverse(A, Q0, gains, r, m0, n, y, c)
        if weighted:  # dq = Wq^+ dq_t
            for j in range(n):
                a[j] *= cfg[woff + m0 + j]
                c[j] *= cfg[woff + m0 + j]
        if it > 0:
            for j in range(n):
                b[j] = base[j] - c[j]
        if not _finite2(a, b, lam2, n):  # finite input whose solve overflows
            return BAD_RANGE
        s, crit = row_scale(a, b, lo, hi, rb, nr, n, BOUND_TOL)
        if s > best:
            best = s
            best_it = it
            lam2b = lam2
            na_best = na
            for j in range(n):
                dq[j] = s * a[j] + b[j]
                freeb[j] = free[j]
        if s >= 1.0 or crit < 0 or nf - 1 < m_act:
            break
        if crit < n:  # saturate the most critical joint at the bound its unscaled speed passes
            free[crit] = 0.0
            dqn[crit] = hi[crit] if a[crit] + b[crit] > hi[crit] else lo[crit]
        else:  # hold the most critical row at the bound it passes
            if na >= min(R, n):
                break
            rb.act[na] = crit - n
            rb.dval[na] = row_value(a, b, rb, crit - n, n)
            na += 1
    info[O_SCALE] = max(best, 0.0)
    info[O_INFEASIBLE] = 1.0 if best < 0.0 else 0.0
    info[O_ITERS] = iters
    res.lam2[0] = lam2b
    res.scale[0] = max(best, 0.0)
    res.sigma[0] = info[O_SIGMA]
    for j in range(n):  # only rounding is removed here, unless no scale was feasible
        dq[j] = min(max(dq[j], lo[j]), hi[j])
    escaped = False
    if best < 0.0 and nr > 0:  # rows that ask for motion (a pair too close) come first
        escaped = escape_step(rb, nr, n, lo, hi, sb.a, sb.b, A, dq)
        if escaped:
            na_best = 0
            while na_best < min(R, n) and rb.act[na_best] >= 0.0:
                na_best += 1
    # ---- lower levels, each in the null space of those above (Chiaverini 1997, damped)
    if L > 1 and not escaped:
        # A, Q0, ev0 still hold the main level's decomposition when the best solve was the last one;
        # else the best iteration's own vectors are exact for its matrix (a warm start that is done)
        cur = tr if best_it == iters - 1 and not weighted else -1.0
        Qb = iteration_q(st, max(best_it, 0), n, L, M, m0)
        if na_best > 0:  # A = J P, not J D: the lower levels' null space is recomputed (_chain), warm-started
            cur = -1.0  # from iteration 0's vectors (J D when no joint saturated), leaving the held solve's own
            Qb = iteration_q(st, 0, n, L, M, m0)  # for the next cycle's warm start
        for j in range(n):
            rb.dqs[j] = dq[j]
        llo, lhi = lo, hi
        if ci[S_ACC] != 0 and limits_on:  # b, c (free after the main loop) hold the lower levels' box
            llo, lhi = b, c
            _lower_box(dq, lo, hi, cfg, n, llo, lhi)
        bad = lower_levels(q, J, dq, freeb, llo, lhi, ci, cfg, st, L, M, n, A, G, B, Qb, ev0, sb.grad, sb.dz,
                           sb.dzb, res.lam2, res.scale, res.sigma, cur, m0, short, short and proved, gains,
                           short and tri)
        if bad > 0:
            return RANGE_LEVEL + bad - 1
        if nr > 0:  # the lower levels' share, scaled so that no row is passed (the main task keeps)
            for j in range(n):
                sb.dz[j] = dq[j] - rb.dqs[j]
            sl = rows_dz_scale(sb.dz, rb.dqs, rb, nr, n)
            if sl < 1.0:
                for j in range(n):
                    dq[j] = rb.dqs[j] + sl * sb.dz[j]
                for lev in range(1, L):
                    res.scale[lev] *= sl
    if not _finite2(dq, dq, 0.0, n):
        return BAD_RANGE
    for j in range(n):
        res.dq[j] = dq[j]
        at_bound = (dq[j] >= hi[j] or dq[j] <= lo[j]) and math.isfinite(hi[j] - lo[j])
        res.saturated[j] = 1.0 if at_bound else 0.0
        res.conflict[j] = sb.conflict[j]
        cfg[C_H + 4 * n + j] = dq[j]
    rf = row_flags(out, n, L, R + 2, ne)
    for k in range(R):
        rf[k] = 0.0
    for i in range(na_best):
        rf[int(rb.act[i])] = 1.0
    rf[R] = dmin
    rf[R + 1] = na_best
    return OK


def tree_entry(P: FloatArray, jtype: IntArray, q: FloatArray, T_des: FloatArray, twist_des: FloatArray,
               ws: FloatArray, ci: IntArray, cfg: FloatArray, st: FloatArray, out: FloatArray) -> Any:
    """The compiled overload of :func:`tree_servo_step` for the numba types of these arguments
    (compiled, not called: a call would run a cycle), called without numba's type dispatch (about
    1 us of ten array arguments; the recipe of :mod:`dlsik.model._fastpath`, whose ``_nrt=False``
    does not apply here: the kernel's views are arrays returned by its helpers). The caller then
    passes arguments of exactly these types (the same P, jtype, ws, ci, cfg, st, out; q, T_des
    and twist_des C-contiguous writable float64 arrays of the same ndim); nothing checks them.
    Falls back to the dispatcher when this numba keeps its overloads elsewhere."""
    sig = tuple(nb.typeof(a) for a in (P, jtype, q, T_des, twist_des, ws, ci, cfg, st, out))
    try:
        tree_servo_step.compile(sig)
        return tree_servo_step.overloads[sig].entry_point
    except (AttributeError, KeyError, TypeError):
        return tree_servo_step
