"""Maps of one tip of a kinematic tree: the other tips free, or held at a pose (docs/trees.md).

``dlsik.reach.compute(tree, map_tip=..., hold=...)`` maps the tip ``map_tip`` (default the
first of ``tree.tips``) as a chain's map maps its tip: per voxel centre p and orientation R_o
of the set, the target T = [R_o p; 0 1] of the mapped tip. The other tips are either

- free (the default): not in the task, their joints move only as the mapped tip needs; or
- held (``hold``): each held tip h gets its pose H_h as a second target, in every solve, so a
  target counts as reached only when the mapped tip is at T **and** every held tip at H_h
  (within the map's pos_tol, rot_tol). H_h is a given pose, or the held tip's pose at the
  start configuration ``hold_q`` (default: the tree's ``"home"`` configuration, else the
  middle of the joint ranges).

Each target is solved by the multi-target solver of :func:`dlsik.solve_ik_batch` (the dict
form, :mod:`dlsik.ik._multi_kernels`) from the first start of its global index (as for a
chain: :func:`dlsik.reach.block.start_configurations`), except that the joints that serve
only held tips start at ``hold_q``, where those tips are at their poses. Each element is
solved alone, so a map is bit-identical on every engine and chunk, as a chain's.

With a collision check (``compute(..., collision=...)``), a target counts only with a solution
clear of collision: a converged solution in collision runs on from the attempt after it, as
``solve_ik_batch(tree, ..., collision=...)`` does (:func:`_free_solutions`).

The measures (:mod:`dlsik.reach.metrics`) are those of the mapped tip's Jacobian, on the
columns of the joints on its path (the task's rows): sigma_min, the product of the singular
values, and the joint-limit margin over the joints of the targeted tips' paths.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.errors import InputError, UnknownNameError
from dlsik.ik import _multi_kernels as MK
from dlsik.ik._kernels import N_STATE
from dlsik.ik._multi import _q0, _task, tree_setup
from dlsik.ik._setup import DEFAULT_WEIGHTS, check_budgets
from dlsik.model._tree_kernels import tree_view
from dlsik.model.tree import TreeRobot
from dlsik.reach.block import BlockResult, _summaries, block_targets, start_configurations
from dlsik.reach.grid import Block, Grid
from dlsik.reach.settings import TASK_ROWS, ReachSettings
from dlsik.validation import check_array, check_pose

__all__ = ["TreeTask", "tree_task", "solve_tree_block"]


@nb.njit(cache=True, nogil=True)
def _solve_batch_serial(P: FloatArray, bodies: np.ndarray, we: FloatArray, limits: FloatArray, wrap: np.ndarray,
                        params: FloatArray, T_des: FloatArray, Q0: FloatArray, seed: int, attempts: int,
                        Q_best: FloatArray, states: FloatArray, tip_err: FloatArray, found: np.ndarray) -> None:
    """:func:`dlsik.ik._multi_kernels.solve_batch_multi` on the calling thread, without the GIL: for
    the embedded engine's threads (one block per core). Each element is the same code's
    (``_attempts``), so the same bytes. (A function of its own, not ``njit`` of the parallel
    kernel's ``py_func``: numba's cache keys a compiled function by its source, not by its
    flags, so the two would share one cache entry.)"""
    tree = tree_view(P)
    task = MK.MultiTask(bodies, we, limits, wrap, params)
    for b in range(T_des.shape[0]):
        # (np.int64(0): a literal 0 would compile a variant of _attempts of its own)
        found[b] = MK._attempts(tree, task, T_des[b], Q0[b], seed, np.int64(0), attempts, Q_best[b], states[b],
                                tip_err[b])


@dataclass(frozen=True)
class TreeTask:
    """What a map of a tree solves: ``robot``, the mapped tip ``map_tip``, the held tips
    ``held`` ((name, pose (4, 4)), ... in the robot's tip order) and ``hold_q`` (n,), the
    configuration the held tips' free joints start from.

    It stands for the robot in the map's engines (``name``, ``dof``, ``lower``, ``upper``,
    ``joint_names`` are the robot's) and travels pickled with each Dask task.
    """

    robot: TreeRobot
    map_tip: str
    held: tuple[tuple[str, FloatArray], ...]
    hold_q: FloatArray

    @property
    def name(self) -> str:
        return self.robot.name

    @property
    def dof(self) -> int:
        return self.robot.dof

    @property
    def lower(self) -> FloatArray:
        return self.robot.lower

    @property
    def upper(self) -> FloatArray:
        return self.robot.upper

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.robot.joint_names

    def path(self, tip: str) -> list[int]:
        """The indices of the joints on the path from the base to ``tip``, base first."""
        tree, n = self.robot.tree, self.robot.dof
        j = int(tree[n + self.robot.body_index(tip), 3, 1])
        out = []
        while j >= 0:
            out.append(j)
            j = self.robot.parents[j]
        return out[::-1]

    def ball(self) -> tuple[FloatArray, float]:
        """(origin (3,), reach [m]): a ball about the first joint of the mapped tip's path that
        holds every pose of that tip (as :func:`dlsik.ik._setup.chain_of` for a chain)."""
        P, n = self.robot.tree, self.robot.dof
        path = self.path(self.map_tip)
        if not path:
            return np.array(P[n + self.robot.body_index(self.map_tip), :3, 3]), 0.0
        lo, hi = self.robot.lower[path], self.robot.upper[path]
        prismatic = self.robot._jtype[path] == 1
        if np.any(prismatic & ~(np.isfinite(lo) & np.isfinite(hi))):
            return np.array(P[path[0], :3, 3]), math.inf
        stroke = np.where(prismatic, np.maximum(np.abs(lo), np.abs(hi)), 0.0)
        lengths = [float(np.linalg.norm(P[j, :3, 3])) for j in path[1:]]
        tip = float(np.linalg.norm(P[n + self.robot.body_index(self.map_tip), :3, 3]))
        return np.array(P[path[0], :3, 3]), float(sum(lengths) + tip + stroke.sum())

    def as_dict(self) -> dict[str, Any]:
        """JSON-able: the mapped tip, the tips, the held poses (row-major (4, 4) lists), hold_q."""
        return {"map_tip": self.map_tip, "tips": list(self.robot.tips),
                "held": {name: np.asarray(T).tolist() for name, T in self.held},
                "free": [t for t in self.robot.tips if t != self.map_tip and t not in dict(self.held)],
                "hold_q": self.hold_q.tolist()}


def _tip_name(value: Any, robot: TreeRobot, what: str) -> str:
    if not isinstance(value, str) or value not in robot.tips:
        raise UnknownNameError(f"{what}: {value!r} is not a tip of {robot.name}; tips: {', '.join(robot.tips)}")
    return value


def tree_task(robot: TreeRobot, map_tip: str | None, hold: Any, hold_q: ArrayLike | None) -> TreeTask:
    """The validated :class:`TreeTask` of ``compute``'s ``map_tip``, ``hold`` and ``hold_q``.

    ``hold``: None (every other tip free), a tip name, a sequence of tip names (each held at
    its pose at ``hold_q``), or a mapping tip -> pose (4, 4) or None (at ``hold_q``).
    """
    tip = robot.tips[0] if map_tip is None else _tip_name(map_tip, robot, "map_tip")
    if hold_q is None:
        q = robot.configurations.get("home", robot.mid_configuration())
    else:
        q = check_array(hold_q, "hold_q", [(robot.dof,)])
        if not robot.within_limits(q):
            raise InputError(f"hold_q: expected a configuration within the joint limits of {robot.name}, "
                             f"got {np.asarray(q).tolist()}")
    q = np.array(q, dtype=np.float64)
    q.setflags(write=False)
    if hold is None:
        items: list[tuple[Any, Any]] = []
    elif isinstance(hold, str):
        items = [(hold, None)]
    elif isinstance(hold, Mapping):
        items = list(hold.items())
    elif isinstance(hold, Sequence):
        items = [(h, None) for h in hold]
    else:
        raise InputError(f"hold: expected a tip name, a sequence of tip names or a mapping tip -> pose, "
                         f"got {type(hold).__name__}; tips: {', '.join(robot.tips)}")
    held: dict[str, FloatArray] = {}
    for name, pose in items:
        name = _tip_name(name, robot, "hold")
        if name == tip:
            raise InputError(f"hold: {name!r} is the mapped tip (map_tip); hold the others: "
                             f"{', '.join(t for t in robot.tips if t != tip) or 'none'}")
        if name in held:
            raise InputError(f"hold: {name!r} is given more than once")
        T = robot.fk(q, frame=name) if pose is None else np.array(check_pose(pose, f"hold[{name!r}]"))
        T.setflags(write=False)
        held[name] = T
    ordered = tuple((t, held[t]) for t in robot.tips if t in held)
    return TreeTask(robot, tip, ordered, q)


def _starts(task: TreeTask, ids: np.ndarray, seed: int) -> FloatArray:
    """First starts (B, n): the chain's hashed ones, with the held tips' own joints at hold_q."""
    Q0 = start_configurations(task.robot, ids, seed)
    if task.held:
        mapped = set(task.path(task.map_tip))
        own = sorted({j for name, _ in task.held for j in task.path(name)} - mapped)
        Q0[:, own] = task.hold_q[own]
    return Q0


def _measures(task: TreeTask, Q: FloatArray, ok: np.ndarray, rows: tuple[int, ...]) -> tuple[FloatArray, ...]:
    """(sigma_min, product of the singular values, margin), NaN where not ``ok``."""
    B = Q.shape[0]
    sig, man, mar = np.full(B, np.nan), np.full(B, np.nan), np.full(B, np.nan)
    hit = np.flatnonzero(ok)
    if hit.size == 0:
        return sig, man, mar
    path = task.path(task.map_tip)
    r = task.robot
    J = np.empty((hit.size, len(rows), len(path)))
    for i, b in enumerate(hit):
        J[i] = r.jacobian(np.ascontiguousarray(Q[b]), frame=task.map_tip)[np.ix_(rows, path)]
    s = np.linalg.svd(J, compute_uv=False)
    sig[hit] = s[:, -1]
    man[hit] = np.prod(s, axis=1)
    joints = sorted(set(path).union(*(task.path(name) for name, _ in task.held)))
    lo, hi = r.lower[joints], r.upper[joints]
    bounded = np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
    q = Q[hit][:, joints]
    span = np.where(bounded, hi - lo, 1.0)
    d = np.minimum(q - lo, hi - q) / span
    d = np.where(bounded[None, :], d, 0.5)
    mar[hit] = np.clip(np.minimum(d.min(axis=1, initial=0.5), 0.5), 0.0, 0.5)
    return sig, man, mar


def _free_solutions(robot: TreeRobot, description: str, args: tuple[Any, ...], attempts: int, Q: FloatArray,
                    states: FloatArray, tip_err: FloatArray, found: np.ndarray, serial: bool) -> None:
    """Every converged solution in collision runs on from the attempt after it, as
    ``solve_ik_batch(tree, ..., collision=...)`` does, until each target has a free solution or
    none (:mod:`dlsik.ik._multi_collide`; the check is the chain maps' own, :mod:`dlsik.reach._collide`)."""
    from dlsik.ik._multi_collide import resolve_in_collision
    from dlsik.reach._collide import _DISTANCES, free_check_of

    check = free_check_of(robot, description)
    resolve_in_collision(check, args, attempts, Q, states, tip_err, found, serial=serial, lock=_DISTANCES,
                         report=False)


def solve_tree_block(task: TreeTask, settings: ReachSettings, grid: Grid, block: Block, rotations: FloatArray, *,
                     serial: bool = False) -> BlockResult:
    """Solve every (voxel, orientation) target of ``block`` for the mapped tip (and the held
    tips' poses) and summarise each voxel, as :func:`dlsik.reach.block.solve_block` does for a chain.

    ``serial``: on the calling thread only, without the GIL (the embedded engine's threads).
    """
    t0 = time.perf_counter()
    O = rotations.shape[0]
    T = block_targets(grid, block, rotations)
    B = T.shape[0]
    ids = (grid.flat_indices(block)[:, None] * np.uint64(O) + np.arange(O, dtype=np.uint64)[None, :]).ravel()
    robot = task.robot
    targets: dict[str, Any] = {task.map_tip: T}
    for name, H in task.held:
        targets[name] = np.broadcast_to(H, (B, 4, 4))
    weights = {task.map_tip: np.array(settings.weights), **{name: np.array(DEFAULT_WEIGHTS) for name, _ in task.held}}
    solver = settings.solver
    names, T_des, we, bodies = _task(robot, targets, weights, True, False, "targets")
    setup = tree_setup(robot)
    Q0 = _q0(_starts(task, ids, settings.seed), setup, B)
    pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations = check_budgets(
        solver["pos_tol"], solver["rot_tol"], solver["max_iterations"], solver["restarts"], solver["seed"],
        solver["attempt_iterations"])
    from dlsik.ik.solve import _params

    params = _params(setup, pos_tol, rot_tol, max_iterations, attempt_iterations * len(names))  # type: ignore[arg-type]
    Q = Q0.copy()
    states = np.empty((B, N_STATE))
    tip_err = np.full((B, len(names), 2), np.inf)
    found = np.full(B, -1, dtype=np.int64)
    t1 = time.perf_counter()
    if B:
        kernel = _solve_batch_serial if serial else MK.solve_batch_multi
        kernel(robot.tree, bodies, we, setup.limits, setup.wrap, params, T_des, Q0, seed, restarts + 1, Q, states,
               tip_err, found)
        if settings.collision is not None:  # only solutions clear of collision count
            _free_solutions(robot, settings.collision, (robot.tree, bodies, we, setup.limits, setup.wrap, params,
                            T_des, Q0, seed), restarts + 1, Q, states, tip_err, found, serial)
    ok = found >= 0
    sig, man, mar = _measures(task, Q, ok, TASK_ROWS[settings.task])
    t2 = time.perf_counter()
    V = B // O if O else 0
    arrays = _summaries(ok.reshape(V, O), sig.reshape(V, O), man.reshape(V, O), mar.reshape(V, O), settings.eps)
    shaped = {k: a.reshape(block.shape + a.shape[1:]) for k, a in arrays.items()}
    return BlockResult(block, shaped, B, t2 - t1, time.perf_counter() - t0)
