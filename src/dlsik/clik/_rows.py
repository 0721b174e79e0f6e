"""Constraint rows beyond the joint bounds in the servo step's SNS: lo <= C dq <= hi (docs/servo.md).

The joint bounds are the rows C = I and are handled by masking (a saturated joint leaves the
free set). A general row c^T dq (a collision pair's velocity damper, docs/collision.md) is
held at its bound the same way when it becomes critical: the main task is then solved in the
null space of the held rows on the free joints, and the held rows get their values from the
least-norm particular solution. With D = diag(free), dq_N the saturated joints' speeds,
Ch = C_S D the held rows on the free joints and d their values:

    P = D - Ch^T (Ch Ch^T)^+ Ch,      dq_S = dq_N + Ch^T (Ch Ch^T)^+ (d - C_S dq_N)

and the task is solved as before with A = J P in place of J D and dq_S in place of dq_N
(Flacco, De Luca & Khatib 2015 with the joints generalised to rows). With no row held both
reduce exactly to the joint-only step.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray
from dlsik.clik._layout import RowBlocks
from dlsik.clik._sns import RANK_RTOL, jacobi_eig

__all__ = ["project_rows", "row_scale", "clear_rows", "row_slack"]


@nb.njit(cache=True, error_model="numpy")
def clear_rows(rb: RowBlocks, R: int) -> None:
    """No row held (the first min(R, n) entries: no more rows are ever held)."""
    act = rb.act
    for k in range(min(R, rb.Ch.shape[0])):
        act[k] = -1.0


@nb.njit(cache=True, error_model="numpy")
def project_rows(J: FloatArray, free: FloatArray, dqn: FloatArray, rb: RowBlocks, na: int, n: int,
                 A: FloatArray, dqs: FloatArray) -> int:
    """A (m0, n) <- J P and dqs (n,) <- dq_S for the na held rows (A holds J D on entry); returns
    the rank of the held rows on the free joints."""
    if na == 1:
        return _project_one(J, free, dqn, rb, n, A, dqs)
    return _project_many(J, free, dqn, rb, na, n, A, dqs)


@nb.njit(cache=True, error_model="numpy")
def _project_many(J: FloatArray, free: FloatArray, dqn: FloatArray, rb: RowBlocks, na: int, n: int,
                  A: FloatArray, dqs: FloatArray) -> int:
    """:func:`project_rows` for any na >= 1: the eigen-decomposition of the held rows' Gram matrix."""
    m0 = A.shape[0]
    # the blocks are taken out once: a block read inside a loop costs a reference count
    Ch, C, act, H, evh, t, t2, K, JC = rb.Ch, rb.C, rb.act, rb.H, rb.evh, rb.t, rb.t2, rb.K, rb.JC
    Qh, Bh, dval = rb.Qh, rb.Bh, rb.dval
    for i in range(na):
        k = int(act[i])
        for j in range(n):
            Ch[i, j] = C[k, j] * free[j]
    tr = 0.0
    for i in range(na):
        for l in range(i, na):
            acc = 0.0
            for j in range(n):
                acc += Ch[i, j] * Ch[l, j]
            H[i, l] = acc
            H[l, i] = acc
        tr += H[i, i]
    jacobi_eig(H, Qh, evh, Bh, na, False)
    tiny = RANK_RTOL * tr + 1e-300
    rank = 0
    for i in range(na):
        if evh[i] > tiny:
            rank += 1
    for i in range(na):  # the residual of the held rows at dq_N
        k = int(act[i])
        acc = 0.0
        for j in range(n):
            acc += C[k, j] * dqn[j]
        t[i] = dval[i] - acc
    _pinv_apply(Qh, evh, Bh, na, tiny, t, t2)  # t2 = H^+ t
    for j in range(n):
        acc = 0.0
        for i in range(na):
            acc += Ch[i, j] * t2[i]
        dqs[j] = dqn[j] + acc
    for j in range(n):  # K = H^+ Ch, column by column
        for i in range(na):
            t[i] = Ch[i, j]
        _pinv_apply(Qh, evh, Bh, na, tiny, t, t2)
        for i in range(na):
            K[i, j] = t2[i]
    for r in range(m0):  # JC = (J D) Ch^T, then A -= JC K
        for i in range(na):
            acc = 0.0
            for j in range(n):
                acc += A[r, j] * Ch[i, j]
            JC[r, i] = acc
    for r in range(m0):
        for j in range(n):
            acc = 0.0
            for i in range(na):
                acc += JC[r, i] * K[i, j]
            A[r, j] -= acc
    return rank


@nb.njit(cache=True, error_model="numpy")
def _project_one(J: FloatArray, free: FloatArray, dqn: FloatArray, rb: RowBlocks, n: int, A: FloatArray,
                 dqs: FloatArray) -> int:
    """:func:`project_rows` for one held row c (a 1 x 1 Gram matrix h = |c_D|^2): the same
    operations in the same order, without the eigen-decomposition and the pseudo-inverse's
    loops (the general path's sums of one term are written ``0.0 + x``, as it rounds them)."""
    m0 = A.shape[0]
    Ch, C, act, dval, K = rb.Ch, rb.C, rb.act, rb.dval, rb.K
    k = int(act[0])
    h = 0.0
    for j in range(n):
        v = C[k, j] * free[j]
        Ch[0, j] = v
        h += v * v
    keep = h > RANK_RTOL * h + 1e-300
    acc = 0.0
    for j in range(n):  # the held row's residual at dq_N
        acc += C[k, j] * dqn[j]
    t2 = 0.0 + ((0.0 + (dval[0] - acc)) / h if keep else 0.0)
    for j in range(n):
        dqs[j] = dqn[j] + (0.0 + Ch[0, j] * t2)
        K[0, j] = 0.0 + ((0.0 + Ch[0, j]) / h if keep else 0.0)
    for r in range(m0):  # A -= (A c_D) K
        acc = 0.0
        for j in range(n):
            acc += A[r, j] * Ch[0, j]
        for j in range(n):
            A[r, j] -= 0.0 + acc * K[0, j]
    return 1 if keep else 0


@nb.njit(cache=True, error_model="numpy", inline="always")
def _pinv_apply(Qh: FloatArray, evh: FloatArray, Bh: FloatArray, na: int, tiny: float, x: FloatArray,
                y: FloatArray) -> None:
    """y = H^+ x with H = Qh diag(evh) Qh^T (eigenvalues below tiny dropped; Bh's first row scratch)."""
    for i in range(na):
        acc = 0.0
        for l in range(na):
            acc += Qh[l, i] * x[l]
        Bh[0, i] = acc / evh[i] if evh[i] > tiny else 0.0
    for l in range(na):
        acc = 0.0
        for i in range(na):
            acc += Qh[l, i] * Bh[0, i]
        y[l] = acc


@nb.njit(cache=True, error_model="numpy")
def row_scale(a: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray, rb: RowBlocks, nr: int, n: int,
              tol: float) -> tuple[float, int]:
    """The largest s in [0, 1] with lo <= s a + b <= hi on the joints and lo_k <= c_k^T (s a + b)
    <= hi_k on the rows not held (the task scaling factor of ``scale_factor`` over both). Returns
    (s, crit): crit < n a joint, crit >= n row crit - n, -1 nothing limits s; s = -1 when no s in
    [0, 1] is feasible."""
    s_max = math.inf
    s_min = -math.inf
    crit = -1
    crit_min = -1
    C, rlo, rhi, act = rb.C, rb.lo, rb.hi, rb.act  # taken out once (see project_rows)
    for j in range(n + nr):
        if j < n:
            aj = a[j]
            low = lo[j] - b[j]
            high = hi[j] - b[j]
        else:
            k = j - n
            if _held(act, k, n):
                continue
            aj = 0.0
            be = 0.0
            for i in range(n):
                aj += C[k, i] * a[i]
                be += C[k, i] * b[i]
            low = rlo[k] - be
            high = rhi[k] - be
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
        if smn > s_min:
            s_min = smn
            crit_min = j
    # a row that needs more than the task gives (a push-out) is the one to hold next; joints as before
    if s_max >= 1.0:
        if s_min <= 1.0:
            return 1.0, -1
        return -1.0, (crit_min if crit_min >= n else crit)
    if s_min > s_max or s_max < 0.0:
        return -1.0, (crit_min if crit_min >= n and s_min > s_max else crit)
    return s_max, crit


@nb.njit(cache=True, error_model="numpy")
def row_slack(C: FloatArray, k: int, lo_k: float, jlo: FloatArray, jhi: FloatArray, n: int) -> bool:
    """Whether the row lo_k <= c_k^T dq (no upper bound) holds with room to spare for every dq in
    the joint box [jlo, jhi]: its least value over the box, sum_j min(c_kj jlo_j, c_kj jhi_j),
    exceeds lo_k by more than 1e-9 of the magnitudes involved (rounding). Such a row can never
    limit the step: the step's dq always ends inside the box, and within it the row is met, so
    leaving it out changes no scale the SNS finds (only, where no scale is feasible at all, which
    constraint it holds next). An unbounded box entry (a joint without limits) never gives room."""
    low = 0.0
    mag = abs(lo_k)
    for j in range(n):
        c = C[k, j]
        if c > 0.0:
            low += c * jlo[j]
            mag += c * max(abs(jlo[j]), abs(jhi[j]))
        elif c < 0.0:
            low += c * jhi[j]
            mag -= c * max(abs(jlo[j]), abs(jhi[j]))
    return low - 1e-9 * mag > lo_k


@nb.njit(cache=True, error_model="numpy", inline="always")
def _held(act: FloatArray, k: int, n: int) -> bool:
    """Whether row k is among the held rows ``act`` (their indices, -1 after the last)."""
    for i in range(min(act.shape[0], n)):
        if act[i] < 0.0:
            return False
        if int(act[i]) == k:
            return True
    return False


@nb.njit(cache=True, error_model="numpy")
def row_value(a: FloatArray, b: FloatArray, rb: RowBlocks, k: int, n: int) -> float:
    """The bound row k passes at s = 1 (the value it is held at); when rounding puts the row on
    its bound, the bound on the side the task moves it to (never an infinite one)."""
    v = 0.0
    al = 0.0
    C = rb.C
    for j in range(n):
        v += C[k, j] * (a[j] + b[j])
        al += C[k, j] * a[j]
    lo = rb.lo[k]
    hi = rb.hi[k]
    if v < lo:
        return lo
    if v > hi:
        return hi
    return lo if (al < 0.0 and math.isfinite(lo)) or not math.isfinite(hi) else hi


@nb.njit(cache=True, error_model="numpy")
def rows_dz_scale(dz: FloatArray, dq: FloatArray, rb: RowBlocks, nr: int, n: int) -> float:
    """The largest s in [0, 1] with lo_k <= c_k^T (dq + s dz) <= hi_k for every row (the lower
    levels' share; dq, the main task's step, meets the rows)."""
    s = 1.0
    C, rlo, rhi = rb.C, rb.lo, rb.hi
    for k in range(nr):
        al = 0.0
        be = 0.0
        for j in range(n):
            al += C[k, j] * dz[j]
            be += C[k, j] * dq[j]
        if al > 0.0:
            s = min(s, max((rhi[k] - be) / al, 0.0))
        elif al < 0.0:
            s = min(s, max((rlo[k] - be) / al, 0.0))
    if not math.isfinite(s):
        return 0.0
    return s


@nb.njit(cache=True, error_model="numpy")
def escape_step(rb: RowBlocks, nr: int, n: int, lo: FloatArray, hi: FloatArray, ones: FloatArray,
                zeros: FloatArray, A: FloatArray, dq: FloatArray) -> bool:
    """When no task scale is feasible because rows ask for motion (a pair closer than its
    minimum distance, lo_k > 0): dq = the least-norm speed meeting those rows at their bounds,
    scaled into the joint bounds; the main task gets nothing this cycle. Returns False when no
    row asks for motion (dq untouched). ``ones``/``zeros`` (n,) scratch; A (m0, n) scratch."""
    na = 0
    act, rlo, dval = rb.act, rb.lo, rb.dval
    cap = min(act.shape[0], n)
    for k in range(nr):
        if rlo[k] > 0.0 and na < cap:
            act[na] = k
            dval[na] = rlo[k]
            na += 1
    if na == 0:
        return False
    for j in range(n):
        ones[j] = 1.0
        zeros[j] = 0.0
    for r in range(A.shape[0]):
        for j in range(n):
            A[r, j] = 0.0
    project_rows(A, ones, zeros, rb, na, n, A, dq)
    s = 1.0
    for j in range(n):  # the largest s <= 1 with lo <= s dq <= hi (0 lies inside the bounds)
        if dq[j] > hi[j] and dq[j] > 0.0:
            s = min(s, max(hi[j], 0.0) / dq[j])
        elif dq[j] < lo[j] and dq[j] < 0.0:
            s = min(s, min(lo[j], 0.0) / dq[j])
    for j in range(n):
        dq[j] = min(max(s * dq[j], lo[j]), hi[j])
    for i in range(na, cap):
        act[i] = -1.0
    return True
