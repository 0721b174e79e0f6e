"""First use in seconds: each step in a fresh process, with an empty numba cache and a warm one.

Usage: ``python benchmarks/coldstart.py [--quick]``

Every figure is the wall-clock time of a fresh Python process (``subprocess``), started with
``NUMBA_CACHE_DIR`` pointing at a temporary folder: an empty one ("cold": every kernel the
step uses is compiled) or one filled by ``dlsik warmup`` ("warm": kernels load from the
cache). Inside each process numba's compile events are recorded, so the table also says how
many kernels the step compiled (a command compiles only what it uses). Targets (issue 11):
``import dlsik`` <= 1 s cold and compiles nothing; the first ``solve_ik`` of a cold process
<= 10 s (issue 20: import + first solve_ik <= 5 s; the row of two solves shows the compilation
the first one, run interpreted, leaves to the second); a warm process's whole ``dlsik ik`` <= 1.5 s.

``--quick`` (``make bench-check``) runs the import and the first ``solve_ik`` cold, and the
warm rows on this environment's own cache (``dlsik warmup`` run beforehand) instead of a
fresh cache filled by a whole warmup.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np

from _common import add_output_args, output_path
from dlsik.bench.results import Results

RUN = """
import json, sys, time
t0 = time.perf_counter()
from numba.core import event
with event.install_recorder("numba:compile") as rec:
    t_import = time.perf_counter()
    import dlsik
    t_import = time.perf_counter() - t_import
    t_step = time.perf_counter()
{step}
    t_step = time.perf_counter() - t_step
compiled = len([1 for _, ev in rec.buffer if ev.is_start])
print(json.dumps({{"import": t_import, "step": t_step, "compiled": compiled}}), file=sys.__stdout__)
"""

STEPS = {
    "import dlsik": "    pass",
    "first solve_ik (UR5)": (
        "    robot = dlsik.load_robot('ur5')\n"
        "    import numpy as np\n"
        "    res = dlsik.solve_ik(robot, robot.fk(np.full(6, 0.3)))\n"
        "    assert res.success, res"),
    # the first solve of a process runs interpreted when the cache lacks its kernel: the second
    # one compiles it, so this row shows where the compilation went
    "two solve_ik (UR5)": (
        "    robot = dlsik.load_robot('ur5')\n"
        "    import numpy as np\n"
        "    for x in (0.3, -0.4):\n"
        "        res = dlsik.solve_ik(robot, robot.fk(np.full(6, x)))\n"
        "        assert res.success, res"),
    "dlsik ik ur5 (whole command)": (
        "    from dlsik.cli import main\n"
        "    import io, contextlib\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        main(['ik', 'ur5', '--xyz', '0.4', '0.1', '0.4', '--position-only'], standalone_mode=False)"),
    "dlsik robots (whole command)": (
        "    from dlsik.cli import main\n"
        "    import io, contextlib\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        main(['robots'], standalone_mode=False)"),
}


QUICK_COLD = ("import dlsik", "first solve_ik (UR5)", "two solve_ik (UR5)")


def _run(step: str, cache: str | None) -> dict[str, float]:
    """One fresh process running ``step`` with NUMBA_CACHE_DIR=cache (None: this environment's)."""
    env = dict(os.environ) if cache is None else dict(os.environ, NUMBA_CACHE_DIR=cache)
    t0 = time.perf_counter()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([sys.executable, "-c", RUN.format(step=step)], env=env, capture_output=True,
                         text=True, check=True, timeout=1200)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    res["process"] = wall
    res["cpu"] = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return res


def _machine() -> str:
    try:
        load = os.getloadavg()
    except OSError:
        load = (float("nan"),) * 3
    return (f"{platform.platform()}, {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
            f"load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; Python {platform.python_version()}, "
            f"numba {numba.__version__}, numpy {np.__version__}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="cold: import and first solve_ik only; warm: this environment's cache")
    add_output_args(parser)
    args = parser.parse_args()
    res = Results("coldstart", args.quick)
    print(f"machine: {_machine()}")
    rows = []
    for name, step in STEPS.items():
        if args.quick and name not in QUICK_COLD:
            continue
        with tempfile.TemporaryDirectory(prefix="dlsik-cold-") as cold:
            rows.append((name, "cold", _run(step, cold)))
    if args.quick:
        for name, step in STEPS.items():
            rows.append((name, "warm", _run(step, None)))
    else:
        with tempfile.TemporaryDirectory(prefix="dlsik-warm-") as warm:
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "dlsik.cli", "warmup", "--quiet"], check=True, timeout=3600,
                           env=dict(os.environ, NUMBA_CACHE_DIR=warm), capture_output=True)
            res.figures["warmup_s"] = time.perf_counter() - t0
            print(f"dlsik warmup into an empty cache: {res.figures['warmup_s']:.1f} s")
            for name, step in STEPS.items():
                rows.append((name, "warm", _run(step, warm)))
    print("(process: wall clock of the whole process; cpu: its user + system CPU time, which the load of")
    print(" other processes on the machine inflates less; import, step: wall clock inside the process;")
    print(" compiled: numba compile events, numba's own helper specialisations included)")
    print(f"{'step':32s} {'cache':5s} {'process [s]':>11s} {'cpu [s]':>8s} {'import [s]':>10s} {'step [s]':>9s} "
          f"{'compiled':>8s}")
    for name, cache, r in rows:
        print(f"{name:32s} {cache:5s} {r['process']:11.2f} {r['cpu']:8.2f} {r['import']:10.2f} {r['step']:9.2f} "
              f"{r['compiled']:8d}")
    print(f"machine at the end: {_machine()}")
    res.figures["rows"] = [{"step": name, "cache": cache, **r} for name, cache, r in rows]
    got = {(name, cache): r for name, cache, r in rows}
    res.check("cold_import_s", got["import dlsik", "cold"]["import"], better="lower", unit="s",
              what="import dlsik in a fresh process, empty cache (target <= 1 s)")
    res.check("cold_import_compiled", got["import dlsik", "cold"]["compiled"], better="lower", unit="kernels",
              what="kernels compiled by import dlsik (target 0)")
    res.check("cold_first_solve_ik_s", got["first solve_ik (UR5)", "cold"]["step"], better="lower", unit="s",
              what="first solve_ik in a fresh process, empty cache (target <= 10 s)")
    res.check("cold_two_solve_ik_s", got["two solve_ik (UR5)", "cold"]["step"], better="lower", unit="s",
              what="two solve_ik in a fresh process, empty cache: the second compiles what the first interpreted")
    res.check("warm_dlsik_ik_process_s", got["dlsik ik ur5 (whole command)", "warm"]["process"], better="lower",
              unit="s", what="whole dlsik ik process, warm cache (target <= 1.5 s)")
    res.write(output_path(args, "coldstart"))


if __name__ == "__main__":
    main()
