"""Compile every kernel once, into numba's on-disk cache: :func:`warmup` (``dlsik warmup``).

The kernels are compiled lazily on first use (``import dlsik`` compiles nothing). A fresh
environment therefore pays the compilation on the first call of each layer; ``warmup``
pays it up front by running each public entry point once on small inputs, so that later
processes load the compiled code from the cache (``NUMBA_CACHE_DIR``, default: the
``__pycache__`` folders of the package) and no timing or timeout includes compile time.
``make test`` and ``make demo`` run it first.

With ``workers`` > 1 the steps are shared out among that many worker processes, each taking
the next group of steps when it is done (``_TASKS``: the models first, beside the layers that
call none of their kernels); numba's cache is safe for several processes (a kernel two of them
compile at once is compiled twice and written twice, the same bytes).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dlsik import _compile

__all__ = ["warmup", "WarmupReport", "STEPS", "default_workers"]


@dataclass(frozen=True)
class WarmupReport:
    """What :func:`warmup` did: seconds per step, kernels compiled (0 when all were cached)."""

    steps: tuple[tuple[str, float], ...]
    compiled: int
    seconds: float


def _spatial() -> None:
    from dlsik import spatial as S

    R = S.matrix_from_quat([0.9, 0.1, 0.2, 0.3])
    T = S.transform(R, [0.1, 0.2, 0.3])
    S.quat_from_matrix(R)
    S.log_so3(S.exp_so3([0.1, 0.2, 0.3]))
    S.slerp(np.eye(3), R, 0.5)
    S.rotation_angle(R, np.eye(3))
    for mode in ("quaternion", "angle-axis"):
        S.pose_error(T, np.eye(4), orientation_error=mode)


def _models() -> None:
    import dlsik

    for name in dlsik.list_robots():
        robot = dlsik.load_robot(name)
        q = robot.mid_configuration()
        robot.fk(q)
        robot.jacobian(q)
        robot.fk_jacobian(q)
        robot.fk(np.stack([q, q]))
        for key in robot.configurations:  # read-only arrays: their own specialisation
            named = robot.configuration(key)
            robot.fk(named)
            robot.jacobian(named)
            robot.fk_jacobian(named)
            if robot.wrist_offset is not None:
                robot.jacobian(named, point="wrist")


def _estimators() -> None:
    from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration

    J = np.random.default_rng(0).standard_normal((6, 7))
    for est in (ExactSVD(), IncrementalSVD(), InverseIteration(1), InverseIteration(2)):
        est.reset(J)
        est.update(J)


def _inverses() -> None:
    from dlsik import damping as D
    from dlsik.inverse import DampedInverse, DecoupledInverse, pinv, sdls_step
    from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration

    rng = np.random.default_rng(1)
    J, v = rng.standard_normal((6, 6)), rng.standard_normal(6)
    schedules = [D.Constant(0.01), D.SigmaBand(), D.Manipulability(0.1, 0.1), D.VelocityBound(2.0),
                 D.OptimalVelocityBound(2.0)]
    for schedule in schedules:
        for est in (ExactSVD(), IncrementalSVD(), InverseIteration(2)):
            inv = DampedInverse(schedule, est)
            inv.solve(J, v)
            inv.solve(J * 1e-60, v)  # the exact-SVD path of badly scaled matrices
    DampedInverse(mode="filtered").solve(J, v)
    DampedInverse(weights=np.ones(6), joint_weights=np.ones(6)).solve(J, v)
    D.OptimalVelocityBound(1.0).lam2([0.1, 1.0], g=[1.0, 1.0])
    D.SigmaBand().lam2([0.01])
    pinv(J)
    sdls_step(J, v)
    DecoupledInverse().solve(J[:3, :3], J[3:, :3], J[3:, 3:], v)


def _ik() -> None:
    import dlsik

    robot = dlsik.load_robot("ur5")
    T = robot.fk(np.full(robot.dof, 0.3))
    q0 = np.zeros(robot.dof)
    dlsik.solve_ik(robot, T, timeout=None)
    dlsik.solve_ik(robot, T, q0, timeout=None)
    dlsik.solve_ik(robot, T[:3, 3], timeout=None)
    dlsik.solve_ik(robot, T, weights=np.array([1.0, 1.0, 1.0, 0.5, 0.5, 0.5]), timeout=None)
    targets = np.stack([T, T])
    dlsik.solve_ik_batch(robot, targets)
    dlsik.solve_ik_batch(robot, targets, q0)
    dlsik.solve_ik_batch(robot, targets, timeout=10.0)


_TREE = """<robot name="warmup_tree"><link name="base"><collision><geometry><sphere radius="0.05"/></geometry></collision>
</link><link name="a"/><link name="l"><collision><geometry><capsule radius="0.03" length="0.1"/></geometry></collision>
</link><link name="r"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
<joint name="j0" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
<limit lower="-2" upper="2" velocity="1"/></joint>
<joint name="jl" type="revolute"><parent link="a"/><child link="l"/><origin xyz="0 0.2 0.3"/><axis xyz="0 1 0"/>
<limit lower="-2" upper="2" velocity="1"/></joint>
<joint name="jr" type="prismatic"><parent link="a"/><child link="r"/><origin xyz="0 -0.2 0.3"/><axis xyz="1 0 0"/>
<limit lower="-0.2" upper="0.2" velocity="1"/></joint></robot>"""


def _trees() -> None:
    import dlsik

    robot = dlsik.Robot.from_urdf_string(_TREE, tip=("l", "r"))
    q = robot.mid_configuration()
    Q = np.stack([q, q])
    robot.fk(q)
    robot.fk(Q)
    robot.fk_jacobian(q)
    robot.fk_jacobian(Q)
    robot.fk_jacobian(q, frame="a")
    robot.frames(q)
    T = robot.fk(np.full(robot.dof, 0.1))
    dlsik.solve_ik(robot, {"l": T[0, :3, 3], "r": T[1, :3, 3]}, timeout=None)
    dlsik.solve_ik_batch(robot, {"l": T[None, 0, :3, 3], "r": T[None, 1, :3, 3]})
    dlsik.solve_ik_batch(robot, {"l": T[None, 0, :3, 3]}, timeout=10.0)
    # the tree servo step (3 joints: its position task asked for, no default notice)
    clik = dlsik.Clik(robot, tasks=[dlsik.tasks.Frame("a"), dlsik.tasks.Posture()], weights=(1, 1, 1, 0, 0, 0))
    for _ in range(2):  # the first cycle captures Frame("a")'s pose (Python path), the second is the native step's
        clik.step(q, {"l": T[0], "r": T[1]}, {"l": np.zeros(6), "r": np.zeros(6)})
    from dlsik import geometry as g  # the tree's collision kernels (its pairs, the scene, batches)

    scene = dlsik.Scene({"ball": g.Sphere([0, 0, 1], 0.1), "table": g.Plane([0, 0, -0.1], [0, 0, 1])})
    robot.distances(q)
    robot.distances(q, scene)
    robot.distances(Q, scene)


def _clik() -> None:
    import dlsik

    robot = dlsik.load_robot("irb2000")
    q0 = robot.mid_configuration()
    T0 = robot.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += 0.01
    traj = dlsik.Trajectory.line(T0, T1, duration=0.01)
    dlsik.track(robot, traj, q0, dt=1e-3)
    clik = dlsik.Clik(robot)
    for key in robot.configurations:  # read-only q, as a servo loop reading named poses
        clik.step(robot.configuration(key), T0, np.zeros(6))


def _reach() -> None:
    import dlsik
    from dlsik import reach
    from dlsik.ik._setup import chain_of
    from dlsik.reach.block import solve_block
    from dlsik.reach.compute import _rotations
    from dlsik.reach.grid import make_grid
    from dlsik.reach.settings import make_settings

    robot = dlsik.load_robot("ur5")
    box = np.array([[0.2, 0.3], [0.0, 0.1], [0.2, 0.3]])
    reach.compute(robot, resolution=0.1, bounds=box, orientations=2, attempts=1, attempt_iterations=2)
    reach.compute(robot, resolution=0.1, bounds=box, task="position", attempts=1, attempt_iterations=2)
    chain = chain_of(robot)
    for task, orientations in (("pose", 2), ("position", None)):  # the serial kernel of the threaded engine
        s = make_settings(resolution=0.1, orientations=orientations, task=task, plane=None, attempts=1,
                          attempt_iterations=2, pos_tol=1e-5, rot_tol=1e-4, eps=0.04, seed=0, chunk=1)
        grid = make_grid(box, s.resolution, s.chunk, plane=None, orientations=s.orientations, origin=chain.origin,
                         reach=chain.reach, memory_limit=2**26)
        solve_block(robot, s, grid, next(iter(grid.blocks())), _rotations(s), serial=True)


def _collision() -> None:
    import dlsik
    from dlsik import geometry as g

    box = g.Box(np.eye(4), [0.1, 0.2, 0.3])
    shapes = (g.Sphere([0, 0, 1], 0.1), g.Capsule([0, 0, 0], [0, 1, 0], 0.1), box, g.Plane([0, 0, 0], [0, 0, 1]))
    for a in shapes:
        for b in shapes:
            if not (isinstance(a, g.Plane) and isinstance(b, g.Plane)):
                g.distance(a, b)
    scene = dlsik.Scene({"ball": shapes[0], "table": shapes[3]})
    scene.move("ball", np.eye(4))
    robot = dlsik.load_robot("panda")
    q = robot.mid_configuration()
    robot.distances(q, scene)
    robot.distances(q[None, :], scene)
    # the servo step with collision rows (the native step's built-in is the same as without)
    clik = dlsik.Clik(robot, tasks=[dlsik.tasks.Posture()], collision=dlsik.Collision(scene, min_distance=0.01))
    T = robot.fk(q)
    for _ in range(2):
        clik.step(q, T, np.zeros(6))


STEPS: tuple[tuple[str, Callable[[], None]], ...] = (
    ("spatial", _spatial),
    ("models", _models),
    ("estimators", _estimators),
    ("damped inverses", _inverses),
    ("position IK", _ik),
    ("trees", _trees),
    ("tracking (CLIK)", _clik),
    ("reach maps", _reach),
    ("collision", _collision),
)


def default_workers() -> int:
    """Worker processes of ``dlsik warmup``: DLSIK_WARMUP_WORKERS if set, else the cores (at most 4)."""
    flag = os.environ.get("DLSIK_WARMUP_WORKERS", "")
    if flag.isdigit() and int(flag) > 0:
        return int(flag)
    return max(1, min(os.cpu_count() or 1, 4))


# the tasks of the parallel run, in the order the workers take them: the models' kernels (which
# the later layers call) alone first, beside the layers that need none of them; the position IK
# and the maps together, in one worker, since the maps run the IK's kernels (two processes
# compiling the same kernel at once both pay for it)
_TASKS: tuple[tuple[str, ...], ...] = (
    ("models",), ("damped inverses",), ("estimators",), ("spatial",), ("tracking (CLIK)",),
    ("position IK", "reach maps"),
)


def _tasks() -> list[tuple[str, ...]]:
    """Groups of step names, each run in order by one worker; every step once."""
    named = [name for name, _ in STEPS]
    listed = [n for group in _TASKS for n in group]
    return [tuple(n for n in group if n in named) for group in _TASKS] + [(n,) for n in named if n not in listed]


def _run_task(names: tuple[str, ...]) -> list[tuple[str, float, int]]:
    """In a worker process: run the steps ``names`` in order; [(name, seconds, kernels compiled)]."""
    _compile.quiet(True)
    out = []
    for name in names:
        before = _compile.compiled_count()
        t = time.perf_counter()
        dict(STEPS)[name]()
        out.append((name, time.perf_counter() - t, _compile.compiled_count() - before))
    return out


def _parallel(workers: int, progress: bool) -> WarmupReport:
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from tqdm import tqdm

    t0 = time.perf_counter()
    tasks = _tasks()
    times: list[tuple[str, float]] = []
    compiled = 0
    with ProcessPoolExecutor(max_workers=min(workers, len(tasks)), mp_context=mp.get_context("spawn")) as pool:
        futures = [pool.submit(_run_task, group) for group in tasks]
        for fut in tqdm(as_completed(futures), total=len(futures), desc=f"dlsik warmup ({workers} processes)",
                        unit="task", disable=not progress, leave=True):
            for name, seconds, count in fut.result():
                times.append((name, seconds))
                compiled += count
    return WarmupReport(tuple(times), compiled, time.perf_counter() - t0)


def warmup(*, progress: bool = True, workers: int = 1) -> WarmupReport:
    """Compile (or load) every kernel by running each layer once; a tqdm bar when ``progress``.

    ``workers`` > 1 shares the steps out among that many worker processes (see the module's
    docstring); ``compiled`` then adds up the workers' counts. Returns a :class:`WarmupReport`.
    Idempotent: a second run finds everything cached.
    """
    from tqdm import tqdm

    from dlsik.validation import check_int

    workers = check_int(workers, "workers", low=1)
    if workers > 1:
        return _parallel(workers, progress)

    _compile.quiet(True)
    before = _compile.compiled_count()
    t0 = time.perf_counter()
    times: list[tuple[str, float]] = []
    try:
        bar = tqdm(STEPS, desc="dlsik warmup", unit="step", disable=not progress, leave=True)
        for name, step in bar:
            bar.set_postfix_str(name)
            t = time.perf_counter()
            step()
            times.append((name, time.perf_counter() - t))
    finally:
        _compile.quiet(False)
    return WarmupReport(tuple(times), _compile.compiled_count() - before, time.perf_counter() - t0)

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
