"""Kinematic trees: the stacked FK + Jacobian of a 2-tip tree, and position IK with two hand targets.

Usage: ``python benchmarks/trees.py [--quick] [--peer-targets N] [--no-tables] [--no-placo] [--json PATH | --no-json]``

Trees: the dual-arm test URDF (tests/data/dual_panda.urdf: two Panda arms on a 2-joint
torso, 16 joints) and, with example-robot-data, TALOS's upper body (torso + both arms to the
wrist tool links, 16 joints) and Baxter's two arms (14 joints).

1. ``tree.fk_jacobian(q)`` (both tips, (2, 4, 4) and (12, n)) against the sum of the two
   single chains' ``fk_jacobian`` calls on the same URDF, per call, min over repeats of the
   mean over a loop, the two sides taking turns. Target: ratio <= 1.3.
2. ``solve_ik(tree, {left: T_l, right: T_r}, timeout=0.02)`` for reachable pose pairs (the FK
   of configurations drawn uniformly in the limits, seeded). Reported: the fraction solved
   within 20 ms of wall clock measured around each call (success and that time <= 0.02 s),
   every call counted, the process's first solve included (it loads the compiled kernels from
   numba's cache: its time is printed as "first"), the median and 99th percentile of the
   time; the fraction counted on dlsik's own ``elapsed`` (which leaves out compilation and
   loading); and, without a clock (``timeout=None``), the fraction solved within 20 ms of the
   calling thread's CPU time (the solve runs in that thread), which other processes on shared
   cores do not inflate. Target: >= 99.5 % within 20 ms on a 16-joint tree.
3. The same targets with the peers that take several frame targets, pink and mink (their
   differential IK with two FrameTasks iterated to convergence under the same 20 ms budget,
   ``benchmarks/_tree_peers.py``) and placo (the same protocol in ``.venv-peers-cpp``, a
   subprocess, ``benchmarks/_tree_ik_cpp.py``), each from the mid configuration as dlsik: the
   fraction solved within 20 ms and the median time (wall clock around each call). Ratio:
   dlsik's median over the best peer's (the lower median), measured in the same run; dlsik,
   pink and mink take turns target by target, placo runs each chunk of 100 targets after
   them. A peer's median is capped near the 20 ms budget where it fails half of the targets,
   so the ratio then flatters the peer. Target: ratio <= 0.3.

The load average is printed at the start and the end: on shared cores, other processes slow
the solves (the 20 ms budget is wall clock). A full run writes ``benchmarks/results/trees.json``
(the tables of README.md and docs/benchmarks.md are rendered from it: ``make bench-docs``).
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import _subpeer
import numpy as np
from _common import add_output_args, output_path

import dlsik
from dlsik.bench.data import erd_robots
from dlsik.bench.results import Results

DUAL = Path(__file__).resolve().parents[1] / "tests" / "data" / "dual_panda.urdf"
PLACO_SCRIPT = Path(__file__).resolve().parent / "_tree_ik_cpp.py"
CHUNK = 100  # targets per turn of the placo subprocess


def _cases() -> list[tuple[str, Path, str | None, tuple[str, str]]]:
    cases = [("dual_panda", DUAL, None, ("left_panda_hand_tcp", "right_panda_hand_tcp"))]
    erd = erd_robots()
    if erd is not None:
        for name, rel, base, tips in (
            ("talos_upper", "talos_data/robots/talos_reduced.urdf", "base_link",
             ("wrist_left_ft_tool_link", "wrist_right_ft_tool_link")),
            ("baxter", "baxter_description/urdf/baxter.urdf", None, ("left_gripper", "right_gripper")),
        ):
            if (erd / rel).is_file():
                cases.append((name, erd / rel, base, tips))
    return cases


def _per_call(fns: dict, qs: list, repeats: int) -> dict:
    best = {k: float("inf") for k in fns}
    for _ in range(repeats):
        for key, fn in fns.items():
            t0 = time.perf_counter()
            for q in qs:
                fn(q)
            best[key] = min(best[key], (time.perf_counter() - t0) / len(qs))
    return best


def _kinematics(tree, chains, repeats: int, loop: int) -> tuple[float, float]:
    qs = [np.ascontiguousarray(q) for q in tree.random_configurations(loop, seed=0)]
    cols = [np.array([tree.joint_names.index(n) for n in c.joint_names]) for c in chains]
    parts = [[np.ascontiguousarray(q[c]) for q in qs] for c in cols]
    a, b = chains
    pairs = list(zip(parts[0], parts[1]))

    def both(pair, fa=a.fk_jacobian, fb=b.fk_jacobian):
        fa(pair[0])
        fb(pair[1])

    tree.fk_jacobian(qs[0])
    both(pairs[0])
    t_tree = _per_call({"tree": tree.fk_jacobian}, qs, repeats)["tree"]
    t_two = _per_call({"two": both}, pairs, repeats)["two"]
    return t_tree, t_two


def _ik(tree, count: int, budget: float) -> dict[str, float]:
    """Wall clock: the fraction solved within the budget (success and the wall time around the
    call <= budget, every call counted, the process's first solve included: it loads the
    compiled kernels), the median and p99 of that wall time, the first call's, the fraction
    counted on dlsik's own ``elapsed`` (which leaves out compilation and loading); without the
    clock: solved with timeout=None in at most ``budget`` of this thread's CPU time, p99 CPU."""
    Q = tree.random_configurations(count, seed=7)
    T = tree.fk(Q)
    left, right = tree.tips
    ok, ok_own, wall, ok_cpu, cpu = [], [], [], [], []
    clock = time.perf_counter
    for b in range(count):
        targets = {left: T[b, 0], right: T[b, 1]}
        t0 = clock()
        r = dlsik.solve_ik(tree, targets, timeout=budget, seed=b)
        wall.append(clock() - t0)
        ok.append(r.success and wall[-1] <= budget)
        ok_own.append(r.success and r.elapsed <= budget)
        c0 = time.thread_time()  # the solve runs in this thread: its CPU time, not the other processes'
        r = dlsik.solve_ik(tree, targets, timeout=None, seed=b)
        cpu.append(time.thread_time() - c0)
        ok_cpu.append(r.success and cpu[-1] <= budget)
    w = np.array(wall)
    return {"rate": float(np.mean(ok)), "median": float(np.median(w)), "p99": float(np.percentile(w, 99)),
            "first": float(w[0]), "rate_own": float(np.mean(ok_own)), "rate_cpu": float(np.mean(ok_cpu)),
            "p99_cpu": float(np.percentile(cpu, 99))}


def _peers(path: Path, tree) -> dict:  # type: ignore[no-untyped-def]
    """The peer solvers that could be set up for ``tree`` (name -> solve), their FK checked against dlsik's."""
    from _tree_peers import mink_solver, pink_solver  # beside this script (run as python benchmarks/trees.py)

    found = {}
    Q = tree.random_configurations(3, seed=11)
    for name, make in (("pink", pink_solver), ("mink", mink_solver)):
        try:
            solve, fk = make(path, tree.joint_names, tree.tips, tree.lower, tree.upper)
            gap = max(float(np.abs(np.array(fk(q)) - tree.fk(q)).max()) for q in Q)
        except Exception as exc:  # noqa: BLE001 - a peer that cannot load this robot is reported, not fatal
            print(f"  {name}: not run on {tree.name}: {type(exc).__name__}: {str(exc)[:120]}")
            continue
        if gap > 1e-9:
            print(f"  {name}: not run on {tree.name}: its FK differs from dlsik's by {gap:.2e}")
            continue
        found[name] = solve
    return found


def _placo(path: Path, tree) -> str | None:  # type: ignore[no-untyped-def]
    """The placo peer's version if it runs (in .venv-peers-cpp) with an FK equal to dlsik's, else None (said why)."""
    if _subpeer.venv_python() is None:
        print("  placo: not run: no .venv-peers-cpp (make peers-venv) and no DLSIK_PEERS_VENV")
        return None
    try:
        out = _placo_chunk(path, tree, tree.fk(tree.mid_configuration())[None], [0], 0.02)
    except _subpeer.SubpeerError as exc:
        print(f"  placo: not run on {tree.name}: {str(exc)[:300]}")
        return None
    gap = float(np.abs(np.array(out["fk"]) - tree.fk(tree.mid_configuration())).max())
    if gap > 1e-9:
        print(f"  placo: not run on {tree.name}: its FK differs from dlsik's by {gap:.2e}")
        return None
    return f"{out['version']} (pin {out['pin']})"


@functools.cache
def _bare_urdf(path: Path) -> Path:
    """A copy of the URDF without visual and collision elements (no meshes for placo to find)."""
    root = ET.parse(path).getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    out = Path(tempfile.mkdtemp(prefix="dlsik-trees-")) / path.name
    ET.ElementTree(root).write(out)
    return out


def _placo_chunk(path: Path, tree, T: np.ndarray, seeds: list[int], budget: float) -> dict:  # type: ignore[no-untyped-def]
    from _tree_peers import POS_TOL, RESTART_EVERY, ROT_TOL

    return _subpeer.run_script(PLACO_SCRIPT, {
        "urdf": str(_bare_urdf(path)), "tips": list(tree.tips), "joints": list(tree.joint_names), "lower": tree.lower.tolist(),
        "upper": tree.upper.tolist(), "q0": tree.mid_configuration().tolist(), "targets": T.tolist(),
        "seeds": seeds, "budget": budget, "pos_tol": POS_TOL, "rot_tol": ROT_TOL, "restart_every": RESTART_EVERY})


def _ik_peers(tree, peers: dict, count: int, budget: float, path: Path | None = None) -> dict:  # type: ignore[no-untyped-def]
    """name -> (fraction solved within the budget, median time [s]) for dlsik and each peer,
    taking turns target by target on the same targets from the same start; with ``path``,
    placo too (in .venv-peers-cpp), on each chunk of CHUNK targets after the others."""
    Q = tree.random_configurations(count, seed=7)
    T = tree.fk(Q)
    tips = tree.tips
    q_mid = tree.mid_configuration()
    runs: dict = {"dlsik": ([], [])}
    runs.update({name: ([], []) for name in peers})
    if path is not None:
        runs["placo"] = ([], [])
    for name, solve in peers.items():
        solve([T[0, 0], T[0, 1]], q_mid, budget, 0)  # warm up
    clock = time.perf_counter
    for start in range(0, count, CHUNK):
        for b in range(start, min(start + CHUNK, count)):
            t0 = clock()
            r = dlsik.solve_ik(tree, {tips[0]: T[b, 0], tips[1]: T[b, 1]}, timeout=budget, seed=b)
            wall = clock() - t0
            runs["dlsik"][0].append(r.success and wall <= budget)
            runs["dlsik"][1].append(wall)
            for name, solve in peers.items():
                ok, elapsed = solve([T[b, 0], T[b, 1]], q_mid, budget, b)
                runs[name][0].append(ok and elapsed <= budget)
                runs[name][1].append(elapsed)
        if path is not None:
            stop = min(start + CHUNK, count)
            out = _placo_chunk(path, tree, T[start:stop], list(range(start, stop)), budget)
            runs["placo"][0].extend(ok and t <= budget for ok, t in zip(out["success"], out["elapsed"]))
            runs["placo"][1].extend(out["elapsed"])
    return {name: (float(np.mean(ok)), float(np.median(t))) for name, (ok, t) in runs.items()}


def _version(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "not installed"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and targets")
    parser.add_argument("--peer-targets", type=int, default=None,
                        help="targets of the run with the peers (default 500; 100 with --quick)")
    parser.add_argument("--no-tables", action="store_true", help="only the run with the peers")
    parser.add_argument("--no-placo", action="store_true", help="without the placo peer (.venv-peers-cpp)")
    add_output_args(parser)
    args = parser.parse_args()
    res = Results("trees", args.quick, dists=("dlsik", "numpy", "numba", "pin", "pin-pink", "mink", "mujoco", "daqp",
                                              "example-robot-data"))
    repeats, loop, count = (10, 300, 200) if args.quick else (40, 1000, 2000)
    res.figures = {"targets": count, "budget_s": 0.02, "rows": [], "peers": []}
    import numba

    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, numba threads {numba.get_num_threads()}")
    print(f"versions: python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, "
          f"dlsik {dlsik.__version__}")
    print("peers: " + ", ".join(f"{d} {_version(d)}" for d in ("pin", "pin-pink", "mink", "mujoco", "daqp")))
    print("load average (1, 5, 15 min) at start: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    print()
    print("IK: wall = timeout=0.02, solved within 20 ms of wall clock around each call, every call counted (the")
    print("first of the process loads the kernels: its time is 'first'); own = the same on dlsik's elapsed (no")
    print("loading); cpu = timeout=None, solved within 20 ms of this thread's CPU time (other processes do not count)")
    print(f"{'tree':12s} {'n':>3s} {'fk_jacobian 2 tips [us]':>24s} {'2 chains [us]':>14s} {'ratio':>6s} "
          f"{'IK wall 20 ms':>14s} {'median [ms]':>12s} {'p99 [ms]':>9s} {'first [ms]':>11s} {'own 20 ms':>10s} "
          f"{'IK cpu 20 ms':>13s} {'p99 cpu [ms]':>13s}")
    for name, path, base, tips in [] if args.no_tables else _cases():
        tree = dlsik.Robot.from_urdf(path, tip=tips, base=base)
        chains = [dlsik.Robot.from_urdf(path, tip=t, base=base) for t in tips]
        t_tree, t_two = _kinematics(tree, chains, repeats, loop)
        print(f"  load average (1 min) before {name}'s IK: {os.getloadavg()[0]:.2f}")
        k = _ik(tree, count, 0.02)
        print(f"{name:12s} {tree.dof:3d} {t_tree * 1e6:24.3f} {t_two * 1e6:14.3f} {t_tree / t_two:6.2f} "
              f"{100 * k['rate']:13.2f}% {k['median'] * 1e3:12.3f} {k['p99'] * 1e3:9.3f} {k['first'] * 1e3:11.2f} "
              f"{100 * k['rate_own']:9.2f}% {100 * k['rate_cpu']:12.2f}% {k['p99_cpu'] * 1e3:13.3f}")
        res.figures["rows"].append({"tree": name, "dof": tree.dof, "fk_jacobian_us": t_tree * 1e6,
                                    "two_chains_us": t_two * 1e6, **k})
        res.check(f"{name}.fk_jacobian_over_chains", t_tree / t_two, better="lower", unit="time ratio",
                  what=f"{name}: the 2-tip tree's fk_jacobian / the sum of the two chains' calls (<= 1.3)")
        res.check(f"{name}.ik_within_20ms", 100 * k["rate"], better="higher", unit="%",
                  what=f"{name}: solve_ik with two hand targets solved within 20 ms of wall clock (>= 99.5 %)")
    print()
    print("IK with the peers that take several targets (20 ms budget each, same targets; dlsik, pink and mink")
    print(f"take turns target by target, placo (a subprocess) runs each chunk of {CHUNK} targets after them):")
    print(f"{'tree':12s} {'n':>3s} {'solver':8s} {'within 20 ms':>13s} {'median [ms]':>12s} {'dlsik / best peer':>18s}")
    for name, path, base, tips in _cases():
        tree = dlsik.Robot.from_urdf(path, tip=tips, base=base)
        peers = _peers(path, tree)
        placo = None if args.no_placo else _placo(path, tree)
        if placo:
            print(f"  placo {placo}")
            res.figures.setdefault("cpp_versions", {})["placo"] = placo
        elif not args.no_placo:
            res.skip(f"placo ({name}): not run (the reason is printed above)")
        print(f"  load average (1 min) before {name}: {os.getloadavg()[0]:.2f}")
        n_peer = args.peer_targets or (100 if args.quick else 500)
        stats = _ik_peers(tree, peers, n_peer, 0.02, path if placo else None)
        others = [p for p in stats if p != "dlsik"]
        best = min((stats[p][1] for p in others), default=float("nan"))
        for solver, (rate, median) in stats.items():
            ratio = f"{stats['dlsik'][1] / best:18.3f}" if solver == "dlsik" and others else ""
            print(f"{name:12s} {tree.dof:3d} {solver:8s} {100 * rate:12.2f}% {median * 1e3:12.3f} {ratio}")
        res.figures["peers"].append({"tree": name, "dof": tree.dof, "targets": n_peer,
                                     "solvers": {k: {"rate": r, "median_s": m} for k, (r, m) in stats.items()}})
        if others:
            res.check(f"{name}.ik_over_best_peer", stats["dlsik"][1] / best, better="lower", unit="time ratio",
                      what=f"{name}: dlsik's median solve_ik time with two hand targets / the best peer's (<= 0.3)")
    print("load average (1, 5, 15 min) at end: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    res.write(output_path(args, "trees"))


if __name__ == "__main__":
    main()
