"""Layout of the servo step's arrays (``ci``, ``cfg``, ``st``, ``out``), shared by its compiled parts.

For n joints and L levels (the main task and L - 1 lower levels) of at most M rows:

- ``ci`` (int64): the header (the ``S_*`` indices: L, M, the main schedule's kind, the
  filtered, limits, acceleration, warm and weights flags, the constraint rows' capacity R,
  the rows in use this cycle and their offset in ``cfg``, and the offsets of the collision
  blocks in ``ci``, ``cfg`` and ``st``: 0 without collision avoidance, see
  :mod:`dlsik.clik._collide`; the main task's rows m0 (6 per tip) and the error rows ne in
  ``out`` (6 per frame slot, :mod:`dlsik.clik._tree_prepare`; 6 and 6 for a chain), then one row of ``R_INTS`` per
  lower level (the ``R_*`` indices: task kind, rows m, schedule kind, offset of its data in
  ``cfg``, option), then the warm-start flags of the SNS iterations' eigenvectors (n + 2);
- ``cfg`` (float64): the header (the ``C_*`` indices: dt, margin, the main schedule's p0, p1,
  beta^2), then lower, upper, velocity, acceleration limits and the previous dq (n each),
  one row of ``R_FLOATS`` per lower level (the ``G_*`` indices: gain, p0, p1), then the levels'
  data (written by :mod:`dlsik.tasks`: joint indices there are stored as floats), then, for a
  weighted inverse (``ci[S_WOFF]`` > 0: their offset), the task weights (m0) and Wq^+ (n),
  then (``ci[S_ROFF]``) the constraint rows lo <= C dq <= hi beyond the joint bounds: C (R, n),
  lo (R,), hi (R,), written each cycle (collision pairs, see :mod:`dlsik.clik._rows`);
- ``st`` (float64): per level the blocks of :class:`LevelBlocks`, then those of
  :class:`StepBlocks` and :class:`LowerBlocks`, then the SNS iterations' warm-started m0 x m0
  eigenvectors (n + 2 of them: iteration i meets a similar matrix each cycle), then the
  constraint rows' scratch (:class:`RowBlocks`);
- ``out`` (float64): the blocks of :class:`OutBlocks` (e: ne rows), then one 1.0 / 0.0 per constraint row
  (active: held at its bound by the main task's solve), then the smallest collision distance
  of the cycle [m] (inf without collision avoidance) and the number of rows held.

Kernels read blocks by name (``s = step_blocks(st, n, L, M)``, ``s.lo``, ``s.free``).
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.singular._views import view1, view2

# and the S_*, R_*, C_*, G_*, O_* indices
__all__ = ["LevelBlocks", "StepBlocks", "LowerBlocks", "OutBlocks", "RowBlocks", "level_blocks", "step_blocks",
           "lower_blocks", "out_blocks", "row_blocks", "row_flags", "cfg_rows_size", "st_rows_size", "iteration_q", "warm_flags", "int_row", "float_row", "ci_size",
           "st_size", "out_size", "masked", "masked_weighted", "BOUND_TOL", "O_INFO"]

# ci header; a lower level's int row (R_INTS entries, level lev >= 1 at S_H + (lev - 1) R_INTS)
S_L, S_M, S_KIND, S_FILT, S_LIMITS, S_ACC, S_WARM, S_WOFF, S_NR, S_NRUSE, S_ROFF, S_CI, S_CF, S_CS, S_M0, S_NE = range(16)
S_H = 16
R_KIND, R_M, R_DAMPING, R_DATA, R_OPTION = range(5)
R_INTS = 5
# cfg header; a lower level's float row (R_FLOATS entries, after the 5 n limit entries)
C_DT, C_MARGIN, C_P0, C_P1, C_BETA2 = range(5)
C_H = 8
G_GAIN, G_P0, G_P1 = range(3)
R_FLOATS = 3
# out info block after dq (n) and e (m0): task scale, sigma_min_est, infeasible, iterations
O_SCALE, O_SIGMA, O_INFEASIBLE, O_ITERS = range(4)
O_INFO = 4
# tolerance of the bound checks (the final dq is clipped exactly; this is rounding only)
BOUND_TOL = 1e-12

_EXTRA = 5  # n x n blocks of the lower levels: Z, Z2, C, V, scratch


class LevelBlocks(NamedTuple):
    """One level's blocks: its rows J (M, n) and desired velocity v (M,) (the first m rows used),
    and ev (m0,) (level 0: the eigenvalues of the main task's m0 x m0 Gram matrix)."""

    J: FloatArray
    v: FloatArray
    ev: FloatArray


class StepBlocks(NamedTuple):
    """Scratch of the main task (SNS), whose frame tasks have m0 = 6 k rows (k tips): G, B (m0, m0),
    A (m0, n), gains, y, srt, r (m0,) (also used for the main level's null space by the lower levels); per joint
    (n,): the bounds lo, hi, the free masks free, freeb, the saturated speeds dqn, the SNS
    terms a, b, c (after the SNS loop, b and c hold the lower levels' bounds under acceleration
    limits), the step dq, the lower levels' dz, dzb, the gradient grad and vmin, the bound
    conflicts; and u (m0,)."""

    G: FloatArray
    B: FloatArray
    A: FloatArray
    gains: FloatArray
    y: FloatArray
    srt: FloatArray
    r: FloatArray
    lo: FloatArray
    hi: FloatArray
    free: FloatArray
    freeb: FloatArray
    dqn: FloatArray
    a: FloatArray
    b: FloatArray
    c: FloatArray
    dq: FloatArray
    dz: FloatArray
    dzb: FloatArray
    grad: FloatArray
    vmin: FloatArray
    conflict: FloatArray
    u: FloatArray


class LowerBlocks(NamedTuple):
    """Scratch of the lower levels: null-space bases Z, Z2 and C, V, Bs (n, n), W (m0, n),
    Bz (M, n), evc, t, g, y, gains, srt (n,: indexed by the r <= n null-space coordinates) and
    the level's residual res (M,: indexed by its m <= M rows)."""

    Z: FloatArray
    Z2: FloatArray
    C: FloatArray
    V: FloatArray
    Bs: FloatArray
    W: FloatArray
    Bz: FloatArray
    evc: FloatArray
    t: FloatArray
    g: FloatArray
    y: FloatArray
    gains: FloatArray
    srt: FloatArray
    res: FloatArray


class OutBlocks(NamedTuple):
    """The step's results: dq (n,), e (m0,), info (O_INFO,: the O_* indices), per level
    lam2, scale and sigma (L,), and 1.0 / 0.0 per joint: saturated, limit conflict (n,)."""

    dq: FloatArray
    e: FloatArray
    info: FloatArray
    lam2: FloatArray
    scale: FloatArray
    sigma: FloatArray
    saturated: FloatArray
    conflict: FloatArray


def ci_size(n: int, L: int) -> int:
    """Length of ``ci`` for n joints and L levels (whatever the main task's rows m0)."""
    return S_H + R_INTS * (L - 1) + n + 2


def out_size(n: int, L: int, R: int = 0, m0: int = 6) -> int:
    """Length of ``out`` for n joints, L levels, R constraint rows and m0 main task rows (then the
    smallest collision distance, inf without collision avoidance, and the number of rows held)."""
    return n + m0 + O_INFO + 3 * L + 2 * n + R + 2


def cfg_rows_size(n: int, R: int) -> int:
    """Length of the constraint rows' block of ``cfg``: C (R, n), lo, hi (R,)."""
    return R * n + 2 * R


def st_rows_size(n: int, R: int, m0: int = 6) -> int:
    """Length of the constraint rows' scratch in ``st`` (see :class:`RowBlocks`)."""
    a = min(R, n)
    return a * n + 3 * a * a + m0 * a + a * n + 4 * a + R + n


@nb.njit(cache=True, inline="always")
def _level_size(n: int, M: int, m0: int) -> int:
    return M * n + M + m0


@nb.njit(cache=True, inline="always")
def _step_offset(n: int, L: int, M: int, m0: int) -> int:
    return L * _level_size(n, M, m0)


@nb.njit(cache=True, inline="always")
def _lower_offset(n: int, L: int, M: int, m0: int) -> int:
    return _step_offset(n, L, M, m0) + 2 * m0 * m0 + m0 * n + 4 * m0 + 14 * n + m0


@nb.njit(cache=True, inline="always")
def _iter_offset(n: int, L: int, M: int, m0: int) -> int:
    return _lower_offset(n, L, M, m0) + _EXTRA * n * n + m0 * n + M * n + 6 * n + M


@nb.njit(cache=True)
def st_size(n: int, L: int, M: int, m0: int = 6) -> int:
    """Length of ``st`` for n joints, L levels of at most M rows and a main task of m0 rows
    (without the constraint rows' scratch, which follows: :func:`st_rows_size`)."""
    return _iter_offset(n, L, M, m0) + m0 * m0 * (n + 2)


class RowBlocks(NamedTuple):
    """The constraint rows beyond the joint bounds, lo <= C dq <= hi (inputs, in ``cfg``): C (R, n),
    lo, hi (R,); and the main solve's scratch for the a <= min(R, n) rows held at a bound: Ch
    (a, n) those rows on the free joints, H, Qh, Bh (a, a) their Gram matrix, its eigenvectors and
    scratch, JC (m0, a) = J Ch^T, K (a, n) = H^+ Ch, evh, t, dval (a,) the eigenvalues, scratch and
    the values held; act (R,) the indices of the held rows in the order they were held (-1 after the
    last); dqs (n,) the particular solution dq_S (and the main task's step before the lower levels)."""

    C: FloatArray
    lo: FloatArray
    hi: FloatArray
    Ch: FloatArray
    H: FloatArray
    Qh: FloatArray
    Bh: FloatArray
    JC: FloatArray
    K: FloatArray
    evh: FloatArray
    t: FloatArray
    t2: FloatArray
    dval: FloatArray
    act: FloatArray
    dqs: FloatArray


@nb.njit(cache=True, inline="always")
def row_blocks(ci: IntArray, cfg: FloatArray, st: FloatArray, n: int, L: int, M: int, m0: int = 6) -> RowBlocks:
    """The constraint rows' blocks (R = ci[S_NR] of them; ci[S_NRUSE] in use this cycle)."""
    R = ci[S_NR]
    a = min(R, n)
    o = ci[S_ROFF]
    C = view2(cfg, o, R, n)
    lo = view1(cfg, o + R * n, R)
    hi = view1(cfg, o + R * n + R, R)
    p = _iter_offset(n, L, M, m0) + m0 * m0 * (n + 2)
    Ch = view2(st, p, a, n)
    p += a * n
    H = view2(st, p, a, a)
    Qh = view2(st, p + a * a, a, a)
    Bh = view2(st, p + 2 * a * a, a, a)
    p += 3 * a * a
    JC = view2(st, p, m0, a)
    p += m0 * a
    K = view2(st, p, a, n)
    p += a * n
    return RowBlocks(C, lo, hi, Ch, H, Qh, Bh, JC, K, view1(st, p, a), view1(st, p + a, a),
                     view1(st, p + 2 * a, a), view1(st, p + 3 * a, a), view1(st, p + 4 * a, R),
                     view1(st, p + 4 * a + R, n))


@nb.njit(cache=True, inline="always")
def row_flags(out: FloatArray, n: int, L: int, R: int, m0: int = 6) -> FloatArray:
    """The per-row active flags (R,) after the blocks of :class:`OutBlocks`."""
    return view1(out, n + m0 + O_INFO + 3 * L + 2 * n, R)


@nb.njit(cache=True, inline="always")
def int_row(lev: int) -> int:
    """Offset in ``ci`` of lower level lev's int row (lev >= 1)."""
    return S_H + (lev - 1) * R_INTS


@nb.njit(cache=True, inline="always")
def float_row(lev: int, n: int) -> int:
    """Offset in ``cfg`` of lower level lev's float row (lev >= 1)."""
    return C_H + 5 * n + (lev - 1) * R_FLOATS


@nb.njit(cache=True, inline="always")
def warm_flags(ci: IntArray, n: int, L: int) -> IntArray:
    """The n + 2 warm-start flags of the SNS iterations' eigenvectors (1: warm)."""
    o = S_H + R_INTS * (L - 1)
    return view1(ci, o, n + 2)  # (a slice would count references)


@nb.njit(cache=True, inline="always")
def level_blocks(st: FloatArray, lev: int, n: int, M: int, m0: int = 6) -> LevelBlocks:
    """Level lev's blocks (0: the main task)."""
    o = lev * _level_size(n, M, m0)
    return LevelBlocks(view2(st, o, M, n), view1(st, o + M * n, M), view1(st, o + M * n + M, m0))


@nb.njit(cache=True, inline="always")
def iteration_q(st: FloatArray, it: int, n: int, L: int, M: int, m0: int = 6) -> FloatArray:
    """The warm-started eigenvectors (m0, m0) of SNS iteration it (0 .. n + 1)."""
    return view2(st, _iter_offset(n, L, M, m0) + m0 * m0 * it, m0, m0)


@nb.njit(cache=True, inline="always")
def step_blocks(st: FloatArray, n: int, L: int, M: int, m0: int = 6) -> StepBlocks:
    """The main task's scratch blocks."""
    o = _step_offset(n, L, M, m0)
    G = view2(st, o, m0, m0)
    B = view2(st, o + m0 * m0, m0, m0)
    o += 2 * m0 * m0
    A = view2(st, o, m0, n)
    o += m0 * n
    m1 = (view1(st, o, m0), view1(st, o + m0, m0), view1(st, o + 2 * m0, m0), view1(st, o + 3 * m0, m0))
    o += 4 * m0
    return StepBlocks(G, B, A, m1[0], m1[1], m1[2], m1[3], view1(st, o, n), view1(st, o + n, n),
                      view1(st, o + 2 * n, n), view1(st, o + 3 * n, n), view1(st, o + 4 * n, n),
                      view1(st, o + 5 * n, n), view1(st, o + 6 * n, n), view1(st, o + 7 * n, n),
                      view1(st, o + 8 * n, n), view1(st, o + 9 * n, n), view1(st, o + 10 * n, n),
                      view1(st, o + 11 * n, n), view1(st, o + 12 * n, n), view1(st, o + 13 * n, n),
                      view1(st, o + 14 * n, m0))


@nb.njit(cache=True, inline="always")
def lower_blocks(st: FloatArray, n: int, L: int, M: int, m0: int = 6) -> LowerBlocks:
    """The lower levels' scratch blocks."""
    o = _lower_offset(n, L, M, m0)
    W = view2(st, o + 5 * n * n, m0, n)
    Bz = view2(st, o + 5 * n * n + m0 * n, M, n)
    o2 = o + _EXTRA * n * n + m0 * n + M * n
    return LowerBlocks(view2(st, o, n, n), view2(st, o + n * n, n, n), view2(st, o + 2 * n * n, n, n),
                       view2(st, o + 3 * n * n, n, n), view2(st, o + 4 * n * n, n, n), W, Bz,
                       view1(st, o2, n), view1(st, o2 + n, n), view1(st, o2 + 2 * n, n),
                       view1(st, o2 + 3 * n, n), view1(st, o2 + 4 * n, n), view1(st, o2 + 5 * n, n),
                       view1(st, o2 + 6 * n, M))


@nb.njit(cache=True, inline="always")
def out_blocks(out: FloatArray, n: int, L: int, m0: int = 6) -> OutBlocks:
    """The result blocks of ``out``."""
    o = n + m0 + O_INFO
    return OutBlocks(view1(out, 0, n), view1(out, n, m0), view1(out, n + m0, O_INFO), view1(out, o, L),
                     view1(out, o + L, L), view1(out, o + 2 * L, L), view1(out, o + 3 * L, n),
                     view1(out, o + 3 * L + n, n))


@nb.njit(cache=True, error_model="numpy")
def masked(J: FloatArray, free: FloatArray, m: int, n: int, A: FloatArray) -> int:
    """A = J diag(free); returns the number of free joints."""
    nf = 0
    for j in range(n):
        nf += int(free[j])
        for i in range(m):
            A[i, j] = J[i, j] * free[j]
    return nf


@nb.njit(cache=True, error_model="numpy")
def masked_weighted(J: FloatArray, free: FloatArray, cfg: FloatArray, woff: int, n: int, values: bool,
                    A: FloatArray, m0: int = 6) -> int:
    """A = W J diag(free) Wq^+ (``values``) or its pattern (rows with W_i > 0, unweighted) for the
    null space, J (m0, n), the weights [W (m0), Wq^+ (n)] at cfg[woff]; returns the number of
    free joints."""
    nf = 0
    for j in range(n):
        nf += int(free[j])
        wq = cfg[woff + m0 + j] if values else 1.0
        for i in range(m0):
            wt = cfg[woff + i]
            A[i, j] = J[i, j] * free[j] * wq * (wt if values else (1.0 if wt > 0.0 else 0.0))
    return nf
