"""``make bench-check``: every benchmark in its quick mode, each checked number against its floor.

Usage: ``python benchmarks/check.py [--only NAME,...] [--skip NAME,...] [--update-floors] [--list]``

Each benchmark of ``benchmarks/`` runs once, in its own process, with ``--quick --json FILE``,
one after another (they share the cores); the checks it writes (``dlsik.bench.results``) are
compared with ``benchmarks/floors.toml``. A check is a time or a time ratio (ours / the
peer's: **lower is better**), or a rate or a success share (**higher is better**); each floor
has a noise band, a fraction of the floor:

- lower is better: the check fails when value > floor x (1 + band);
- higher is better: the check fails when value < floor x (1 - band).

A floor with band 0 (violations, kernels compiled by ``import dlsik``) allows nothing above it.
Peers that are not installed are skipped by the benchmark and said so here; their floors are
reported as not measured, which is no failure. The exit code is 1 when a check is worse than
its floor by more than its band or a benchmark failed, else 0.

``--update-floors`` writes this run's values as the new floors (the machine, date and load of
this run recorded with each; bands kept, or the defaults below for new checks). A change that
moves a floor says so in its commit.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
FLOORS = HERE / "floors.toml"
# name: (script and its quick options, seconds it may take before it is stopped: a safety net
# far above a quick run's time, for a machine loaded by other jobs)
BENCHMARKS: dict[str, tuple[list[str], float]] = {
    "clik": (["clik.py", "--quick"], 900),
    "collision": (["collision.py", "--quick"], 900),
    "coldstart": (["coldstart.py", "--quick"], 1800),
    "ik": (["ik.py", "--quick"], 1800),
    "inverse": (["inverse.py", "--quick"], 900),
    "kernel_args": (["kernel_args.py", "--quick"], 600),
    "kinematics": (["kinematics.py", "--quick"], 900),
    "reach": (["reach.py", "--quick"], 1800),
    "servo": (["servo.py", "--quick"], 900),
    "tree_servo": (["tree_servo.py", "--quick"], 900),
    "trees": (["trees.py", "--quick"], 900),
    "urdf_load": (["urdf_load.py", "--quick"], 600),
    "views": (["views.py", "--quick"], 3600),
}
# default bands of new floors, by unit: generous, the machine is shared (a time ratio may double,
# an absolute time or a rate, which other jobs move more, be 4x worse before a check fails)
DEFAULT_BAND = {"time ratio": 1.0, "s": 3.0, "%": 0.05, "solves/s": 0.75, "configurations/s": 0.75, "MB": 0.3,
                "kernels": 0.0, "steps": 0.0, "abs error": 10.0}


def run_one(name: str, out: Path, log: Path) -> tuple[dict[str, Any] | None, float, str]:
    """Run one benchmark quick; (its results or None, seconds, error text)."""
    script, timeout = BENCHMARKS[name]
    cmd = [sys.executable, str(HERE / script[0]), *script[1:], "--json", str(out)]
    t0 = time.perf_counter()
    with log.open("w") as f:
        try:
            done = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, timeout=timeout, cwd=HERE.parent)
        except subprocess.TimeoutExpired:
            return None, time.perf_counter() - t0, f"stopped after {timeout:g} s (log: {log})"
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        tail = log.read_text().strip().splitlines()[-5:]
        return None, seconds, f"exit {done.returncode} (log: {log}):\n      " + "\n      ".join(tail)
    return json.loads(out.read_text()), seconds, ""


def limit(floor: dict[str, Any]) -> float:
    """The worst value that still passes."""
    f, band = float(floor["floor"]), float(floor["band"])
    return f * (1 + band) if floor["better"] == "lower" else f * (1 - band)


def verdict(value: float, floor: dict[str, Any]) -> str:
    """"ok", "WORSE" (beyond the band) or "better" (past the floor by more than the band)."""
    lim, f, band = limit(floor), float(floor["floor"]), float(floor["band"])
    if floor["better"] == "lower":
        if value > lim:
            return "WORSE"
        return "better" if f > 0 and value < f * (1 - min(band, 0.9)) else "ok"
    if value < lim:
        return "WORSE"
    return "better" if value > f * (1 + band) else "ok"


def _fmt(x: float) -> str:
    if x == 0 or not math.isfinite(x):
        return f"{x:g}"
    return f"{x:.3g}" if abs(x) < 1e4 else f"{x:,.0f}"


def report(results: dict[str, dict[str, Any] | None], floors: dict[str, Any], errors: dict[str, str]) -> int:
    """Print every check against its floor; the number of failures."""
    failures = 0
    for name, res in results.items():
        print(f"\n{name}" + (f"  (load at the start {res['load']['start'][0]:.1f})" if res else ""))
        if res is None:
            print(f"  FAILED: {errors[name]}")
            failures += 1
            continue
        for why in res.get("skipped", []):
            print(f"  skipped: {why}")
        ours = floors.get(name, {})
        for key, c in res["checks"].items():
            arrow = "lower is better" if c["better"] == "lower" else "higher is better"
            head = f"  {key:40s} {_fmt(c['value']):>10s} {c['unit']:<17s}"
            fl = ours.get(key)
            if fl is None:
                print(f"{head} no floor yet ({arrow})")
                continue
            v = verdict(c["value"], fl)
            failures += v == "WORSE"
            sign = "<=" if fl["better"] == "lower" else ">="
            print(f"{head} floor {_fmt(fl['floor']):>9s}, band {fl['band']:.0%}: must be {sign} "
                  f"{_fmt(limit(fl))} ({arrow})  {v}")
        for key in ours:
            if key not in res["checks"]:
                print(f"  {key:40s} {'-':>10s} not measured in this run (floor {_fmt(ours[key]['floor'])}; "
                      f"see skipped above)")
    return failures


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    return json.dumps(str(v))  # a TOML basic string is a JSON string


HEADER = """\
# The floors of `make bench-check` (benchmarks/check.py): per benchmark, per check, the floor
# value, its noise band (a fraction of the floor), which way is better, the unit, the peer, and
# the machine, date and load of the run the floor was set from.
#   better = "lower"  (times, time ratios ours / the peer's): fails when value > floor * (1 + band)
#   better = "higher" (rates, success %):                      fails when value < floor * (1 - band)
# Written by `python benchmarks/check.py --update-floors`; a change that moves a floor says so
# in its commit.
"""


def write_floors(results: dict[str, dict[str, Any] | None], floors: dict[str, Any], note: str) -> None:
    """Write every measured check of this run as its new floor (bands kept where set)."""
    lines = [HEADER]
    names = list(dict.fromkeys([*floors, *results]))
    for name in names:
        res = results.get(name)
        old = floors.get(name, {})
        keys = list(dict.fromkeys([*old, *(res["checks"] if res else {})]))
        for key in keys:
            if res is not None and key in res["checks"]:
                c = res["checks"][key]
                m = res["machine"]
                entry = {
                    "floor": float(c["value"]),
                    "band": float(old.get(key, {}).get("band", DEFAULT_BAND.get(c["unit"], 0.5))),
                    "better": c["better"], "unit": c["unit"], "peer": c.get("peer") or "",
                    "what": c["what"],
                    "machine": f"{m['cpu']}, {m['cpus']} CPUs, {m['platform']}, Python {m['python']}",
                    "date": res["date"][:10],
                    "load": "%.2f %.2f %.2f at the start of the run" % tuple(res["load"]["start"]),
                    "note": note,
                }
            else:
                entry = old[key]
            lines.append(f'[{name}."{key}"]')
            lines += [f"{k} = {_toml_value(v)}" for k, v in entry.items()]
            lines.append("")
    FLOORS.write_text("\n".join(lines))
    print(f"\nfloors written: {FLOORS}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="comma-separated benchmarks to run (default: all)")
    ap.add_argument("--skip", default="", help="comma-separated benchmarks not to run")
    ap.add_argument("--update-floors", action="store_true", help="write this run's values as the floors")
    ap.add_argument("--note", default="", help="with --update-floors: a note stored with each new floor")
    ap.add_argument("--list", action="store_true", help="list the benchmarks and exit")
    a = ap.parse_args()
    if a.list:
        print("\n".join(f"{k}: python benchmarks/{' '.join(v[0])}" for k, v in BENCHMARKS.items()))
        return
    only = [x for x in a.only.split(",") if x]
    unknown = [x for x in only + a.skip.split(",") if x and x not in BENCHMARKS]
    if unknown:
        raise SystemExit(f"--only/--skip: unknown benchmarks {unknown}; choose from {list(BENCHMARKS)}")
    names = [n for n in BENCHMARKS if (not only or n in only) and n not in a.skip.split(",")]
    floors = tomllib.loads(FLOORS.read_text()) if FLOORS.is_file() else {}
    os.environ.setdefault("DLSIK_COMPILE_NOTICE", "0")
    t0 = time.perf_counter()
    results: dict[str, dict[str, Any] | None] = {}
    errors: dict[str, str] = {}
    logs = Path(tempfile.mkdtemp(prefix="dlsik-bench-check-"))
    print(f"bench-check: {len(names)} benchmarks, quick mode, one after another (logs: {logs})")
    for name in names:
        res, seconds, err = run_one(name, logs / f"{name}.json", logs / f"{name}.log")
        results[name], errors[name] = res, err
        print(f"  {name:12s} {seconds:6.1f} s" + ("" if res else "  FAILED"), flush=True)
    failures = report(results, floors, errors)
    total = time.perf_counter() - t0
    print(f"\nbench-check: {total:.0f} s, " + (f"{failures} check(s) worse than their floor or failed"
                                               if failures else "every check within its floor's band"))
    if a.update_floors:
        write_floors(results, floors, a.note)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
