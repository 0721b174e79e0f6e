"""The benchmark tables of README.md and docs/benchmarks.md, rendered from the results JSON.

Each full benchmark run writes ``benchmarks/results/NAME.json`` (:mod:`dlsik.bench.results`).
A Markdown file marks where a table goes::

    <!-- bench:clik -->
    (anything: replaced)
    <!-- /bench:clik -->

and ``make bench-docs`` (``python -m dlsik.bench.render README.md docs/benchmarks.md``)
rewrites every marked region with the table of that benchmark's JSON, headed by the run's
date, machine, load and versions. ``--check`` rewrites nothing and exits 1 when a file differs
from what the JSON renders (a unit test does the same). The tables are a function of the JSON
alone: no benchmark runs here.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from dlsik.errors import InputError

__all__ = ["RENDERERS", "render", "render_text", "load_results", "main"]

_REGION = re.compile(r"(<!-- bench:([a-z_]+) -->\n)(.*?)(<!-- /bench:\2 -->)", re.DOTALL)


def _num(x: float, digits: int = 3) -> str:
    """``digits`` significant figures, no exponent for the sizes of these tables."""
    if x != x:  # NaN
        return "-"
    if x == 0:
        return "0"
    s = f"{x:#.{digits}g}"  # '#': keep trailing zeros (14.0, not 14)
    if "e" in s:
        s = f"{x:.0f}" if abs(x) >= 1 else f"{x:.{digits + 3}f}".rstrip("0")
    return s.rstrip(".")


def _ratio(x: float | None) -> str:
    return "-" if x is None or x != x else (f"{x:.2f}" if x < 10 else f"{x:.3g}")


def _provenance(data: dict[str, Any], dists: tuple[str, ...]) -> str:
    m, load, v = data["machine"], data["load"], data["versions"]
    vers = ", ".join(f"{d} {v[d]}" for d in dists if d in v)
    mode = " (quick mode)" if data.get("quick") else ""
    return (f"Run{mode} of {data['date'][:10]} on {m['cpu']}, {m['cpus']} CPUs, load average "
            f"{load['start'][0]:.1f} at the start and {load['end'][0]:.1f} at the end; Python {m['python']}, "
            f"{vers} (`benchmarks/results/{data['benchmark']}.json`, rendered by `make bench-docs`).")


def _skipped(data: dict[str, Any]) -> list[str]:
    return [f"Not run: {'; '.join(data['skipped'])}."] if data.get("skipped") else []


def _table(head: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head), *("| " + " | ".join(r) + " |" for r in rows)]


def _kinematics(data: dict[str, Any]) -> list[str]:
    f = data["figures"]
    rows = [[r["robot"].replace("panda", "Panda").replace("ur5", "UR5"), _num(r["dlsik_us"]), _num(r["out_us"]),
             _num(r["pin_us"]), _ratio(r["ratio"]), _ratio(r["out_ratio"])]
            for r in f["per_call"] if r["clock"] == "wall"]
    out = _table(["robot", "dlsik [µs]", "with `out=` [µs]", "Pinocchio [µs]", "ratio (target <= 0.6)",
                  "`out=` ratio"], rows)
    if f.get("batch"):
        out += ["", "Batched `robot.fk_jacobian(Q)`, wall clock on all cores: " + "; ".join(
            f"{b['robot'].replace('panda', 'Panda').replace('ur5', 'UR5')} {b['wall_per_s'] / 1e6:.2f} million "
            f"configurations/s (B = {b['B']:,})" for b in f["batch"]) + " (target: 2 million/s)."]
    return out


_INVERSE_ROWS = (  # (kind, path, variant, label, target, name the reference)
    ("solve", "outside the band", "DampedInverse() [InverseIteration(2)]",
     "`DampedInverse().solve` (two-value estimate, schedule, factorisation, solve), outside the band", "<= 0.5",
     True),
    ("solve", "inside the band", "DampedInverse() [InverseIteration(2)]", "the same, inside the band", "<= 0.5",
     False),
    ("solve", "inside the band", "filtered, InverseIteration(2)", "filtered mode, inside the band", None, False),
    ("update", "inside the band", "InverseIteration(2)", "`InverseIteration(2).update`", "<= 0.33", True),
    ("update", "inside the band", "IncrementalSVD", "`IncrementalSVD().update`", None, False),
)


def _inverse(data: dict[str, Any]) -> list[str]:
    f = data["figures"]
    rows = []
    for kind, path, variant, label, target, first in _INVERSE_ROWS:
        key = "variant" if kind == "solve" else "estimator"
        hit = [r for r in f[kind] if r["path"] == path and r[key] == variant]
        if not hit:
            continue
        r = hit[0]
        ref = "`np.linalg.solve`" if kind == "solve" else "`np.linalg.svd`, values only"
        rows.append([label, _num(r["us"]), _num(r["numpy_us"]) + (f" ({ref})" if first else ""),
                     _ratio(r["ratio"]) + (f" ({target})" if target else "")])
    out = _table(["measurement (IRb2000 Jacobians, 6x6)", "dlsik [µs]", "NumPy [µs]", "ratio (target)"], rows)
    acc = {(r["path"], r["estimator"]): r["max_err"] for r in f.get("accuracy", [])}
    cross = "s_5, s_6 crossing"
    if (cross, "InverseIteration(1)") in acc and (cross, "InverseIteration(2)") in acc:
        worst = max((e for (p, _), e in acc.items() if p != cross), default=float("nan"))
        out += ["", f"Estimator error against the exact SVD: where s5 and s6 cross (at 0.05, on a synthetic path) "
                f"the one-value estimate is off by {acc[cross, 'InverseIteration(1)']:.1e} and the two-value "
                f"estimate by {acc[cross, 'InverseIteration(2)']:.1e}; along the IRb2000 wrist and shoulder paths "
                f"every estimator stays within {worst:.1e}."]
    return out


_CLIK_LABELS = {"dlsik online": "dlsik, on-line two-value estimate", "dlsik exact": "dlsik, exact SVD",
                "pinocchio+numpy": "Pinocchio + NumPy, the same law and estimate",
                "pinocchio+numpy, no estimate": "Pinocchio + NumPy, without the estimate"}


def _clik(data: dict[str, Any]) -> list[str]:
    order = ("dlsik online", "dlsik exact", "pinocchio+numpy", "pinocchio+numpy, no estimate")
    by = {r["case"]: r for r in data["figures"].get("rows", [])}
    rows = [[_CLIK_LABELS[k], _num(by[k]["us"]), _ratio(by[k]["ratio"]), _num(by[k]["cpu_us"]),
             _ratio(by[k]["cpu_ratio"])] for k in order if k in by]
    return _table(["step", "µs (wall)", "ratio to Pinocchio + NumPy (target <= 0.5)", "µs (CPU)", "ratio (CPU)"],
                  rows)


_SERVO_PEERS = ("pink", "mink", "placo", "embodik")
_PEER_NAMES = {"pink": "pink", "mink": "mink", "placo": "placo", "embodik": "EmbodiK"}


def _servo(data: dict[str, Any]) -> list[str]:
    rows_in = data["figures"].get("rows", [])
    peers = [p for p in _SERVO_PEERS if any(p in r["peers"] for r in rows_in)]
    head = ["arm, line", "dlsik", *(_PEER_NAMES[p] for p in peers), *(f"dlsik / {_PEER_NAMES[p]}" for p in peers),
            "max error dlsik / best peer", "violations dlsik / peers"]
    rows = []
    for r in rows_in:
        P = r["peers"]
        d = P.get("dlsik")
        if d is None:
            continue
        others = [P[p] for p in peers if p in P]
        best = min((o["max_pos_err_mm"] for o in others), default=float("nan"))
        viol = sum(o["position_violations"] + o["speed_violations"] for o in others)
        arm = {"iiwa14": "iiwa14", "panda": "Panda"}.get(r["arm"], r["arm"])
        rows.append([f"{arm}, {r['line']} {r['what']}", f"{_num(d['median_us'])} µs",
                     *(f"{_num(P[p]['median_us'])} µs" if p in P else "-" for p in peers),
                     *(f"{d['median_us'] / P[p]['median_us']:.3f}" if p in P else "-" for p in peers),
                     f"{_num(d['max_pos_err_mm'], 2)} / {_num(best, 2)} mm",
                     f"{d['position_violations'] + d['speed_violations']} / {viol}"])
    out = _table(head, rows)
    cpp = data["figures"].get("cpp_versions")
    if cpp:
        out += ["", "placo and EmbodiK ran in their own environment (Pinocchio 3.8): " +
                ", ".join(f"{_PEER_NAMES[k]} {v}" for k, v in cpp.items()) + "."]
    return out


_ARMS = {"panda": "Panda", "ur5": "UR5", "irb140": "IRB 140", "so100 pose": "SO-100 (5 joints, pose)",
         "so100 position": "SO-100 (5 joints, position only)"}
_SOLVERS = {"dlsik": "**dlsik**", "rtb ik_LM": "rtb ik_LM (C++)", "TRAC-IK": "TRAC-IK",
            "pin Newton-DLS": "Newton-DLS on Pinocchio"}


def _ms(x: float) -> str:
    return f"{x:.3f}" if x < 1 else _num(x)


def _ik(data: dict[str, Any]) -> list[str]:
    f = data["figures"]
    rows = [[_ARMS.get(r["arm"], r["arm"]), _SOLVERS.get(r["solver"], r["solver"]), f"{r['success_in_time']:.1f}",
             _ms(r["median_ms"]), _ms(r["p95_ms"]), _ratio(r["ratio_to_reference"])] for r in f["rows"]]
    out = [f"{f['configs']} targets per arm.", "",
           *_table(["arm", "solver", "% in 5 ms", "median ms", "p95 ms", "median / ik_LM"], rows)]
    if f.get("batch"):
        b0 = f["batch"][0]
        out += ["", f"Batched IK (`solve_ik_batch`, {b0['count']:,} targets, {b0['threads']} threads, best of 3): "
                + ", ".join(f"{round(b['solves_per_second'], -3):,.0f} solves/s on the {_ARMS.get(b['arm'], b['arm'])}"
                            f" ({b['success']:.1f} % success)" for b in f["batch"]) + "."]
    return out


_DISTS = {
    "kinematics": ("numpy", "numba", "pin"), "inverse": ("numpy", "numba"), "clik": ("numpy", "numba", "pin"),
    "servo": ("numpy", "numba", "pin", "pin-pink", "mink", "mujoco", "daqp"),
    "ik": ("numpy", "numba", "pin", "roboticstoolbox-python", "pytracik"),
}
RENDERERS: dict[str, Callable[[dict[str, Any]], list[str]]] = {
    "kinematics": _kinematics, "inverse": _inverse, "clik": _clik, "servo": _servo, "ik": _ik,
}


def render(name: str, data: dict[str, Any]) -> str:
    """The Markdown of benchmark ``name``'s region (ends with a newline)."""
    if name not in RENDERERS:
        raise InputError(f"bench region {name!r}: no table for it; expected one of {sorted(RENDERERS)}")
    lines = [_provenance(data, _DISTS[name]), *_skipped(data), "", *RENDERERS[name](data)]
    return "\n".join(lines) + "\n"


def render_text(text: str, results: dict[str, dict[str, Any]]) -> str:
    """``text`` with every ``<!-- bench:NAME -->`` region rewritten from ``results[NAME]``."""

    def sub(m: re.Match[str]) -> str:
        name = m.group(2)
        if name not in results:
            raise InputError(f"bench region {name!r}: no results for it; expected one of {sorted(results)} "
                             f"(benchmarks/results/{name}.json)")
        return m.group(1) + render(name, results[name]) + m.group(4)

    return _REGION.sub(sub, text)


def load_results(folder: str | Path) -> dict[str, dict[str, Any]]:
    """{benchmark: its JSON} of every ``*.json`` in ``folder``."""
    return {p.stem: json.loads(p.read_text()) for p in sorted(Path(folder).glob("*.json"))}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m dlsik.bench.render", description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", default=["README.md", "docs/benchmarks.md"])
    ap.add_argument("--results", default="benchmarks/results", help="folder of the results JSON")
    ap.add_argument("--check", action="store_true", help="rewrite nothing; exit 1 when a file would change")
    a = ap.parse_args(argv)
    results = load_results(a.results)
    stale = []
    for f in a.files:
        path = Path(f)
        old = path.read_text()
        new = render_text(old, results)
        if new != old:
            stale.append(f)
            if not a.check:
                path.write_text(new)
    verb = "differ from the results (run make bench-docs)" if a.check else "rewritten"
    print(f"{', '.join(stale)}: {verb}" if stale else "the tables are up to date with the results")
    return 1 if a.check and stale else 0


if __name__ == "__main__":
    sys.exit(main())
