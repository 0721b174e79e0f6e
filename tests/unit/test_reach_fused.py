"""The fused block kernel (solve + measure in one compiled loop) against the route it replaces.

The reference is what a user would write with the public pieces: the block's targets and
first starts, one :func:`dlsik.solve_ik_batch` call, then the measures of the solutions; the
fused kernel must give the same bytes, on any number of threads.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest
from reach_arms import planar_2r

import dlsik
from dlsik.ik._setup import chain_of
from dlsik.reach._kernels import first_start
from dlsik.reach.block import _summaries, block_targets, solve_block, start_configurations
from dlsik.reach.compute import _rotations
from dlsik.reach.engines import run_local
from dlsik.reach.grid import Block, Grid, make_grid
from dlsik.reach.metrics import solution_measures
from dlsik.reach.settings import TASK_ROWS, ReachSettings, make_settings


def _setup(robot: dlsik.Robot, **kw: object) -> tuple[ReachSettings, Grid, np.ndarray]:
    base = {"resolution": 0.3, "orientations": 6, "task": "pose", "plane": None, "attempts": 3,
            "attempt_iterations": 30, "pos_tol": 1e-5, "rot_tol": 1e-4, "eps": 0.04, "seed": 3, "chunk": 3}
    s = make_settings(**{**base, **kw})
    chain = chain_of(robot)
    grid = make_grid(None, s.resolution, s.chunk, plane=s.plane, orientations=s.orientations, origin=chain.origin,
                     reach=chain.reach, memory_limit=2**30)
    return s, grid, _rotations(s)


def _reference(robot: dlsik.Robot, s: ReachSettings, grid: Grid, block: Block, R: np.ndarray) -> dict[str, np.ndarray]:
    """The block by the public route: solve_ik_batch on its targets, then solution_measures."""
    O = R.shape[0]
    T = block_targets(grid, block, R)
    ids = (grid.flat_indices(block)[:, None] * np.uint64(O) + np.arange(O, dtype=np.uint64)).ravel()
    res = dlsik.solve_ik_batch(robot, T, start_configurations(robot, ids, s.seed), **s.solver)
    ok = res.success
    sig, man, mar = (np.full(T.shape[0], np.nan) for _ in range(3))
    sig[ok], man[ok], mar[ok] = solution_measures(robot, res.q[ok], TASK_ROWS[s.task])
    V = T.shape[0] // O
    arrays = _summaries(ok.reshape(V, O), sig.reshape(V, O), man.reshape(V, O), mar.reshape(V, O), s.eps)
    return {k: a.reshape(block.shape + a.shape[1:]) for k, a in arrays.items()}


def _same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(v, b[k], equal_nan=v.dtype.kind == "f") for k, v in a.items())


def test_first_start_equals_the_numpy_hash() -> None:
    ur5 = dlsik.load_robot("ur5")
    chain = chain_of(ur5)
    ids = np.array([0, 1, 77, 2**40 + 5, 2**63 + 9], dtype=np.uint64)
    want = start_configurations(ur5, ids, seed=11)
    got = np.empty_like(want)
    for k, t in enumerate(ids):
        first_start(11, t, chain.limits[2], chain.limits[3], got[k])
    assert np.array_equal(got, want)


@pytest.mark.parametrize("robot_name, kw", [
    ("ur5", {}),
    ("planar2r", {"task": "position", "orientations": None, "plane": 0.0, "resolution": 0.2, "chunk": 5}),
])
def test_fused_block_equals_solve_ik_batch_then_measures(robot_name: str, kw: dict[str, object]) -> None:
    robot = planar_2r() if robot_name == "planar2r" else dlsik.load_robot(robot_name)
    s, grid, R = _setup(robot, **kw)
    reached, targets = 0, 0
    for block in list(grid.blocks())[:4]:
        want = _reference(robot, s, grid, block, R)
        got = solve_block(robot, s, grid, block, R)
        assert _same(got.arrays, want), block
        assert _same(solve_block(robot, s, grid, block, R, serial=True).arrays, want), block  # the serial kernel
        reached, targets = reached + int(want["solutions"].sum()), targets + want["reached"].size
    assert 0 < reached < targets  # some reached, some not: both branches ran


def test_fused_block_does_not_depend_on_the_thread_count() -> None:
    ur5 = dlsik.load_robot("ur5")
    s, grid, R = _setup(ur5, chunk=4)
    block = list(grid.blocks())[7]
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = solve_block(ur5, s, grid, block, R)
    finally:
        numba.set_num_threads(before)
    assert _same(solve_block(ur5, s, grid, block, R).arrays, one.arrays)
    assert np.any(one.arrays["reached"])


def test_the_embedded_engine_gives_the_same_bytes_on_its_threads_and_block_by_block() -> None:
    ur5 = dlsik.load_robot("ur5")
    s, grid, R = _setup(ur5, chunk=2)
    blocks = list(grid.blocks())[:9]
    assert len(blocks) >= 4  # two per thread: the threaded path runs
    runs: dict[int, list] = {}
    for threads in (1, 2):  # block by block on all cores; one serial block per thread
        got: list = []
        run_local(ur5, s, grid, R, blocks, got.append, threads=threads)
        runs[threads] = got
    assert [r.block.index for r in runs[2]] == [b.index for b in blocks]  # handed on in order
    assert all(_same(a.arrays, b.arrays) for a, b in zip(runs[1], runs[2], strict=True))
    assert any(np.any(r.arrays["reached"]) for r in runs[2])
