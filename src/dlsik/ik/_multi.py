"""Position IK with several targets, one per tip of a tree: the dict forms of :func:`dlsik.solve_ik`
and :func:`dlsik.solve_ik_batch` (docs/trees.md).

``targets`` maps tip names to targets, each in any of the single-target forms (a pose (4, 4),
a position (3,), a position + quaternion (7,); batched (B, ...) for the batch). The tips that
are named form the stacked task (:mod:`dlsik.ik._multi_kernels`); a tip left out is free.
``weights``: None (each tip's default: ``(1, 1, 1, 0.1, 0.1, 0.1)``, or position-only for a
(3,) target), one (6,) for every tip, or a dict tip -> (6,) (the tips it leaves out take
their default). The stacked weights are divided by their largest entry, so the tips' relative
weights are kept. An attempt runs up to ``attempt_iterations`` iterations per targeted tip (k
tips converge together more slowly than one: on the two-arm trees of ``benchmarks/trees.py``
twice the single-tip length cut the 99th percentile of the iterations by about a third, and
longer attempts gave nothing more), and every other restart is partial (see
:mod:`dlsik.ik._multi_kernels`). A chain robot takes a dict too, of its one tip (``robot.tips[0]`` or
``"tip"``): that is the single-target solve itself.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.errors import InputError, UnknownNameError
from dlsik.ik import _multi_kernels as MK
from dlsik.ik._collision import free_check
from dlsik.ik._kernels import N_STATE, ST_ATTEMPTS, ST_BEST, ST_ITER, ST_POS, ST_ROT, project_rows
from dlsik.ik._setup import DEFAULT_WEIGHTS, POSE_TOL, _is_pose, check_budgets
from dlsik.ik._targets import POSITION_ONLY, as_poses, check_position_range
from dlsik.ik.result import MultiBatchIKResult, MultiIKResult, multi_ik_result
from dlsik.model import Robot
from dlsik.model.tree import TreeRobot
from dlsik.validation import check_array, check_pose, check_scalar

__all__ = ["TreeSetup", "tree_setup", "solve_ik_multi", "solve_ik_batch_multi", "chain_target"]

_F64 = np.dtype(np.float64)
_BURST = 4
_READY: set[int] = set()  # kernels compiled or loaded in this process


def _ready_once(dispatcher: Any, args: tuple[Any, ...]) -> None:
    """Compile or load ``dispatcher`` before a clock runs, typing the arguments only on the
    first call (numba's typeof of 14 arguments costs a good part of a short solve); a later
    compilation for other types is left out of the clocks by :mod:`dlsik._compile`."""
    if id(dispatcher) not in _READY:
        from dlsik.ik.solve import _ready

        _ready(dispatcher, args)
        _READY.add(id(dispatcher))


@dataclass(frozen=True)
class TreeSetup:
    """What the kernels need of a tree robot: limits (4, n), wrap (n,), the mid configuration,
    and ``reach`` = inf, ``origin`` = 0 (no reach-ball test for several tips)."""

    robot: TreeRobot
    limits: FloatArray
    wrap: IntArray
    q_mid: FloatArray
    origin: FloatArray
    reach: float


def tree_setup(robot: TreeRobot) -> TreeSetup:
    """The kernel arrays of a tree robot, kept on the robot (robots are immutable)."""
    hit = robot._cache.get("ik.tree")
    if hit is None:
        lower, upper, jtype = robot.lower, robot.upper, robot._jtype
        wrap = (jtype == 0) & ~np.isfinite(lower) & ~np.isfinite(upper)
        lo = np.where(np.isfinite(lower), lower, -math.pi)
        hi = np.where(np.isfinite(upper), upper, math.pi)
        limits = np.ascontiguousarray(np.stack([lower, upper, lo, hi]))
        hit = robot._cache["ik.tree"] = TreeSetup(robot, limits, wrap.astype(np.int64), robot.mid_configuration().copy(),
                                                  np.zeros(3), math.inf)
    return hit


def _names(targets: Mapping[Any, Any], robot: Robot, what: str) -> list[str]:
    """The targeted tips in the robot's tip order; unknown names raise, listing the tips."""
    if not targets:
        raise InputError(f"{what}: expected at least one tip target, got an empty mapping; tips: {', '.join(robot.tips)}")
    for name in targets:
        if name not in robot.tips:
            raise UnknownNameError(f"{what}: {name!r} is not a tip of {robot.name}; tips: {', '.join(robot.tips)}")
    return [t for t in robot.tips if t in targets]


def chain_target(robot: Robot, targets: Mapping[Any, Any], weights: Any, what: str) -> tuple[Any, Any]:
    """(target, weights) of a dict naming a chain's one tip (``robot.tips[0]`` or ``"tip"``)."""
    if len(targets) != 1 or next(iter(targets)) not in (robot.tips[0], "tip"):
        bad = [k for k in targets if k not in (robot.tips[0], "tip")] or list(targets)
        raise UnknownNameError(f"{what}: {bad[0]!r} is not a tip of {robot.name}; tips: {robot.tips[0]}"
                               if len(targets) == 1 else
                               f"{what}: expected one target for the chain's one tip {robot.tips[0]!r}, got {list(targets)}")
    key = next(iter(targets))
    if isinstance(weights, Mapping):
        extra = [k for k in weights if k != key]
        if extra:
            raise UnknownNameError(f"weights: {extra[0]!r} is not a targeted tip; targeted: {key}")
        weights = weights.get(key)
    return targets[key], weights


def _tip_target(value: Any, name: str, batch: bool, xyzw: bool) -> tuple[FloatArray, bool]:
    """One tip's target(s) as poses ((4, 4), or (B, 4, 4) for a batch) and the position-only flag."""
    if (not batch and type(value) is np.ndarray and value.dtype == _F64 and value.shape == (4, 4)
            and value.flags.c_contiguous and _is_pose(value, POSE_TOL)):
        return value, False
    built = as_poses(value, name, batch=batch, xyzw=xyzw)
    if built is not None:
        return (built[0] if batch else built[0][0]), built[1]
    T = np.array(check_pose(value, name, batch=batch))
    check_position_range(T.reshape(-1, 4, 4)[:, :3, 3], name)
    return T, False


def _weights(weights: Any, names: list[str], position_only: list[bool]) -> FloatArray:
    """The stacked weights (6k,), each >= 0, not all zero per tip, divided by the largest."""
    if isinstance(weights, Mapping):
        for key in weights:
            if key not in names:
                raise UnknownNameError(f"weights: {key!r} is not a targeted tip; targeted: {', '.join(names)}")
    rows = []
    for name, pos in zip(names, position_only):
        w = weights.get(name) if isinstance(weights, Mapping) else weights
        label = f"weights[{name!r}]" if isinstance(weights, Mapping) else "weights"
        if w is None:
            rows.append(POSITION_ONLY if pos else DEFAULT_WEIGHTS)
            continue
        w = check_array(w, label, [(6,)])
        if np.any(w < 0.0):
            raise InputError(f"{label}: expected 6 values >= 0, got {w.tolist()}")
        if not np.any(w > 0.0):
            raise InputError(f"{label}: expected at least one positive weight, got all zero")
        rows.append(w)
    we = np.concatenate(rows)
    return we / we.max()


def _q0(q0: Any, setup: TreeSetup, batch: int | None) -> FloatArray:
    """Start configuration(s) projected into the limits, as :func:`dlsik.ik._setup.check_q0`."""
    n = setup.q_mid.shape[0]
    if q0 is None:
        return setup.q_mid.copy() if batch is None else np.repeat(setup.q_mid[None], batch, axis=0)
    shapes: list[tuple[int | None, ...]] = [(n,)] if batch is None else [(n,), (batch, n)]
    q = check_array(q0, "q0", shapes)
    q = np.array(np.broadcast_to(q, (batch, n)) if batch is not None else q, order="C")
    if not project_rows(q.reshape(-1, n), setup.limits[0], setup.limits[1], setup.wrap):
        check_array(q, "q0")
    return q


def _task(robot: TreeRobot, targets: Mapping[Any, Any], weights: Any, batch: bool, xyzw: bool,
          what: str) -> tuple[list[str], FloatArray, FloatArray, IntArray]:
    """(targeted tips, T_des (k, 4, 4) or (B, k, 4, 4), stacked weights (6k,), bodies (k,)).

    With the default weights, (weights, bodies) are kept on the robot per (tips, position-only
    flags): a solve in a loop builds them once (the kernels never write them)."""
    names = _names(targets, robot, what)
    poses, flags = [], []
    for name in names:
        T, pos = _tip_target(targets[name], f"{what}[{name!r}]", batch, xyzw)
        poses.append(T)
        flags.append(pos)
    if batch:
        sizes = {name: T.shape[0] for name, T in zip(names, poses)}
        if len(set(sizes.values())) != 1:
            raise InputError(f"{what}: expected the same number of targets for every tip, got {sizes}")
        T_des = np.ascontiguousarray(np.stack(poses, axis=-3))
    else:
        T_des = np.empty((len(names), 4, 4))
        for t, T in enumerate(poses):
            T_des[t] = T
    key = ("ik.task", tuple(names), tuple(flags))
    hit = robot._cache.get(key) if weights is None else None
    if hit is None:
        bodies = np.array([robot.tip_bodies[robot.tips.index(n)] for n in names], dtype=np.int64)
        hit = (np.ascontiguousarray(_weights(weights, names, flags)), bodies)
        if weights is None:
            robot._cache[key] = hit
    return names, T_des, hit[0], hit[1]


def solve_ik_multi(robot: Any, targets: Mapping[Any, Any], q0: Any, *, pos_tol: Any, rot_tol: Any, timeout: Any,
                   max_iterations: Any, restarts: Any, seed: Any, weights: Any, attempt_iterations: Any,
                   xyzw: bool, collision: Any = None) -> MultiIKResult:
    """``solve_ik(robot, {tip: target, ...})`` on a tree (arguments as :func:`dlsik.solve_ik`).

    ``collision``: a :class:`dlsik.Collision`: a converged attempt counts only with every
    checked pair (self pairs, arm to arm included, and links against obstacles) at least
    ``min_distance`` apart; else it is forgotten and the restarts go on (docs/collision.md)."""
    from dlsik.ik import solve

    t0 = solve._clock()
    if collision is None and weights is None and q0 is None and (xyzw is False or xyzw is True):
        fast = _solve_fast(robot, targets, pos_tol, rot_tol, timeout, max_iterations, restarts, seed,
                           attempt_iterations, t0, solve)
        if fast is not None:
            return fast
    _clock, _params, _reason, _restarts = solve._clock, solve._params, solve._reason, solve._restarts
    setup = tree_setup(robot)
    names, T_des, we, bodies = _task(robot, targets, weights, False, xyzw, "target")
    q_start = _q0(q0, setup, None)
    pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations = check_budgets(
        pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations)
    if timeout is not None and not (type(timeout) is float and 0.0 < timeout < math.inf):
        timeout = check_scalar(timeout, "timeout", low=0.0, low_open=True)
    check = free_check(robot, collision)
    params = _params(setup, pos_tol, rot_tol, max_iterations, attempt_iterations * len(names))  # type: ignore[arg-type]
    q_best = q_start.copy()
    dmin = None
    state = np.empty(N_STATE)
    tip_err = np.full((len(names), 2), np.inf)
    attempts, first, found = restarts + 1, 0, -1
    args = (robot.tree, bodies, we, setup.limits, setup.wrap, params, T_des, q_start, seed)
    _ready_once(MK.solve_attempts_multi, (*args, first, first, q_best, state, tip_err))
    while first < attempts:
        last = min(first + _BURST, attempts)
        found = MK.solve_attempts_multi(*args, first, last, q_best, state, tip_err)
        first = last
        if found >= 0 and check is not None:
            free, dmin = check(q_best)
            if not free:  # a solution in collision: forget it, go on with the next restart
                first = found + 1
                state[ST_BEST] = math.inf
                found = -1
        if found != -1 or state[ST_ITER] >= max_iterations:
            break
        if timeout is not None and _clock() - t0 > timeout:
            break
    iterations, started = int(state[ST_ITER]), int(state[ST_ATTEMPTS])
    if check is not None and found < 0:  # the answer is the best unconverged configuration
        dmin = check(q_best)[1]
    return multi_ik_result(q_best, found >= 0, float(state[ST_POS]), float(state[ST_ROT]), iterations,
                           _restarts(found, started), _reason(found, iterations, max_iterations, started, restarts),
                           _clock() - t0, tuple(names), tip_err[:, 0].copy(), tip_err[:, 1].copy(), dmin)


def _fast_task(robot: TreeRobot, targets: Mapping[Any, Any]) -> tuple[tuple[str, ...], FloatArray, IntArray] | None:
    """(targeted tips in the robot's tip order, default weights (6k,), bodies (k,)) of a dict of
    pose targets, kept on the robot per key order (the weights and bodies are :func:`_task`'s own
    cached arrays); None when a key is not a tip (the validating path raises)."""
    keys = tuple(targets)
    hit = robot._cache.get(("ik.fast", keys))
    if hit is None:
        tips = robot.tips
        if not keys or any(not isinstance(k, str) or k not in tips for k in keys):
            return None
        names = [t for t in tips if t in targets]
        key = ("ik.task", tuple(names), (False,) * len(names))
        arrays = robot._cache.get(key)
        if arrays is None:
            bodies = np.array([robot.tip_bodies[tips.index(n)] for n in names], dtype=np.int64)
            arrays = robot._cache[key] = (np.ascontiguousarray(_weights(None, names, [False] * len(names))), bodies)
        hit = robot._cache[("ik.fast", keys)] = (tuple(names), arrays[0], arrays[1])
    return hit


def _solve_fast(robot: TreeRobot, targets: Mapping[Any, Any], pos_tol: Any, rot_tol: Any, timeout: Any,
                max_iterations: Any, restarts: Any, seed: Any, attempt_iterations: Any, t0: float,
                solve: Any) -> MultiIKResult | None:
    """:func:`solve_ik_multi` of float64 (4, 4) pose targets with the default weights, start and
    no collision check, its pose checks in the compiled call (:func:`MK.solve_start_multi`);
    None when these arguments are not of that form (the caller's validating path then raises or
    coerces). The same answers as that path: the same kernel on the same arrays. ``solve``:
    the module :mod:`dlsik.ik.solve` (imported by the caller: it imports this one)."""
    _clock, _params = solve._clock, solve._params
    task = _fast_task(robot, targets)
    if task is None:
        return None
    names, we, bodies = task
    k = len(names)
    T_des = np.empty((k, 4, 4))
    for t in range(k):
        T = targets[names[t]]
        if not (type(T) is np.ndarray and T.dtype == _F64 and T.shape == (4, 4)):
            return None
        T_des[t] = T
    setup = robot._cache.get("ik.tree") or tree_setup(robot)
    pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations = check_budgets(
        pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations)
    if timeout is not None and not (type(timeout) is float and 0.0 < timeout < math.inf):
        timeout = check_scalar(timeout, "timeout", low=0.0, low_open=True)
    params = _params(setup, pos_tol, rot_tol, max_iterations, attempt_iterations * k)  # type: ignore[arg-type]
    q_best = np.empty(setup.q_mid.shape[0])
    state = np.empty(N_STATE)
    tip_err = np.empty((k, 2))
    args = (robot.tree, bodies, we, setup.limits, setup.wrap, params, T_des, setup.q_mid, seed)
    if id(MK.solve_start_multi) not in _READY:
        _ready_once(MK.solve_start_multi, (*args, 0, 0, q_best, state, tip_err))
        t0 = _clock()  # the first call's one-off work (loading) is not the solve's
    attempts, first, found = restarts + 1, 0, -1
    start = MK.solve_start_multi
    while first < attempts:
        last = min(first + _BURST, attempts)
        found = start(*args, first, last, q_best, state, tip_err)
        if found == MK.REFUSED:  # only ever on the first burst
            return None
        first = last
        if found != -1 or state[ST_ITER] >= max_iterations:
            break
        if timeout is not None and _clock() - t0 > timeout:
            break
    iterations, started = int(state[ST_ITER]), int(state[ST_ATTEMPTS])
    errs = tip_err.T.copy()  # (2, k): its rows are the result's two arrays
    return multi_ik_result(q_best, found >= 0, float(state[ST_POS]), float(state[ST_ROT]), iterations,
                           solve._restarts(found, started),
                           solve._reason(found, iterations, max_iterations, started, restarts), _clock() - t0, names,
                           errs[0], errs[1], None)


def solve_ik_batch_multi(robot: Any, targets: Mapping[Any, Any], q0: Any, *, pos_tol: Any, rot_tol: Any,
                         max_iterations: Any, restarts: Any, seed: Any, weights: Any, attempt_iterations: Any,
                         timeout: Any, target_timeout: Any, xyzw: bool, collision: Any = None) -> MultiBatchIKResult:
    """``solve_ik_batch(robot, {tip: targets, ...})`` on a tree (as :func:`dlsik.solve_ik_batch`).

    ``collision``: as for :func:`solve_ik_multi`; an element whose answer is in collision runs
    on from the attempt after it (no clock), so it ends as the single solve of its target."""
    from dlsik.ik.solve import _clock, _params, _reason, _restarts

    t0 = _clock()
    setup = tree_setup(robot)
    names, T_des, we, bodies = _task(robot, targets, weights, True, xyzw, "targets")
    B, k = T_des.shape[0], len(names)
    Q0 = _q0(q0, setup, B)
    pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations = check_budgets(
        pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations)
    timeout = None if timeout is None else check_scalar(timeout, "timeout", low=0.0, low_open=True)
    if target_timeout is not None:
        target_timeout = check_scalar(target_timeout, "target_timeout", low=0.0, low_open=True)
    check = free_check(robot, collision)
    params = _params(setup, pos_tol, rot_tol, max_iterations, attempt_iterations * len(names))  # type: ignore[arg-type]
    Q = Q0.copy()
    states = np.empty((B, N_STATE))
    tip_err = np.full((B, k, 2), np.inf)
    found = np.full(B, -1, dtype=np.int64)
    spent = None
    args = (robot.tree, bodies, we, setup.limits, setup.wrap, params, T_des, Q0, seed)
    if B and timeout is None and target_timeout is None:
        _ready_once(MK.solve_batch_multi, (*args, restarts + 1, Q, states, tip_err, found))
        t0 = _clock()
        MK.solve_batch_multi(*args, restarts + 1, Q, states, tip_err, found)
    elif B:
        spent = _bursts(args, restarts + 1, max_iterations, Q, states, tip_err, found, timeout, target_timeout, t0)
    dmin = None
    if check is not None:
        from dlsik.ik._multi_collide import resolve_in_collision, resume_multi

        if B:
            _ready_once(resume_multi, (*args, restarts + 1, np.zeros(0, dtype=np.int64), Q, states, tip_err, found))
        dmin = resolve_in_collision(check, args, restarts + 1, Q, states, tip_err, found)
    iterations = states[:, ST_ITER].astype(np.int64)
    started = states[:, ST_ATTEMPTS].astype(np.int64)
    reasons = tuple(_reason(int(found[b]), int(iterations[b]), max_iterations, int(started[b]), restarts)
                    for b in range(B))
    used = np.array([_restarts(int(found[b]), int(started[b])) for b in range(B)], dtype=np.int64)
    return MultiBatchIKResult(Q, found >= 0, states[:, ST_POS].copy(), states[:, ST_ROT].copy(), iterations, used,
                              reasons, _clock() - t0, spent, dmin, tips=tuple(names),
                              tip_position_error=tip_err[:, :, 0].copy(), tip_rotation_error=tip_err[:, :, 1].copy())


def _bursts(args: tuple[Any, ...], attempts: int, max_iterations: int, Q: FloatArray, states: FloatArray,
            tip_err: FloatArray, found: np.ndarray, timeout: float | None, target_timeout: float | None,
            t0: float) -> FloatArray:
    """The batch in bursts of attempts under the time budgets (as ``dlsik.ik.solve._bursts``)."""
    from dlsik.ik.solve import _clock

    B = Q.shape[0]
    spent = np.zeros(B)
    active = np.arange(B, dtype=np.int64)
    cores = max(nb.get_num_threads(), 1)
    _ready_once(MK.solve_batch_burst_multi, (*args, 0, 0, active, Q, states, tip_err, found))
    first = 0
    while first < attempts and active.size:
        last = min(first + _BURST, attempts)
        t_burst = _clock()
        MK.solve_batch_burst_multi(*args, first, last, active, Q, states, tip_err, found)
        now = _clock()
        spent[active] += (now - t_burst) * min(1.0, cores / active.size)
        first = last
        keep = (found[active] == -1) & (states[active, ST_ITER] < max_iterations)
        if target_timeout is not None:
            keep &= spent[active] <= target_timeout
        active = active[keep]
        if timeout is not None and now - t0 > timeout:
            break
    return spent
