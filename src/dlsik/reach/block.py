"""One block of a map: its targets, their IK solutions and the per-voxel summaries.

This is the whole computation of a map; the engines only decide where each block runs and
the stores where its answer goes. A block's answer is a pure function of (robot, settings,
grid, block index): the first IK start of target t is hashed from t's global index and the
seed, the restarts are the solver's own seeded sequence, and every element is solved alone
(the code of :func:`dlsik.solve_ik_batch`'s elements), so no answer depends on the block
size, on the other targets, on the order of the blocks or on the thread that ran it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np

from dlsik._typing import FloatArray
from dlsik.ik._compiled import batch_arguments
from dlsik.model import Robot
from dlsik.reach._kernels import solve_and_measure, solve_and_measure_serial
from dlsik.reach.grid import Block, Grid
from dlsik.reach.metrics import QUANTILES, measure_arguments, quantiles_by_row
from dlsik.reach.settings import TASK_ROWS, ReachSettings

__all__ = ["ARRAYS", "BlockResult", "block_targets", "solve_block", "start_configurations"]

_MEDIAN = QUANTILES.index(0.5)
_GRAB = 16  # targets a core takes at a time from a block's shuffled list (~0.3 ms of work)
# name -> (dtype, trailing axis: None, "orientation" or "quantile") of the per-voxel arrays
ARRAYS: dict[str, tuple[str, str | None]] = {
    "reachability": ("float64", None),
    "solutions": ("int32", None),
    "in_band": ("int32", None),
    "sigma_min": ("float64", None),
    "manipulability": ("float64", None),
    "margin": ("float64", None),
    "sigma_min_quantiles": ("float64", "quantile"),
    "manipulability_quantiles": ("float64", "quantile"),
    "margin_quantiles": ("float64", "quantile"),
    "reached": ("bool", "orientation"),
}


@dataclass(frozen=True)
class BlockResult:
    """The arrays of one block, each of shape ``block.shape`` (+ trailing axis), and its cost.

    ``arrays``: name -> array as listed in :data:`ARRAYS`; ``targets``: how many IK targets
    were solved; ``solve_seconds``: time in the compiled solve and measures; ``seconds``: the
    whole block (with the summaries).
    """

    block: Block
    arrays: dict[str, np.ndarray]
    targets: int
    solve_seconds: float
    seconds: float


def block_targets(grid: Grid, block: Block, rotations: FloatArray) -> FloatArray:
    """Target poses (V * O, 4, 4): voxel-major, orientation-minor, in the order of grid.centres."""
    P = grid.centres(block)
    V, O = P.shape[0], rotations.shape[0]
    T = np.zeros((V, O, 4, 4))
    T[:, :, :3, :3] = rotations[None]
    T[:, :, :3, 3] = P[:, None, :]
    T[:, :, 3, 3] = 1.0
    return T.reshape(V * O, 4, 4)


def _splitmix64(x: np.ndarray) -> np.ndarray:
    """SplitMix64 finaliser on uint64 arrays (wraps modulo 2^64): a stateless integer hash."""
    x = x + np.uint64(0x9E3779B97F4A7C15)
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


def start_configurations(robot: Robot, target_ids: np.ndarray, seed: int) -> FloatArray:
    """First IK start (B, n) of each target: uniform in the sampling box, hashed from (seed, id, joint)."""
    n = robot.dof
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    keys = target_ids.astype(np.uint64)[:, None] * np.uint64(n) + np.arange(n, dtype=np.uint64)[None, :]
    h = _splitmix64(keys ^ _splitmix64(np.full(1, seed, dtype=np.uint64)))
    u = (h >> np.uint64(11)).astype(np.float64) * (1.0 / 2.0**53)  # [0, 1)
    return lo + u * (hi - lo)


def solve_block(robot: Robot, settings: ReachSettings, grid: Grid, block: Block, rotations: FloatArray, *,
                serial: bool = False) -> BlockResult:
    """Solve every (voxel, orientation) target of ``block`` and summarise each voxel.

    One compiled call (:func:`dlsik.reach._kernels.solve_and_measure`) builds each target and
    its first start, solves it with the batch solver's own element and measures the solution,
    on all cores. The answers equal :func:`dlsik.solve_ik_batch` on :func:`block_targets`
    from :func:`start_configurations` followed by
    :func:`dlsik.reach.metrics.solution_measures` (tested bit for bit), without the
    per-target arrays and Python bookkeeping of that route.

    Balance between the cores: the targets are handed out dynamically, ``_GRAB`` at a time
    in block order, since neighbouring voxels cost alike (all out of reach, or all hard) and
    any core may be slowed by other work on the machine; a core idles at most one grab at the
    end of a block. (A shuffled order balanced a static split before; writing the answers at
    scattered places cost 3 to 4 % more CPU than the solves' own order.) No answer depends on
    it: each element is solved alone, from its own start.

    A :class:`dlsik.reach.tree.TreeTask` in place of ``robot`` (a map of one tip of a tree)
    is solved by :func:`dlsik.reach.tree.solve_tree_block`.
    With ``settings.collision``, a target counts only with a solution clear of collision, the
    restarts going on past each solution in collision (:mod:`dlsik.reach._collide`).

    ``serial``: the same computation on the calling thread only, without holding the GIL
    (:func:`dlsik.reach._kernels.solve_and_measure_serial`), for an engine that runs one block
    per core in threads; the same bytes.
    """
    if not isinstance(robot, Robot):  # a map of one tip of a tree (dlsik.reach.tree.TreeTask)
        from dlsik.reach.tree import solve_tree_block

        return solve_tree_block(robot, settings, grid, block, rotations, serial=serial)
    t0 = time.perf_counter()
    O = rotations.shape[0]
    P = grid.centres(block)
    V = P.shape[0]
    args = batch_arguments(robot, **settings.solver)
    reached = np.empty(V * O, dtype=bool)
    sig, man, mar = (np.empty(V * O) for _ in range(3))
    t1 = time.perf_counter()
    inputs = (*args.head(), P, grid.flat_indices(block), rotations, *measure_arguments(robot, TASK_ROWS[settings.task]),
              reached, sig, man, mar)
    if settings.collision is not None:
        _solve_free_block(robot, settings, inputs, serial)
    elif serial:
        solve_and_measure_serial(*inputs)
    else:
        with nb.parallel_chunksize(_GRAB):
            solve_and_measure(*inputs)
    t2 = time.perf_counter()
    arrays = _summaries(reached.reshape(V, O), sig.reshape(V, O), man.reshape(V, O), mar.reshape(V, O), settings.eps)
    shaped = {k: a.reshape(block.shape + a.shape[1:]) for k, a in arrays.items()}
    return BlockResult(block, shaped, V * O, t2 - t1, time.perf_counter() - t0)


def _solve_free_block(robot: Robot, settings: ReachSettings, inputs: tuple[Any, ...], serial: bool) -> None:
    """:func:`solve_block`'s compiled work when only collision-free solutions count
    (:mod:`dlsik.reach._collide`): the same outputs ``reached``, ``sig``, ``man``, ``mar``."""
    from dlsik.reach import _collide

    head, (P, ids, R), measure, (reached, sig, man, mar) = inputs[:8], inputs[8:11], inputs[11:16], inputs[16:]
    check = _collide.free_check_of(robot, settings.collision)
    Q, found = _collide.solve_free(robot, check, head, P, ids, R, serial)
    reached[:] = found >= 0
    sig[:], man[:], mar[:] = np.nan, np.nan, np.nan
    ok = np.flatnonzero(reached)
    F, jtype = head[0], head[1]
    (_collide.measure_list_serial if serial else _collide.measure_list)(F, jtype, Q, ok, *measure, sig, man, mar)


def _summaries(ok: np.ndarray, sig: FloatArray, man: FloatArray, mar: FloatArray, eps: float) -> dict[str, np.ndarray]:
    O = ok.shape[1]
    qs = {name: quantiles_by_row(v) for name, v in (("sigma_min", sig), ("manipulability", man), ("margin", mar))}
    out: dict[str, np.ndarray] = {
        "reachability": ok.sum(axis=1) / O,
        "solutions": ok.sum(axis=1).astype(np.int32),
        "in_band": np.sum(ok & (np.nan_to_num(sig, nan=np.inf) < eps), axis=1).astype(np.int32),
        "reached": ok.copy(),
    }
    for name, q in qs.items():
        out[name] = q[:, _MEDIAN].copy()
        out[f"{name}_quantiles"] = q
    return out
