"""The per-call fast path of :func:`dlsik.solve_ik`: its checks and its first burst in one compiled call.

A warm ``solve_ik`` call on a (4, 4) target costs a few microseconds of arithmetic and, done
the plain way, as much again around it: three compiled checks (the pose, the weights, the
projection of q0), each a numba dispatch, then the 13-argument dispatch of
:func:`dlsik.ik._kernels.solve_attempts`. :func:`solve_start` does all of it in one call: it
copies the target, the weights and q0 into arrays of its own (so they may have any layout and
be read-only), checks them as the Python boundary does, and runs the first burst of attempts.
It is called through the entry point of its one compiled overload (:data:`SOLVE_START`, found
on first use), without numba's type dispatch.

When numba's cache lacks that overload (:func:`dlsik._compile.in_cache`), the first solve of
a process does not wait for its compilation (about 10 s): :func:`interpret` runs the same Python function, and the kernels it calls, in
the interpreter (:func:`dlsik._compile.uncompiled`: the same float64 operations in the same
order, so the same bits), one attempt per call, for at most :data:`INTERPRET_SECONDS`. A solve
done within it returns from there (a one-off ``dlsik ik`` compiles no IK kernel); else the
caller compiles and continues with the next attempt, with the same answer, since attempts
are pure functions of (seed, attempt). Later solves compile. With the overload in the cache,
the first solve loads it (off the clock) and runs compiled.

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
import time
from typing import Any

import numba as nb
import numpy as np

from dlsik._compile import in_cache, uncompiled
from dlsik._typing import FloatArray, IntArray
from dlsik.ik import _kernels as K
from dlsik.ik._kernels import N_STATE, _project, solve_attempts
from dlsik.ik._setup import POSE_TOL, Chain, _is_pose, _weights_max

__all__ = ["INTERPRET_SECONDS", "REFUSED", "SOLVE_START", "cached", "chain_fits", "interpret", "resolve", "solve_start"]

REFUSED = -3  # solve_start's answer for arguments it does not take (nothing run)
# wall-clock seconds the first solve of a process may run interpreted before it compiles (about
# 0.3 ms per iteration for six joints: some 300 iterations, ten attempts of the default 30)
INTERPRET_SECONDS = 0.1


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
    if q_best.shape[0] != n or state.shape[0] < N_STATE:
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
    _project(q0, limits[0], limits[1], wrap)
    if first == 0:
        for i in range(n):
            q_best[i] = q0[i]
    return solve_attempts(F, jtype, limits, wrap, T, q0, we, params, seed, first, last, q_best, state)


_INTERPRETED: list[bool] = []  # [True] once a solve of this process has run interpreted


def interpret(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, T_in: FloatArray, q0_in: FloatArray,
    we_in: FloatArray, params: FloatArray, seed: int, attempts: int, max_iterations: int, q_best: FloatArray,
    state: FloatArray,
) -> tuple[int, int]:
    """The first solve of a process, interpreted: :func:`solve_start`'s attempts 0, 1, ... one
    call each, until one converges, the target is out of reach, the iteration budget or the
    attempts are spent, or :data:`INTERPRET_SECONDS` have passed (checked between attempts).

    Returns (found, next): what the last call returned (:data:`REFUSED`, UNREACHABLE, an
    attempt, or -1) and the first attempt not yet run, from which the compiled kernel goes on.
    Any later call, or any error in the interpreter (an input the compiled kernel would take
    differently), returns (-1, 0): nothing usable, the caller solves compiled from the start.
    No ``timeout`` applies here: like the compilation it stands for, this is first-use work.
    """
    if _INTERPRETED:
        return -1, 0
    _INTERPRETED.append(True)
    run = uncompiled(solve_start)
    end = time.perf_counter() + INTERPRET_SECONDS
    found = -1
    first = 0
    try:
        with np.errstate(all="ignore"):  # uint64 wrap-around in the restarts' hash, as compiled
            while first < attempts:
                found = run(F, jtype, limits, wrap, T_in, q0_in, we_in, params, seed, first, first + 1, q_best, state)
                if found == REFUSED:
                    return REFUSED, 0
                first += 1
                if found != -1 or state[K.ST_ITER] >= max_iterations or time.perf_counter() > end:
                    break
    except Exception:  # noqa: BLE001 - the compiled kernel then answers from attempt 0
        return -1, 0
    return found, first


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


def cached(chain: Chain) -> bool:
    """Whether numba's cache on disk holds :func:`solve_start`'s overload for this chain
    (:func:`dlsik._compile.in_cache`: nothing loaded or compiled). A first solve runs compiled
    when it does (loading takes milliseconds, off the clock), interpreted (:func:`interpret`)
    when it does not."""
    return in_cache(solve_start, _signature(chain))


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
