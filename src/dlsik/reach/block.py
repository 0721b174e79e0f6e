"""One block of a map: its targets, their IK solutions and the per-voxel summaries.

This is the whole computation of a map; the engines only decide where each block runs and
the stores where its answer goes. A block's answer is a pure function of (robot, settings,
grid, block index): the first IK start of target t is hashed from t's global index and the
seed, the restarts are the solver's own seeded sequence, and :func:`dlsik.solve_ik_batch`
gives every element the answer it would give alone, so no answer depends on the block
size, on the other targets or on the order of the blocks.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from dlsik._typing import FloatArray
from dlsik.ik import solve_ik_batch
from dlsik.model import Robot
from dlsik.reach.grid import Block, Grid
from dlsik.reach.metrics import QUANTILES, quantiles_by_row, solution_measures
from dlsik.reach.settings import TASK_ROWS, ReachSettings

__all__ = ["ARRAYS", "BlockResult", "block_targets", "solve_block", "start_configurations"]

_MEDIAN = QUANTILES.index(0.5)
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
    were solved; ``solve_seconds``: time in :func:`dlsik.solve_ik_batch`; ``seconds``: the
    whole block (targets, solve, measures).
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


def solve_block(robot: Robot, settings: ReachSettings, grid: Grid, block: Block, rotations: FloatArray) -> BlockResult:
    """Solve every (voxel, orientation) target of ``block`` and summarise each voxel.

    The targets go to :func:`dlsik.solve_ik_batch` in a fixed shuffled order, built in that
    order: the batch solver splits its range into equal contiguous parts between the cores, and
    a block's neighbouring voxels cost alike (all out of reach, or all hard), so in block order
    one core would idle while another works. The order changes no answer: each element is
    solved alone, from its own start.
    """
    t0 = time.perf_counter()
    O = rotations.shape[0]
    P = grid.centres(block)
    V = P.shape[0]
    order = _mixing_order(V * O)
    v, o = np.divmod(order, O)
    T = np.zeros((V * O, 4, 4))
    T[:, :3, :3] = rotations[o]
    T[:, :3, 3] = P[v]
    T[:, 3, 3] = 1.0
    ids = grid.flat_indices(block)[v] * np.uint64(O) + o.astype(np.uint64)
    q0 = start_configurations(robot, ids, settings.seed)
    t1 = time.perf_counter()
    res = solve_ik_batch(robot, T, q0, **settings.solver)
    t2 = time.perf_counter()
    ok = np.empty(V * O, dtype=bool)
    ok[order] = res.success
    sig, man, mar = (np.full(V * O, np.nan) for _ in range(3))
    solved = np.nonzero(res.success)[0]
    at = order[solved]
    sig[at], man[at], mar[at] = solution_measures(robot, res.q[solved], TASK_ROWS[settings.task])
    arrays = _summaries(ok.reshape(V, O), sig.reshape(V, O), man.reshape(V, O), mar.reshape(V, O), settings.eps)
    shaped = {k: a.reshape(block.shape + a.shape[1:]) for k, a in arrays.items()}
    return BlockResult(block, shaped, V * O, t2 - t1, time.perf_counter() - t0)


def _mixing_order(count: int) -> np.ndarray:
    """A fixed permutation of range(count) (not a seed of any answer: it only balances the cores)."""
    return np.random.default_rng(count).permutation(count)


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
