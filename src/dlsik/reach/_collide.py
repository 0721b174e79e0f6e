"""Collision-free maps: the solves of a block that count only solutions clear of collision.

With ``compute(..., collision=...)`` a target counts as reached only when its solution keeps
every checked pair of the robot's collision model (and the scene) at least ``min_distance``
apart, the check of :func:`dlsik.solve_ik` with ``collision=`` (:mod:`dlsik.ik._collision`).
A converged attempt in collision is dropped and the target's next restarts go on, in rounds:

1. :func:`solve_keep` solves every target of the block from its first start (the fused
   kernel's targets and starts, :func:`dlsik.reach._kernels.solve_and_measure`) and keeps
   each solution q, its solver state and the converged attempt;
2. the converged solutions' pair distances are computed in one batched call
   (``robot.distances`` on the solutions, :class:`dlsik.ik._collision.FreeCheck`); each one
   in collision resumes from the attempt after it (:func:`resume`), until every target has
   a free solution or has run out of attempts (at most ``attempts`` rounds);
3. :func:`measure_list` measures the free solutions.

Every target is solved alone, from its own start and the solver's seeded restarts, so its
answer equals ``solve_ik_batch(..., collision=...)`` on it (tested bit for bit) and does not
depend on the block, the engine or the thread.
"""

from __future__ import annotations

import json
import threading
from typing import Any

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.errors import InputError
from dlsik.ik._compiled import solve_element
from dlsik.ik._kernels import N_STATE, ST_BEST, _project, solve_attempts
from dlsik.reach._kernels import _measure, first_start

__all__ = ["collision_description", "free_check_of", "measure_list", "resume", "solve_free", "solve_keep"]

# the batched distances run on all cores: blocks solved in threads take turns (numba's workqueue
# threading layer, used where OpenMP and TBB are missing, must not be entered by two threads at once)
_DISTANCES = threading.Lock()


@nb.njit(cache=True)
def _target_and_start(t: int, seed: int, limits: FloatArray, P: FloatArray, voxel_ids: np.ndarray, R: FloatArray,
                      T_des: FloatArray, q0: FloatArray) -> None:
    """Target t = v O + o of a block: T_des (4, 4) <- (R[o], P[v]), and q0 (n,) <- its first start
    (:func:`dlsik.reach._kernels.first_start`, before projection), as the fused kernel sets them up."""
    O = R.shape[0]
    v = t // O
    o = t - v * O
    T_des[:] = 0.0
    for i in range(3):
        for j in range(3):
            T_des[i, j] = R[o, i, j]
        T_des[i, 3] = P[v, i]
    T_des[3, 3] = 1.0
    first_start(seed, voxel_ids[v] * np.uint64(O) + np.uint64(o), limits[2], limits[3], q0)


@nb.njit(cache=True, error_model="numpy")
def _keep_one(
    t: int, F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, we: FloatArray, params: FloatArray,
    seed: int, attempts: int, P: FloatArray, voxel_ids: np.ndarray, R: FloatArray,
    Q: FloatArray, states: FloatArray, found: IntArray,
) -> None:
    """Target t of :func:`solve_keep` (the arguments after ``t`` are that kernel's)."""
    T_des = np.empty((4, 4))
    q0 = np.empty(jtype.shape[0])
    _target_and_start(t, seed, limits, P, voxel_ids, R, T_des, q0)
    found[t] = solve_element(F, jtype, limits, wrap, T_des, q0, we, params, seed, attempts, Q[t], states[t])


@nb.njit(cache=True, parallel=True, error_model="numpy")
def solve_keep(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, we: FloatArray, params: FloatArray,
    seed: int, attempts: int, P: FloatArray, voxel_ids: np.ndarray, R: FloatArray,
    Q: FloatArray, states: FloatArray, found: IntArray,
) -> None:
    """Solve the targets t = v O + o of a block as :func:`dlsik.reach._kernels.solve_and_measure`
    does, keeping the answer Q[t] (n,), the solver state states[t] (N_STATE,) and the converged
    attempt found[t] (-1 none, UNREACHABLE beyond reach) instead of measuring it."""
    for t in nb.prange(P.shape[0] * R.shape[0]):  # t as int64, as in the serial kernel: one compiled target function
        _keep_one(np.int64(t), F, jtype, limits, wrap, we, params, seed, attempts, P, voxel_ids, R, Q, states, found)


@nb.njit(cache=True, error_model="numpy")
def _resume_one(
    t: int, F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, we: FloatArray, params: FloatArray,
    seed: int, attempts: int, P: FloatArray, voxel_ids: np.ndarray, R: FloatArray,
    Q: FloatArray, states: FloatArray, found: IntArray,
) -> None:
    """Target t of :func:`resume` (the arguments after ``t`` are that kernel's, without idx)."""
    T_des = np.empty((4, 4))
    q0 = np.empty(jtype.shape[0])
    _target_and_start(t, seed, limits, P, voxel_ids, R, T_des, q0)
    _project(q0, limits[0], limits[1], wrap)
    states[t, ST_BEST] = np.inf
    first = found[t] + 1
    found[t] = -1 if first >= attempts else solve_attempts(F, jtype, limits, wrap, T_des, q0, we, params, seed,
                                                           first, attempts, Q[t], states[t])


@nb.njit(cache=True, parallel=True, error_model="numpy")
def resume(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, we: FloatArray, params: FloatArray,
    seed: int, attempts: int, P: FloatArray, voxel_ids: np.ndarray, R: FloatArray, idx: IntArray,
    Q: FloatArray, states: FloatArray, found: IntArray,
) -> None:
    """For each target t = idx[k] whose solution (attempt found[t] >= 0) is in collision: forget
    it and run attempts found[t] + 1 .. attempts - 1 on (the budget already spent counts), as
    :func:`dlsik.solve_ik` with ``collision=`` goes on past a solution in collision."""
    for k in nb.prange(idx.shape[0]):
        _resume_one(idx[k], F, jtype, limits, wrap, we, params, seed, attempts, P, voxel_ids, R, Q, states, found)


@nb.njit(cache=True, parallel=True, error_model="numpy")
def measure_list(F: FloatArray, jtype: IntArray, Q: FloatArray, idx: IntArray, rows: IntArray, lo: FloatArray,
                 span: FloatArray, tol: float, max_sweeps: int, sig_min: FloatArray, prod: FloatArray,
                 margin: FloatArray) -> None:
    """The measures (as :func:`dlsik.reach._kernels.measure_batch`) of the solutions Q[idx[k]]."""
    for k in nb.prange(idx.shape[0]):
        t = idx[k]
        sig_min[t], prod[t], margin[t] = _measure(F, jtype, Q[t], rows, lo, span, tol, max_sweeps)


# Serial versions without the GIL, for the engine that runs one block per core in threads: the
# same per-target functions, so the same bytes. Functions of their own, not njit of the parallel
# kernels' py_func: numba's cache names an entry by the function's module, name and line, not by
# its flags, so a serial and a parallel copy of one function would load each other's code.
@nb.njit(cache=True, nogil=True, error_model="numpy")
def solve_keep_serial(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, we: FloatArray, params: FloatArray,
    seed: int, attempts: int, P: FloatArray, voxel_ids: np.ndarray, R: FloatArray,
    Q: FloatArray, states: FloatArray, found: IntArray,
) -> None:
    """:func:`solve_keep` on the calling thread."""
    for t in range(P.shape[0] * R.shape[0]):
        _keep_one(t, F, jtype, limits, wrap, we, params, seed, attempts, P, voxel_ids, R, Q, states, found)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def resume_serial(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, we: FloatArray, params: FloatArray,
    seed: int, attempts: int, P: FloatArray, voxel_ids: np.ndarray, R: FloatArray, idx: IntArray,
    Q: FloatArray, states: FloatArray, found: IntArray,
) -> None:
    """:func:`resume` on the calling thread."""
    for k in range(idx.shape[0]):
        _resume_one(idx[k], F, jtype, limits, wrap, we, params, seed, attempts, P, voxel_ids, R, Q, states, found)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def measure_list_serial(F: FloatArray, jtype: IntArray, Q: FloatArray, idx: IntArray, rows: IntArray, lo: FloatArray,
                        span: FloatArray, tol: float, max_sweeps: int, sig_min: FloatArray, prod: FloatArray,
                        margin: FloatArray) -> None:
    """:func:`measure_list` on the calling thread."""
    for k in range(idx.shape[0]):
        t = idx[k]
        sig_min[t], prod[t], margin[t] = _measure(F, jtype, Q[t], rows, lo, span, tol, max_sweeps)


def collision_description(collision: Any) -> str | None:
    """The canonical JSON text (sorted keys) of what a map's collision check depends on:
    ``{"min_distance": d [m], "self_collision": bool, "scene": {"obstacles": {...}} or null}``
    (the scene as placed now, in the obstacle file's schema, :func:`dlsik.geometry.scene_to_dict`).

    ``collision``: None, a :class:`dlsik.Collision`, or such a description as a dict (read back
    from a stored map); raises InputError naming ``collision`` for anything else.
    """
    from dlsik.clik.collision import Collision
    from dlsik.geometry.files import scene_from_dict, scene_to_dict

    if collision is None:
        return None
    if isinstance(collision, Collision):
        desc = {"min_distance": collision.min_distance, "self_collision": collision.self_collision,
                "scene": None if collision.scene is None else scene_to_dict(collision.scene)}
    elif isinstance(collision, dict):
        if set(collision) != {"min_distance", "self_collision", "scene"}:
            raise InputError(f"collision: expected the fields ['min_distance', 'scene', 'self_collision'], got "
                             f"{sorted(map(str, collision))}")
        made = _collision_of(collision)
        return collision_description(made)
    else:
        raise InputError(f"collision: expected a dlsik.Collision or None, got {type(collision).__name__}")
    if collision.scene is not None:
        scene_from_dict(desc["scene"], "collision.scene")  # what is stored must read back
    return json.dumps(desc, sort_keys=True, allow_nan=False)


def _collision_of(desc: dict[str, Any]) -> Any:
    """The :class:`dlsik.Collision` of a description (influence and gain: the IK check ignores them)."""
    from dlsik.clik.collision import Collision
    from dlsik.geometry.files import scene_from_dict

    scene = desc["scene"]
    d = desc["min_distance"]
    if isinstance(d, bool) or not isinstance(d, (int, float)):
        raise InputError(f"collision.min_distance: expected a number [m] >= 0, got {d!r}")
    return Collision(None if scene is None else scene_from_dict(scene, "collision.scene"),
                     self_collision=desc["self_collision"], min_distance=float(d),
                     influence=max(2.0 * float(d), float(d) + 0.1))


def free_check_of(robot: Any, description: str) -> Any:
    """The :class:`dlsik.ik._collision.FreeCheck` of a map's collision description (kept per robot)."""
    from dlsik.ik._collision import FreeCheck

    key = ("reach_free_check", description)
    check = robot._cache.get(key)
    if check is None:
        check = robot._cache[key] = FreeCheck(robot, _collision_of(json.loads(description)))
    return check


def solve_free(robot: Any, check: Any, head: tuple[Any, ...], P: FloatArray, voxel_ids: np.ndarray, R: FloatArray,
               serial: bool) -> tuple[FloatArray, IntArray]:
    """The block's answers ``(Q (T, n), found (T,))``: found[t] >= 0 only for a solution clear of
    collision (steps 1 and 2 of the module's description); ``head`` is
    :meth:`dlsik.ik._compiled.BatchArguments.head`."""
    n = robot.dof
    T = P.shape[0] * R.shape[0]
    Q = np.empty((T, n))
    states = np.empty((T, N_STATE))
    found = np.empty(T, dtype=np.int64)
    keep, again = (solve_keep_serial, resume_serial) if serial else (solve_keep, resume)
    keep(*head, P, voxel_ids, R, Q, states, found)
    todo = np.flatnonzero(found >= 0)
    while todo.size:  # each round moves every target in collision to a later attempt, or to none
        with _DISTANCES:
            d = check.distances(Q[todo])
        clear = d.min(axis=1) >= check.min_distance if d.shape[1] else np.ones(todo.size, dtype=bool)
        hit = todo[~clear]
        if hit.size == 0:
            break
        again(*head, P, voxel_ids, R, hit, Q, states, found)
        todo = hit[found[hit] >= 0]
    return Q, found
