"""Throughput of reachability maps: the embedded engine and a local Dask cluster against plain solve_ik_batch.

    python benchmarks/reach.py [--quick] [--robot ur5] [--resolution 0.1] [--orientations 32] [--chunk 16] [--repeats 5]

Targets (issue 13): the embedded engine (``reach.compute``, the map in memory) within 10 % of
:func:`dlsik.solve_ik_batch` on the same targets (the map's targets and first starts, one
call, same settings); a local Dask cluster of 2 worker processes within 15 % of the embedded
engine. Also printed: the embedded engine writing a Zarr map (``out=``), and the compiled
solve alone (the kernel ``solve_ik_batch`` calls, without its per-target Python bookkeeping:
the floor of the work). Ratios are medians over back-to-back repeats in this process, run in
an order that rotates by one each repeat; the machine, load and versions are printed. The per-block cost and the Dask overhead per block
feed the estimate in docs/reach.md. ``--quick`` (``make bench-check``): 0.25 m, blocks of 4^3
voxels, 3 repeats, no estimate. The checks are CPU-time ratios (lower is better; the CPU time
of this process and of the workers): embedded / plain (target <= 1/0.90) and Dask / embedded
(target <= 1/0.85).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

import dlsik
from _common import add_output_args, output_path
from dlsik import reach
from dlsik.bench.results import Results
from dlsik.ik import _kernels as K
from dlsik.ik._compiled import batch_arguments
from dlsik.ik._setup import chain_of
from dlsik.reach.block import block_targets, start_configurations
from dlsik.reach.compute import _rotations
from dlsik.reach.grid import make_grid
from dlsik.reach.settings import make_settings


def _plain_inputs(robot: dlsik.Robot, kw: dict) -> tuple[np.ndarray, np.ndarray, dict]:
    s = make_settings(resolution=kw["resolution"], orientations=kw["orientations"], task="pose", plane=None,
                      attempts=8, attempt_iterations=30, pos_tol=1e-5, rot_tol=1e-4, eps=0.04, seed=0,
                      chunk=kw["chunk"])
    chain = chain_of(robot)
    grid = make_grid(None, s.resolution, s.chunk, plane=None, orientations=s.orientations, origin=chain.origin,
                     reach=chain.reach, memory_limit=2**34)
    R = _rotations(s)
    Ts, Qs = [], []
    for b in grid.blocks():
        Ts.append(block_targets(grid, b, R))
        ids = (grid.flat_indices(b)[:, None] * np.uint64(R.shape[0]) + np.arange(R.shape[0], dtype=np.uint64)).ravel()
        Qs.append(start_configurations(robot, ids, s.seed))
    return np.concatenate(Ts), np.concatenate(Qs), s.solver


def _header() -> None:
    import dask
    import numba
    import zarr

    print(f"machine: {platform.machine()} {platform.processor() or ''} cores={os.cpu_count()} "
          f"python={platform.python_version()} load={os.getloadavg()}")
    print(f"versions: dlsik={dlsik.__version__} numpy={np.__version__} numba={numba.__version__} "
          f"dask={dask.__version__} zarr={zarr.__version__}")


def _cluster(workers: int):
    from distributed import Client, LocalCluster

    share = max(1, (os.cpu_count() or 1) // workers)
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=":0", env={"NUMBA_NUM_THREADS": str(share)})
    return cluster, Client(cluster)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="ur5")
    ap.add_argument("--resolution", type=float, default=0.1)
    ap.add_argument("--orientations", type=int, default=32)  # the default of dlsik reach
    ap.add_argument("--chunk", type=int, default=16)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--estimate-robot", default="panda", help="7-joint arm of the 1 cm / 64 orientations estimate")
    ap.add_argument("--estimate-resolution", type=float, default=0.15)
    ap.add_argument("--estimate-chunk", type=int, default=4, help="small blocks: many tasks to measure the overhead")
    ap.add_argument("--quick", action="store_true", help="0.2 m, 3 repeats, no 7-joint estimate")
    add_output_args(ap)
    a = ap.parse_args()
    if a.quick:  # a coarse grid in blocks of 4^3 voxels: several blocks for the Dask workers to share
        a.resolution, a.repeats, a.chunk = max(a.resolution, 0.25), min(a.repeats, 3), min(a.chunk, 4)
    res = Results("reach", a.quick, dists=("dlsik", "numpy", "numba", "dask", "distributed", "zarr"))
    try:
        import dask  # noqa: F401
        import distributed  # noqa: F401
        import zarr  # noqa: F401
    except ImportError as e:
        res.skip(f"the whole reach benchmark: {e.name} not installed (the distributed extra)")
        res.write(output_path(a, "reach"))
        return
    _header()
    robot = dlsik.load_robot(a.robot)
    kw = {"resolution": a.resolution, "orientations": a.orientations, "chunk": a.chunk}
    T, Q0, solver = _plain_inputs(robot, kw)
    print(f"{robot.name}: {T.shape[0]} targets ({a.resolution} m, {a.orientations} orientations, chunk {a.chunk})")
    dlsik.solve_ik_batch(robot, T[:64], Q0[:64], **solver)  # compile / load the kernels
    reach.compute(robot, **{**kw, "resolution": 4 * a.resolution})
    cluster, client = _cluster(a.workers)
    try:
        client.run(lambda: reach.compute(robot, **{**kw, "resolution": 4 * a.resolution}))  # warm the workers
        res.figures = _measure(robot, kw, T, Q0, solver, client, a.repeats)
        if not a.quick:
            _estimate(dlsik.load_robot(a.estimate_robot), a.estimate_resolution, a.estimate_chunk, client)
    finally:
        client.close()
        cluster.close()
    print(f"load at the end: {os.getloadavg()}")
    f = res.figures
    res.check("embedded_time_over_plain", f["time_ratio"]["embedded/plain"], better="lower", unit="time ratio",
              peer="solve_ik_batch", what="reach.compute (embedded) CPU time / plain solve_ik_batch, medians")
    res.check("dask_time_over_embedded", f["time_ratio"]["dask/embedded"], better="lower", unit="time ratio",
              peer="embedded engine", what=f"reach.compute on {a.workers} Dask workers / embedded, CPU time of all processes, medians")
    res.write(output_path(a, "reach"))


def _cpu(client) -> float:
    """CPU seconds of this process and of every worker process (all their threads)."""
    return time.process_time() + sum(client.run(time.process_time).values())


def _timed(fn, client) -> tuple[object, float, float]:
    c0, t0 = _cpu(client), time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0, _cpu(client) - c0


def _kernel_only(robot, T, Q0, solver) -> None:
    """The compiled solve of solve_ik_batch alone, with its arguments built beforehand."""
    a = batch_arguments(robot, **solver)
    B = T.shape[0]
    K.solve_batch(a.F, a.jtype, a.limits, a.wrap, T, Q0, a.we, a.params, a.seed, a.attempts, Q0.copy(),
                  np.empty((B, K.N_STATE)), np.full(B, -1, dtype=np.int64))


def _measure(robot, kw, T, Q0, solver, client, repeats) -> dict:
    """Wall-clock ratios (what a user sees) and CPU-time ratios (the work done, robust to other load)."""
    names = ("plain", "kernel", "local", "zarr", "dask")
    wall: dict[str, list[float]] = {k: [] for k in names}
    cpu: dict[str, list[float]] = {k: [] for k in names}
    over: list[float] = []
    reference = None
    workers = len(client.scheduler_info()["workers"])
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats):
            runs = {"plain": lambda: dlsik.solve_ik_batch(robot, T, Q0, **solver),
                    "kernel": lambda: _kernel_only(robot, T, Q0, solver),
                    "local": lambda: reach.compute(robot, **kw),
                    "zarr": lambda: reach.compute(robot, **kw, out=Path(tmp) / f"map-{i}.zarr"),
                    "dask": lambda: reach.compute(robot, **kw, client=client)}
            out = {}
            # the order rotates by one each repeat, so that no engine always runs right after
            # another (e.g. after the Dask run, whose workers may still be winding down)
            for name in names[i % len(names):] + names[:i % len(names)]:
                out[name], w, c = _timed(runs[name], client)
                wall[name].append(w)
                cpu[name].append(c)
            m, mz, md = out["local"], out["zarr"], out["dask"]
            reference = reference or m
            assert md.equals(m) and mz.equals(m) and m.equals(reference), "maps differ between engines"
            # wall time the workers spent beyond the blocks' own compute, per block
            over.append((md.stats.seconds * workers - md.stats.block_seconds) / md.stats.blocks)
    n = T.shape[0]

    def ratio(rows: dict[str, list[float]], a: str, b: str) -> list[float]:
        return [x / y for x, y in zip(rows[a], rows[b], strict=True)]  # time of a / time of b

    med = {k: statistics.median(v) for k, v in wall.items()}
    wl, wk, wz, wd = ratio(wall, "plain", "local"), ratio(wall, "kernel", "local"), ratio(wall, "plain", "zarr"), \
        ratio(wall, "local", "dask")
    cl, ck, cz, cd = ratio(cpu, "plain", "local"), ratio(cpu, "kernel", "local"), ratio(cpu, "plain", "zarr"), \
        ratio(cpu, "local", "dask")
    md_ = statistics.median
    res = out["plain"]
    print(f"success rate of the plain batch: {res.success_rate:.3f}; {repeats} repeats, medians")
    print(f"plain solve_ik_batch  {n / med['plain']:10.0f} targets/s")
    print(f"compiled solve alone  {n / med['kernel']:10.0f} targets/s   (solve_ik_batch's kernel, no bookkeeping)")
    print(f"embedded map          {n / med['local']:10.0f} targets/s   ratio to plain: wall {md_(wl):.3f}, "
          f"CPU {md_(cl):.3f}  (target >= 0.90); to the compiled solve alone: wall {md_(wk):.3f}, CPU {md_(ck):.3f}")
    print(f"embedded map, Zarr    {n / med['zarr']:10.0f} targets/s   ratio to plain: wall {md_(wz):.3f}, "
          f"CPU {md_(cz):.3f}")
    print(f"dask {workers} workers        {n / med['dask']:10.0f} targets/s   ratio to embedded: wall {md_(wd):.3f}, "
          f"CPU {md_(cd):.3f}  (target >= 0.85)")
    print(f"per block: {m.stats.block_seconds / m.stats.blocks * 1e3:.1f} ms embedded "
          f"({n // m.stats.blocks} targets); dask overhead {md_(over) * 1e3:.1f} ms/block")
    print("maps bit-identical, embedded (memory, Zarr) vs dask: yes")
    for label, r in (("embedded/plain", wl), ("embedded/compiled solve", wk), ("Zarr/plain", wz),
                     ("dask/embedded", wd)):
        print(f"per repeat, wall {label}: " + " ".join(f"{v:.3f}" for v in r))
    return {"robot": robot.name, "targets": n, "repeats": repeats, "success_rate": float(res.success_rate),
            "targets_per_s": {k: n / v for k, v in med.items()},
            "throughput_ratio_wall": {"embedded/plain": md_(wl), "embedded/compiled": md_(wk),
                                      "zarr/plain": md_(wz), "dask/embedded": md_(wd)},
            "throughput_ratio_cpu": {"embedded/plain": md_(cl), "embedded/compiled": md_(ck),
                                     "zarr/plain": md_(cz), "dask/embedded": md_(cd)},
            # time ratios (lower is better) from the CPU time of all the processes (this one and the
            # workers): the wall clock of a loaded machine says more about the other jobs
            "time_ratio": {"embedded/plain": md_([1 / x for x in cl]), "dask/embedded": md_([1 / x for x in cd])},
            "dask_overhead_ms_per_block": md_(over) * 1e3}


def _estimate(robot: dlsik.Robot, resolution: float, chunk: int, client) -> None:
    """Measured cost of a 64-orientation map of a 7-joint arm, scaled to 1 cm on N machines like this one."""
    kw = {"resolution": resolution, "orientations": 64, "chunk": chunk}
    reach.compute(robot, **{**kw, "resolution": 4 * resolution})
    client.run(lambda: reach.compute(robot, **{**kw, "resolution": 4 * resolution}))
    m = reach.compute(robot, **kw)
    md = reach.compute(robot, **kw, client=client)
    assert md.equals(m)
    workers = len(client.scheduler_info()["workers"])
    per_target = md.stats.block_seconds / md.stats.targets  # compute seconds per target on one worker
    overhead = (md.stats.seconds * workers - md.stats.block_seconds) / md.stats.blocks
    reach_m = chain_of(robot).reach
    voxels = int(np.ceil(2 * reach_m / 0.01)) ** 3
    targets = voxels * 64
    blocks = int(np.ceil(2 * reach_m / 0.01 / 16)) ** 3
    print(f"\n{robot.name} ({robot.dof} joints), {resolution} m, 64 orientations, "
          f"chunk {chunk} ({md.stats.blocks} blocks): "
          f"embedded {m.stats.throughput:.0f} targets/s, dask {md.stats.throughput:.0f} targets/s, "
          f"mean reachability {np.mean(m.reachability):.3f}, dask overhead {overhead * 1e3:.1f} ms/block")
    print(f"estimate at 0.01 m: {voxels:.3g} voxels x 64 = {targets:.3g} targets in {blocks} blocks of 16^3")
    print(f"model: t(N) = (targets x {per_target * 1e6:.2f} us + blocks x {overhead * 1e3:.1f} ms) / (N x {workers})"
          f"; one 16^3 block ~ {16**3 * 64 * per_target:.1f} s on one worker")
    for n in (1, 4, 16, 64):
        t = (targets * per_target + blocks * overhead) / (n * workers)
        print(f"  {n:3d} machines like this one ({workers} workers each): {t / 3600:8.2f} h")


if __name__ == "__main__":
    main()
