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

__all__ = ["RENDERERS", "load_results", "main", "render", "render_text"]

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
        out += ["", (f"Estimator error against the exact SVD: where s5 and s6 cross (at 0.05, on a synthetic path) "
                f"the one-value estimate is off by {acc[cross, 'InverseIteration(1)']:.1e} and the two-value "
                f"estimate by {acc[cross, 'InverseIteration(2)']:.1e}; along the IRb2000 wrist and shoulder paths "
                f"every estimator stays within {worst:.1e}.")]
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
    arms = {"iiwa14": "iiwa14", "panda": "Panda"}
    rows = [(f"{arms.get(r['arm'], r['arm'])}, {r['line']} {r['what']}", r["peers"]) for r in rows_in]
    return [*_line_table(rows, peers, "arm, line"), *_cpp_note(data)]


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


_TREES = {"dual_panda": "dual Panda (test URDF)", "talos_upper": "TALOS upper body", "baxter": "Baxter",
          "frankie": "Frankie (mobile base)"}


def _tree_name(key: str) -> str:
    return _TREES.get(key, key)


def _trees(data: dict[str, Any]) -> list[str]:
    f = data["figures"]
    rows = [[_tree_name(r["tree"]), str(r["dof"]), f"{_num(r['fk_jacobian_us'])} µs", f"{_num(r['two_chains_us'])} µs",
             _ratio(r["fk_jacobian_us"] / r["two_chains_us"]), f"{100 * r['rate']:.2f}", _ms(r["median"] * 1e3),
             _ms(r["p99"] * 1e3), _num(r["first"] * 1e3), f"{100 * r['rate_cpu']:.2f}"] for r in f["rows"]]
    out = []
    if rows:
        out += [(f"`solve_ik` with two hand targets, {f['targets']:,} reachable pose pairs per tree, 20 ms budget; "
                "wall clock around each call, every call counted (the process's first solve, which loads the "
                "compiled kernels, included: \"first\"); \"CPU\": solved within 20 ms of the solving thread's "
                "CPU time."), "",
                *_table(["tree", "joints", "fk_jacobian, 2 tips", "2 chains' calls", "ratio", "% in 20 ms (wall)",
                         "median ms", "p99 ms", "first ms", "% in 20 ms (CPU)"], rows)]
    peer_rows = []
    for r in f.get("peers", []):
        S = r["solvers"]
        best = min((v["median_s"] for k, v in S.items() if k != "dlsik"), default=float("nan"))
        for k, v in S.items():
            ratio = _ratio(v["median_s"] / best) if k == "dlsik" else ""
            peer_rows.append([_tree_name(r["tree"]), "**dlsik**" if k == "dlsik" else k, f"{100 * v['rate']:.1f}",
                              _ms(v["median_s"] * 1e3), ratio])
    if peer_rows:
        n = f["peers"][0]["targets"]
        out += (["", (f"Against the peers that take several frame targets ({n} targets per tree, the same 20 ms "
                 "budget, taking turns):"), ""] if out else [])
        out += _table(["tree", "solver", "% in 20 ms", "median ms", "dlsik / best peer"], peer_rows)
    return out


def _line_table(rows_in: list[tuple[str, dict[str, Any]]], peers: list[str], first: str) -> list[str]:
    """The servo steps' table: a row per (label, {solver: figures}), dlsik against ``peers``."""
    head = [first, "dlsik", *(_PEER_NAMES[p] for p in peers), *(f"dlsik / {_PEER_NAMES[p]}" for p in peers),
            "max error dlsik / best peer", "violations dlsik / peers"]
    rows = []
    for label, P in rows_in:
        d = P.get("dlsik")
        if d is None:
            continue
        others = [P[p] for p in peers if p in P]
        best = min((o["max_pos_err_mm"] for o in others), default=float("nan"))
        viol = sum(o["position_violations"] + o["speed_violations"] for o in others)
        rows.append([label, f"{_num(d['median_us'])} µs",
                     *(f"{_num(P[p]['median_us'])} µs" if p in P else "-" for p in peers),
                     *(f"{d['median_us'] / P[p]['median_us']:.3f}" if p in P else "-" for p in peers),
                     f"{_num(d['max_pos_err_mm'], 2)} / {_num(best, 2)} mm",
                     f"{d['position_violations'] + d['speed_violations']} / {viol}"])
    return _table(head, rows)


def _cpp_note(data: dict[str, Any]) -> list[str]:
    cpp = data["figures"].get("cpp_versions")
    if not cpp:
        return []
    return ["", "placo and EmbodiK ran in their own environment (Pinocchio 3.8): " +
            ", ".join(f"{_PEER_NAMES[k]} {v}" for k, v in cpp.items()) + "."]


def _tree_servo(data: dict[str, Any]) -> list[str]:
    f = data["figures"]
    keys = [k for k, v in f.items() if isinstance(v, dict) and "dlsik" in v]
    peers = [p for p in _SERVO_PEERS if any(p in f[k] for k in keys)]

    def label(key: str) -> str:
        case, _, line = key.rpartition(".")
        return f"{_tree_name(case or 'dual_panda')}, {line}"

    return [*_line_table([(label(k), f[k]) for k in keys], peers, "robot, line"), *_cpp_note(data)]


def _collision(data: dict[str, Any]) -> list[str]:
    f = data["figures"]
    names = {"dlsik": "**dlsik**", "dlsik_free": "dlsik without collision", **_PEER_NAMES}
    rows = []
    for arm, A in f["arms"].items():
        d = A.get("dlsik")
        for k in ("dlsik", "dlsik_free", *_SERVO_PEERS):
            if k not in A:
                continue
            r = A[k]
            ratio = "" if k == "dlsik" or d is None else f"{d['median_us'] / r['median_us']:.3f}"
            rows.append([_ARMS.get(arm, arm), names[k], f"{_num(r['median_us'])} µs", ratio,
                         _num(r["min_distance_mm"]), str(r["penetrations"]), _num(r["free_error_mm"], 2),
                         _num(r["max_error_mm"]), str(r["position_violations"] + r["speed_violations"])])
    head = ["arm", "solver", "per step", "dlsik / it", "min distance mm", "samples below", "error, free part mm",
            "error, whole line mm", "limit violations"]
    out = [(f"min_distance {f['min_distance'] * 1e3:g} mm, influence {f['influence'] * 1e3:g} mm; \"samples below\": "
           "below min_distance - 1e-5 m by dlsik's model (the same shapes for every solver); \"free part\": the "
           "first quarter of the line, away from the ball."), "", *_table(head, rows)]
    mesh = [(arm, A["pinocchio_mesh_distances"]) for arm, A in f["arms"].items() if "pinocchio_mesh_distances" in A]
    if mesh:
        out += ["", "One `pinocchio.computeDistances` on the URDF's own meshes, per configuration: " + ", ".join(
            f"{_ARMS.get(a, a)} {_num(m['all']['median_us'])} µs ({m['all']['pairs']} "
            "pairs)" for a, m in mesh) + "."]
    return [*out, *_cpp_note(data)]


_DISTS = {
    "kinematics": ("numpy", "numba", "pin"), "inverse": ("numpy", "numba"), "clik": ("numpy", "numba", "pin"),
    "servo": ("numpy", "numba", "pin", "pin-pink", "mink", "mujoco", "daqp"),
    "ik": ("numpy", "numba", "pin", "roboticstoolbox-python", "pytracik"),
    "trees": ("numpy", "numba", "pin", "pin-pink", "mink", "daqp"),
    "tree_servo": ("numpy", "numba", "pin", "pin-pink", "mink", "mujoco", "daqp"),
    "collision": ("numpy", "numba", "pin", "coal", "pin-pink", "mink", "mujoco", "daqp"),
}
RENDERERS: dict[str, Callable[[dict[str, Any]], list[str]]] = {
    "kinematics": _kinematics, "inverse": _inverse, "clik": _clik, "servo": _servo, "ik": _ik,
    "trees": _trees, "tree_servo": _tree_servo, "collision": _collision,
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
