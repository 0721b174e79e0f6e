"""Collision-free position IK with several tips: the restarts after a solution in collision
(docs/collision.md, docs/trees.md).

A converged attempt counts only when every checked pair is at least ``min_distance`` apart
(:class:`dlsik.ik._collision.FreeCheck`, the check a chain's solve uses). When it is not, the
solution is forgotten (the best cost is reset) and the attempts after it run on, with the
iterations already spent counted against the budget: what :func:`dlsik.solve_ik` does between
its bursts, so that a batch element resumed here ends as the single solve of its target does.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.ik._kernels import ST_BEST
from dlsik.ik._multi_kernels import MultiTask, _attempts
from dlsik.model._tree_kernels import tree_view

__all__ = ["resolve_in_collision", "resume_multi", "resume_multi_serial"]


@nb.njit(cache=True)
def _resume_element(tree: tuple, task: MultiTask, b: int, T_des: FloatArray, Q0: FloatArray, seed: int,
                    attempts: int, Q_best: FloatArray, states: FloatArray, tip_err: FloatArray, found: IntArray) -> None:
    """Element b of :func:`resume_multi`: forget its solution, run the attempts after it."""
    states[b, ST_BEST] = np.inf
    first = found[b] + 1
    found[b] = -1 if first >= attempts else _attempts(tree, task, T_des[b], Q0[b], seed, first, attempts,
                                                      Q_best[b], states[b], tip_err[b])


@nb.njit(cache=True, parallel=True)
def resume_multi(P: FloatArray, bodies: IntArray, we: FloatArray, limits: FloatArray, wrap: IntArray,
                 params: FloatArray, T_des: FloatArray, Q0: FloatArray, seed: int, attempts: int, idx: IntArray,
                 Q_best: FloatArray, states: FloatArray, tip_err: FloatArray, found: IntArray) -> None:
    """For each element b = idx[k] whose solution (attempt found[b] >= 0) is in collision: forget
    it and run attempts found[b] + 1 .. attempts - 1 (found[b] <- the next converged attempt, or -1)."""
    tree = tree_view(P)
    task = MultiTask(bodies, we, limits, wrap, params)
    for k in nb.prange(idx.shape[0]):
        _resume_element(tree, task, np.int64(idx[k]), T_des, Q0, seed, attempts, Q_best, states, tip_err, found)


@nb.njit(cache=True, nogil=True)
def resume_multi_serial(P: FloatArray, bodies: IntArray, we: FloatArray, limits: FloatArray, wrap: IntArray,
                        params: FloatArray, T_des: FloatArray, Q0: FloatArray, seed: int, attempts: int,
                        idx: IntArray, Q_best: FloatArray, states: FloatArray, tip_err: FloatArray,
                        found: IntArray) -> None:
    """:func:`resume_multi` on the calling thread without the GIL, for the reach map's threaded
    engine (one block per core): a kernel of its own (numba names a cache entry by module, name
    and line, so a copy of the parallel kernel's ``py_func`` would share that kernel's entry)."""
    tree = tree_view(P)
    task = MultiTask(bodies, we, limits, wrap, params)
    for k in range(idx.shape[0]):
        _resume_element(tree, task, np.int64(idx[k]), T_des, Q0, seed, attempts, Q_best, states, tip_err, found)


def resolve_in_collision(check: object, args: tuple[object, ...], attempts: int, Q: FloatArray, states: FloatArray,
                         tip_err: FloatArray, found: IntArray, *, serial: bool = False,
                         lock: object = None, report: bool = True) -> FloatArray | None:
    """Rounds of :func:`resume_multi` until every converged answer is clear of collision (or has
    run out of attempts); ``args`` = (P, bodies, we, limits, wrap, params, T_des, Q0, seed).
    Returns the answers' smallest distances (B,) [m] (inf with no checked pair), or None when
    not ``report``. ``lock``: held around the batched distances (the map's threads take turns)."""
    kernel = resume_multi_serial if serial else resume_multi
    B = Q.shape[0]
    todo = np.flatnonzero(found >= 0)
    while todo.size:  # each round moves every answer in collision to a later attempt, or to none
        d = _distances(check, Q[todo], lock)
        clear = d.min(axis=1) >= check.min_distance if d.shape[1] else np.ones(todo.size, dtype=bool)  # type: ignore[attr-defined]
        hit = todo[~clear]
        if hit.size == 0:
            break
        kernel(*args, attempts, hit, Q, states, tip_err, found)
        todo = hit[found[hit] >= 0]
    if not report:
        return None
    dmin = np.full(B, np.inf)
    if B:
        d = _distances(check, Q, lock)
        if d.shape[1]:
            dmin = d.min(axis=1)
    return dmin


def _distances(check: object, Q: FloatArray, lock: object) -> FloatArray:
    if lock is None:
        return check.distances(Q)  # type: ignore[attr-defined, no-any-return]
    with lock:  # type: ignore[attr-defined]
        return check.distances(Q)  # type: ignore[attr-defined, no-any-return]
