"""The burst form of the batch kernel: time budgets of :func:`dlsik.solve_ik_batch`."""

from __future__ import annotations

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.ik._kernels import solve_attempts

__all__ = ["solve_batch_burst"]


@nb.njit(cache=True, parallel=True)
def solve_batch_burst(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, T_des: FloatArray,
    Q0: FloatArray, we: FloatArray, params: FloatArray, seed: int, first: int, last: int,
    active: IntArray, Q_best: FloatArray, states: FloatArray, found: IntArray,
) -> None:
    """Attempts ``first .. last - 1`` of the targets ``active`` (indices into the batch), on all cores.

    The burst form of :func:`solve_batch`, for time budgets checked between bursts: since an
    attempt's start is a pure function of (seed, attempt), bursts give the same answers as
    one call when no budget stops them.
    """
    for k in nb.prange(active.shape[0]):
        b = active[k]
        found[b] = solve_attempts(
            F, jtype, limits, wrap, T_des[b], Q0[b], we, params, seed, first, last, Q_best[b], states[b]
        )
