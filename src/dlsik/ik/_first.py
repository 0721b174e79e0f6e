"""The per-call fast path of :func:`dlsik.solve_ik`: its checks and its first burst in one compiled call.

A warm ``solve_ik`` call on a (4, 4) target costs a few microseconds of arithmetic and, done
the plain way, as much again around it: three compiled checks (the pose, the weights, the
projection of q0), each a numba dispatch, then the 13-argument dispatch of
:func:`dlsik.ik._kernels.solve_attempts`. :func:`solve_start` does all of it in one call: it
copies the target, the weights and q0 into arrays of its own (so they may have any layout and
be read-only), checks them as the Python boundary does, and runs the first burst of attempts.
It is called through the entry point of its one compiled overload (:data:`SOLVE_START`, found
on first use), without numba's type dispatch.

Nothing checks the types of the arguments, so the caller passes exactly: the :class:`Chain`
arrays (C-contiguous, F float64 (n+1, 4, 4), jtype and wrap int64 (n,), limits float64
(4, n)), T, q0 and we float64 ndarrays of ndim 2, 1 and 1 (any layout), params, q_best and
state C-contiguous float64 1-D, seed and last Python ints. Sizes and values are checked here:
on any mismatch (a wrong shape, a target that is not a rigid transform, weights not all
finite and >= 0 with one > 0, a q0 not finite) it returns :data:`REFUSED` having run nothing,
and the caller takes the validating path, which raises the precise error or coerces.
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.ik import _kernels as K
from dlsik.ik._setup import POSE_TOL, Chain, _is_pose, _weights_max

__all__ = ["REFUSED", "SOLVE_START", "chain_fits", "resolve", "solve_start"]

REFUSED = -3  # solve_start's answer for arguments it does not take (nothing run)


@nb.njit(cache=True)
def solve_start(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, T_in: FloatArray, q0_in: FloatArray,
    we_in: FloatArray, params: FloatArray, seed: int, first: int, last: int, q_best: FloatArray, state: FloatArray,
) -> int:
    """Check the target, weights and start of one solve and run its attempts first .. last - 1.

    T_in (4, 4) a rigid transform (as :func:`dlsik.ik._setup.check_target`'s fast accept),
    we_in (6,) valid weights (divided by their largest here, as
    :func:`~dlsik.ik._setup.check_weights` does), q0_in (n,) finite (projected into the limits
    here, as :func:`~dlsik.ik._setup.check_q0` does; when ``first`` is 0 q_best starts as that
    projection). The same arguments with the next ``first`` run the next burst. Returns what :func:`~dlsik.ik._kernels.solve_attempts` returns, or :data:`REFUSED`.
    """
    n = jtype.shape[0]
    if T_in.shape[0] != 4 or T_in.shape[1] != 4 or q0_in.shape[0] != n or we_in.shape[0] != 6:
        return REFUSED
    if q_best.shape[0] != n or state.shape[0] < K.N_STATE:
        return REFUSED
    T = np.empty((4, 4))
    for i in range(4):
        for j in range(4):
            T[i, j] = T_in[i, j]
    if not _is_pose(T, POSE_TOL):
        return REFUSED
    big = _weights_max(we_in)
    if big <= 0.0:
        return REFUSED
    we = np.empty(6)
    for i in range(6):
        we[i] = we_in[i] if big == 1.0 else we_in[i] / big
    q0 = np.empty(n)
    for i in range(n):
        x = q0_in[i]
        if not math.isfinite(x):
            return REFUSED
        q0[i] = x
    K._project(q0, limits[0], limits[1], wrap)
    if first == 0:
        for i in range(n):
            q_best[i] = q0[i]
    return K.solve_attempts(F, jtype, limits, wrap, T, q0, we, params, seed, first, last, q_best, state)


def chain_fits(chain: Chain) -> bool:
    """Whether the chain's arrays have the types :data:`SOLVE_START` was compiled for."""
    F, jtype, limits, wrap = chain.F, chain.jtype, chain.limits, chain.wrap
    return (F.dtype == np.float64 and F.ndim == 3 and F.flags.c_contiguous
            and limits.dtype == np.float64 and limits.ndim == 2 and limits.flags.c_contiguous
            and jtype.dtype == np.int64 and jtype.ndim == 1 and jtype.flags.c_contiguous
            and wrap.dtype == np.int64 and wrap.ndim == 1 and wrap.flags.c_contiguous)


def _signature(chain: Chain) -> tuple[Any, ...]:
    """The one overload compiled: the chain's own array types (read-only or not), T, q0 and we
    of any layout, the rest C-contiguous writable."""
    anyf = np.zeros(8)[::2]
    return tuple(nb.typeof(a) for a in (
        chain.F, chain.jtype, chain.limits, chain.wrap, np.zeros((4, 8))[:, ::2], anyf, anyf,
        np.zeros(K.N_PARAMS), 0, 0, 0, np.zeros(2), np.zeros(K.N_STATE)))


def resolve(chain: Chain) -> Any:
    """Compile (or load from numba's cache) :func:`solve_start`'s overload and return its entry
    point (the dispatcher itself when this numba keeps no entry points)."""
    from dlsik._compile import ensure

    signature = _signature(chain)
    ensure(solve_start, signature, exclusive=False)
    overload = getattr(solve_start, "overloads", {}).get(signature)
    return getattr(overload, "entry_point", solve_start)


# (F, jtype, limits, wrap, T, q0, we, params, seed, first, last, q_best, state) -> int, or None before the
# first call resolves it (dlsik.ik.solve)
SOLVE_START: Any = None
