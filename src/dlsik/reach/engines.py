"""Engines: where the blocks of a map run.

- :func:`run_local` (the default): in this process, nothing to set up. With at least two
  blocks per core, one block per core at a time in threads, each a serial compiled call that
  does not hold the GIL, so that a block's Python steps (its setup, summaries and storage)
  overlap the other cores' solves; with fewer blocks, one block after another, each one
  compiled call on all local cores (the batch solver's element and the measures, see
  :func:`dlsik.reach.block.solve_block`).
- :func:`run_dask`: one task per block on a Dask distributed cluster (``client``); the robot
  travels pickled with each task; a task writes its block to the Zarr map when there is one
  (the map's directory must then be visible to the workers), else returns it. A task lost
  with a worker is rerun by Dask on another; its block is rewritten with the same bytes.

Both call :func:`dlsik.reach.block.solve_block` and give the same bytes.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

import numpy as np

from dlsik.model import Robot
from dlsik.reach.block import BlockResult, solve_block
from dlsik.reach.grid import Block, Grid
from dlsik.reach.settings import ReachSettings
from dlsik.reach.store import open_for_block, write_block

__all__ = ["dask_task", "run_dask", "run_local"]

OnBlock = Callable[[BlockResult], None]


def run_local(robot: Robot, settings: ReachSettings, grid: Grid, rotations: np.ndarray,
              blocks: Sequence[Block], on_block: OnBlock, *, threads: int | None = None) -> None:
    """Solve ``blocks`` here; ``on_block`` stores each answer, in the order of ``blocks``.

    ``threads``: cores to use (default: numba's thread count). With at least two blocks per
    thread, each thread solves whole blocks serially (at most two blocks per thread are in
    flight, so memory stays bounded); otherwise each block runs on all threads in turn. The
    answers are the same bytes either way.
    """
    import numba

    threads = numba.get_num_threads() if threads is None else threads
    if threads < 2 or len(blocks) < 2 * threads:
        for block in blocks:
            on_block(solve_block(robot, settings, grid, block, rotations))
        return
    window: deque[Future[BlockResult]] = deque()
    with ThreadPoolExecutor(max_workers=threads, thread_name_prefix="dlsik-reach") as pool:
        try:
            for block in blocks:
                window.append(pool.submit(solve_block, robot, settings, grid, block, rotations, serial=True))
                if len(window) >= 2 * threads:
                    on_block(window.popleft().result())
            while window:
                on_block(window.popleft().result())
        finally:
            for future in window:  # stopped early (an error, KeyboardInterrupt): drop what has not started
                future.cancel()


def _limit_threads() -> None:
    """Inside a Dask worker: give each of its task threads an equal share of the host's cores."""
    try:
        from distributed import get_worker

        nthreads = get_worker().state.nthreads
    except (ImportError, ValueError, AttributeError):
        return
    import numba

    share = max(1, (os.cpu_count() or 1) // max(1, nthreads))
    numba.set_num_threads(min(numba.config.NUMBA_NUM_THREADS, share))


def dask_task(robot: Robot, settings: ReachSettings, grid: Grid, rotations: np.ndarray, block: Block,
              path: str | None) -> BlockResult:
    """One block on a worker; with ``path`` the block is written there and returned without arrays."""
    _limit_threads()
    result = solve_block(robot, settings, grid, block, rotations)
    if path is None:
        return result
    write_block(open_for_block(path), result)
    return BlockResult(result.block, {}, result.targets, result.solve_seconds, result.seconds)


def run_dask(client: Any, robot: Robot, settings: ReachSettings, grid: Grid, rotations: np.ndarray,
             blocks: Sequence[Block], on_block: OnBlock, path: str | None) -> None:
    """Solve ``blocks`` as tasks on ``client``'s cluster; ``on_block`` sees each as it completes."""
    from distributed import as_completed

    futures = [client.submit(dask_task, robot, settings, grid, rotations, b, path, pure=False,
                             key=f"dlsik-reach-{'-'.join(map(str, b.index))}-{os.getpid()}-{id(blocks)}")
               for b in blocks]
    try:
        for future in as_completed(futures):
            on_block(future.result())
    finally:
        for future in futures:
            future.release()
