"""The damped inverse's state: integer and float headers and named blocks (docs/architecture.md).

A :class:`dlsik.DampedInverse` whose active problem is m x n (m rows with a task weight > 0,
n columns with a joint weight > 0; p = min(m, n), r = max(m, n)) keeps two arrays, each
followed by its estimator's (:mod:`dlsik.singular._layout`) in the same allocation, so that
the compiled solve takes one int64 and one float64 state array:

- ``iw`` (int64, length :func:`iw_size`): the header (the ``I_*`` indices: the full and the
  active shape, schedule kind, filtered and weighted flags, the path taken, the fallback
  counter), then the active row indices (m,) and column indices (n,);
- ``ws`` (float64, length :func:`ws_size`): the header (the ``F_*`` indices: the schedule's
  parameters p0, p1, the floor beta^2, rcond, the last lam^2), then the blocks of
  :class:`DlsBlocks`, in that order.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.singular._views import view1, view2

__all__ = ["DlsBlocks", "dls_blocks", "iw_size", "ws_size", "I_H", "F_H"]  # and the I_* / F_* indices

# integer header (iw); then rows (m,), cols (n,)
I_M, I_N, I_MA, I_NA, I_KIND, I_FILTERED, I_WEIGHTED, I_PATH, I_FALLBACKS = range(9)
I_H = 9
# float header (ws); then the blocks
F_P0, F_P1, F_BETA2, F_RCOND, F_LAM2 = range(5)
F_H = 8  # blocks start here (a multiple of 4 entries: 32-byte offsets, as the allocation's)
# values of iw[I_PATH]: how the last solve factored
PATH_SHARED, PATH_FACTOR, PATH_SVD = 0, 1, 2


class DlsBlocks(NamedTuple):
    """Views into ``ws`` (C-contiguous), in storage order.

    tw (m,): the active task weights; jwi (n,): the active diagonal of Wq^+; then scratch:
    Jt (m, n) = W J Wq^+, K (p, r) = Jt^T when m > n, A (p, p) = K K^T, L (p, p) its factor,
    L2 (p, p), b (p,) the right-hand side, vt (m,) = W v, lam2_dir (p,) the per-direction
    damping, dq_t (n,) the solution before Wq^+.
    """

    tw: FloatArray
    jwi: FloatArray
    Jt: FloatArray
    K: FloatArray
    A: FloatArray
    L: FloatArray
    L2: FloatArray
    b: FloatArray
    vt: FloatArray
    lam2_dir: FloatArray
    dq_t: FloatArray


@nb.njit(cache=True, error_model="numpy", inline="always")
def iw_size(m: int, n: int) -> int:
    """Length of ``iw`` for an active m x n problem."""
    return I_H + m + n


@nb.njit(cache=True, error_model="numpy", inline="always")
def ws_size(m: int, n: int) -> int:
    """Length of ``ws`` for an active m x n problem."""
    p, r = min(m, n), max(m, n)
    return F_H + 2 * m + 2 * n + m * n + p * r + 3 * p * p + 2 * p


@nb.njit(cache=True, error_model="numpy", inline="always")
def dls_indices(iw: IntArray, m: int, n: int) -> tuple[IntArray, IntArray]:
    """(rows (m,), cols (n,)): the active row and column indices in ``iw``."""
    return view1(iw, I_H, m), view1(iw, I_H + m, n)


@nb.njit(cache=True, error_model="numpy", inline="always")
def dls_blocks(ws: FloatArray, m: int, n: int) -> DlsBlocks:
    """The named blocks of ``ws`` for an active m x n problem (views: writing them writes ``ws``)."""
    p = min(m, n)
    r = max(m, n)
    o = F_H
    tw = view1(ws, o, m)
    o += m
    jwi = view1(ws, o, n)
    o += n
    Jt = view2(ws, o, m, n)
    o += m * n
    K = view2(ws, o, p, r)
    o += p * r
    A = view2(ws, o, p, p)
    o += p * p
    L = view2(ws, o, p, p)
    o += p * p
    L2 = view2(ws, o, p, p)
    o += p * p
    b = view1(ws, o, p)
    o += p
    vt = view1(ws, o, m)
    o += m
    lam2_dir = view1(ws, o, p)
    o += p
    return DlsBlocks(tw, jwi, Jt, K, A, L, L2, b, vt, lam2_dir, view1(ws, o, n))
