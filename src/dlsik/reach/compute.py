"""``dlsik.reach.compute``: a reachability and singularity map of an arm's workspace."""

from __future__ import annotations

import hashlib
import platform
import time
from pathlib import Path
from typing import Any

import numba
import numpy as np

from dlsik._typing import ArrayLike
from dlsik.errors import InputError
from dlsik.ik._setup import chain_of
from dlsik.model import Robot
from dlsik.reach.block import BlockResult
from dlsik.reach.engines import run_dask, run_local
from dlsik.reach.grid import Grid, make_grid
from dlsik.reach.layout import json_safe
from dlsik.reach.orientations import planar_set, so3_set
from dlsik.reach.result import ReachMap, RunStats
from dlsik.reach.settings import DEFAULT_MEMORY_LIMIT, ReachSettings, make_settings
from dlsik.reach.store import MemorySink, ZarrSink
from dlsik.validation import check_int, position_only_by_default

__all__ = ["FORMAT", "compute", "robot_fingerprint"]

FORMAT = 2  # layout version of the stored map (2: per-block checksums)


def robot_fingerprint(robot: Robot) -> str:
    """SHA-256 of the robot's kinematic chain (a tree's packed tree) and limits (what decides its IK answers)."""
    from dlsik.model.tree import TreeRobot

    parts = (robot.tree, robot.lower, robot.upper) if isinstance(robot, TreeRobot) else (
        *robot.chain, robot.lower, robot.upper)
    h = hashlib.sha256()
    for a in parts:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _versions() -> dict[str, str]:
    import numba

    import dlsik

    return {"dlsik": dlsik.__version__, "numpy": np.__version__, "numba": numba.__version__,
            "python": platform.python_version()}


def _attrs(robot: Robot, settings: ReachSettings, grid: Grid, origin: np.ndarray, reach: float) -> dict[str, Any]:
    import dlsik

    bounds = grid.bounds
    key = {"format": FORMAT, "dlsik": dlsik.__version__, "robot": robot_fingerprint(robot),
           "settings": settings.as_dict(), "grid": {"shape": list(grid.shape), "bounds": bounds.tolist()}}
    return json_safe({
        "key": key,
        "robot": {"name": robot.name, "dof": robot.dof, "joint_names": list(robot.joint_names),
                  "lower": robot.lower.tolist(), "upper": robot.upper.tolist(), "source": robot.source},
        "grid": {"shape": list(grid.shape), "bounds": bounds.tolist(), "resolution": settings.resolution,
                 "chunk": list(grid.block_shape), "centres": "(lo + hi)/2 + (i - (n - 1)/2) * resolution",
                 "origin": origin.tolist(), "reach": reach},
        "orientation_set": {"count": settings.orientations,
                            "kind": "super-fibonacci on SO(3)" if settings.task == "pose" else
                            ("rotations about z, 2 pi k / N" if settings.task == "planar" else "identity")},
        "solver": {"function": "dlsik.solve_ik_batch", **settings.solver,
                   "first_start": "splitmix64(seed, target index)"},
        "versions": _versions(),
        "collision": _collision_attrs(settings),
        "complete": False,
    })


def _collision_attrs(settings: ReachSettings) -> dict[str, Any]:
    """What the map's collision check was: ``{"enabled": False}``, or enabled with its
    min_distance [m], self_collision and scene (the obstacle file schema, as placed)."""
    import json

    if settings.collision is None:
        return {"enabled": False}
    return {"enabled": True, **json.loads(settings.collision),
            "rule": "a target counts only with a solution whose checked pairs are >= min_distance apart"}


def _rotations(settings: ReachSettings) -> np.ndarray:
    if settings.task == "pose":
        return so3_set(settings.orientations)
    if settings.task == "planar":
        return planar_set(settings.orientations)
    return np.eye(3)[None].copy()


def _default_task(robot: Robot, task: str | None, orientations: Any) -> str:
    """``task``, or the default: ``"pose"``, ``"position"`` for an arm of fewer than 6 joints
    (with a notice) unless more than one orientation is asked for."""
    if task is not None:
        return task
    if orientations is not None and not (isinstance(orientations, int) and orientations == 1):
        return "pose"
    reduced = position_only_by_default(robot.dof, f"robot {robot.name!r}", "dlsik.reach.compute",
                                       "pass task='pose' (CLI: --task pose) to map the orientations too",
                                       stacklevel=3)
    return "position" if reduced else "pose"


def compute(
    robot: Robot,
    *,
    resolution: float = 0.05,
    bounds: ArrayLike | None = None,
    orientations: int | None = None,
    task: str | None = None,
    plane: float | None = None,
    attempts: int = 8,
    attempt_iterations: int = 30,
    pos_tol: float = 1e-5,
    rot_tol: float = 1e-4,
    eps: float = 0.04,
    seed: int = 0,
    chunk: int = 16,
    out: str | Path | None = None,
    client: Any = None,
    progress: bool = False,
    memory_limit: int = DEFAULT_MEMORY_LIMIT,
    max_blocks: int | None = None,
    map_tip: str | None = None,
    hold: Any = None,
    hold_q: ArrayLike | None = None,
    collision: Any = None,
) -> ReachMap:
    """Reachability and singularity map of ``robot`` over a voxel grid.

    Per voxel centre p and orientation R_o of a fixed set, the target T = [R_o p; 0 1] is
    solved by :func:`dlsik.solve_ik_batch` (iteration budgets, no clock); per voxel the map
    holds the fraction of orientations reached and the distribution of sigma_min,
    manipulability and joint-limit margin over the solutions (:mod:`dlsik.reach.metrics`).

    Args:
        robot: the arm.
        resolution: voxel edge [m].
        bounds: (3, 2) [[x0, x1], [y0, y1], [z0, z1]] [m] in the base frame; None: the cube
            around the ball that bounds the arm's reach (sum of its link lengths).
        orientations: size O of the orientation set; None: 32 (1 for ``task="position"``).
        task: ``"pose"`` (full pose, O orientations uniform on SO(3)); ``"position"`` (the
            tip position only); ``"planar"`` (x, y and the rotation about z, O rotations
            about z: for planar arms of 3 joints or more). None: ``"pose"``, or, for an arm
            of fewer than 6 joints (which cannot reach every orientation), ``"position"``
            with a :class:`dlsik.errors.ReducedTaskWarning` unless ``orientations`` > 1 is
            given; ask for ``"pose"`` to map the orientations of such an arm.
        plane: z [m] of a single-layer grid (planar arms: use with ``task="position"`` or
            ``"planar"``); None: a 3-D grid.
        attempts: IK starts per target (a few seeds); attempt_iterations: LM iterations each.
        pos_tol, rot_tol: success bounds [m], [rad]. eps: the damping band of sigma_min.
        seed: integer keying every IK start. chunk: voxels per block edge.
        out: a directory for a Zarr map (``out`` itself is the ``map.zarr`` group); a run
            there resumes the blocks not yet written, and refuses other settings.
        client: a ``distributed.Client``: run the blocks as tasks on its cluster.
        progress: show a progress bar with the throughput [targets/s].
        memory_limit: the most memory [bytes] a map may take at its peak: its arrays, the
            orientation set while it is built, the blocks in flight (the error gives each part).
        max_blocks: stop after computing this many blocks (``complete`` False); None: all.
        map_tip: with a tree (several tips): the tip mapped (default ``robot.tips[0]``); the
            other tips are free unless held (:mod:`dlsik.reach.tree`).
        hold: with a tree: tips held at a pose in every solve: a tip name, a sequence of
            names (each at its pose at ``hold_q``) or a mapping tip -> pose (4, 4) or None.
        hold_q: the configuration (n,) of the held poses not given and of the held tips'
            own joints' first starts; default the tree's ``"home"``, else its mid-range.
        collision: a :class:`dlsik.Collision`: a target counts as reached only with a solution
            whose checked pairs (self-collision when ``self_collision``, each link against each
            obstacle of its scene, as placed now) are all at least ``min_distance`` apart, the
            check of :func:`dlsik.solve_ik` with ``collision=``; a solution in collision is
            dropped and the target's restarts go on. Its min_distance, self_collision and scene
            are part of the settings (a stored map records them, ``attrs["collision"]``, and
            refuses to resume with others). None: no collision check.

    Returns:
        A :class:`ReachMap`; same settings give bit-identical maps on every engine and chunk.

    A stored map is crash-safe (see docs/reach.md): created whole or not at all, written by one
    process at a time, and on resume every block is checked against its checksums; damaged
    blocks are recomputed and listed in ``stats.repaired``.

    Raises:
        InputError: bad settings, bounds that miss the reach, a grid over ``memory_limit``;
            MapMismatchError: ``out`` holds a map of other settings or other data;
            MapDamagedError: ``out`` holds a map whose layout is damaged; MapBusyError:
            another live process writes ``out``; MapAccessError (an OSError): the system
            refused to write ``out``.
    """
    t0 = time.perf_counter()
    mapped = _tree_task(robot, map_tip, hold, hold_q)
    origin, reach = mapped.ball() if mapped is not None else _ball(robot)
    task = _default_task(robot, task, orientations)
    settings = make_settings(resolution=resolution, orientations=orientations, task=task, plane=plane,
                             attempts=attempts, attempt_iterations=attempt_iterations, pos_tol=pos_tol,
                             rot_tol=rot_tol, eps=eps, seed=seed, chunk=chunk, collision=collision)
    memory_limit = check_int(memory_limit, "memory_limit", low=1)
    grid = make_grid(bounds, settings.resolution, settings.chunk, plane=settings.plane,
                     orientations=settings.orientations, origin=origin, reach=reach,
                     memory_limit=memory_limit, blocks_in_flight=2 * numba.get_num_threads() + 1)
    rotations = _rotations(settings)
    attrs = _attrs(robot, settings, grid, origin, reach)
    if mapped is not None:  # what is mapped is part of the map's identity: a resume of another is refused
        attrs["key"]["tree"] = attrs["tree"] = json_safe(mapped.as_dict())
    sink: MemorySink | ZarrSink = (MemorySink(grid, settings.orientations) if out is None
                                   else ZarrSink(out, grid, rotations, attrs))
    try:
        pending = [b for b in grid.blocks() if not sink.done[b.index]]
        skipped = len(list(grid.blocks())) - len(pending)
        if max_blocks is not None:
            pending = pending[:check_int(max_blocks, "max_blocks", low=0)]
        stats = _run(robot if mapped is None else mapped, settings, grid, rotations, pending, sink, client, progress, out)
        complete = bool(sink.done.all())
        if complete and isinstance(sink, ZarrSink):
            sink.mark_complete()
            attrs["complete"] = True
        arrays = sink.arrays
    finally:
        sink.close()
    run = RunStats(stats[0], skipped, stats[1], time.perf_counter() - t0, stats[2], tuple(sink.repaired))
    return ReachMap(grid.x, grid.y, grid.z, rotations, arrays, settings, attrs, complete, run)


def _ball(robot: Robot) -> tuple[np.ndarray, float]:
    chain = chain_of(robot)
    return chain.origin, chain.reach


def _tree_task(robot: Robot, map_tip: Any, hold: Any, hold_q: Any) -> Any:
    """The TreeTask of a tree (dlsik.reach.tree), None for a chain (which takes none of the options)."""
    from dlsik.model.tree import TreeRobot

    if isinstance(robot, TreeRobot):
        from dlsik.reach.tree import tree_task

        return tree_task(robot, map_tip, hold, hold_q)
    given = [name for name, v in (("map_tip", map_tip), ("hold", hold), ("hold_q", hold_q)) if v is not None]
    if given:
        raise InputError(f"{given[0]}: {robot.name} is a chain with one tip; {', '.join(given)} "
                         "go with a tree (a robot built with several tips)")
    return None


def _run(robot: Any, settings: ReachSettings, grid: Grid, rotations: np.ndarray, pending: list[Any],
         sink: MemorySink | ZarrSink, client: Any, progress: bool, out: str | Path | None) -> tuple[int, int, float]:
    import sys

    from tqdm import tqdm

    per_block = [int(np.prod(b.shape)) * rotations.shape[0] for b in pending]
    counts = [0, 0, 0.0]
    with tqdm(total=sum(per_block), unit="target", unit_scale=True, disable=not progress or not pending,
              desc=f"reach {robot.name}", file=sys.stderr, dynamic_ncols=True) as bar:
        def on_block(result: BlockResult) -> None:
            if result.arrays:
                sink.write(result)
            else:
                sink.done[result.block.index] = True
            counts[0] += 1
            counts[1] += result.targets
            counts[2] += result.seconds
            bar.update(result.targets)

        if client is None:
            run_local(robot, settings, grid, rotations, pending, on_block)
        else:
            run_dask(client, robot, settings, grid, rotations, pending, on_block,
                     None if out is None else str(Path(out).resolve()))
    return int(counts[0]), int(counts[1]), float(counts[2])
