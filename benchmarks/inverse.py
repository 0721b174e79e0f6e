"""The damped solve and the sigma estimators against NumPy, side by side as ratios.

Usage: ``python benchmarks/inverse.py [--quick]``

- one ``DampedInverse.solve(J, v)`` on a 6x6 (estimator update + schedule + Cholesky + two
  triangular solves, one compiled call) against ``np.linalg.solve(J, v)`` on the same matrix
  called from Python; target (issue 3): ratio <= 0.5;
- one estimator ``update(J)`` against ``np.linalg.svd(J, compute_uv=False)``; target <= 1/3;
- the estimators' largest error against the exact SVD and their re-seed counts along IRb2000
  paths through the wrist and the shoulder singularities and through a crossing of s_5, s_6.

Each figure is the minimum over repeats of the mean over a loop of calls, the calls going
back and forth along a smooth path of 50 IRb2000 Jacobians (so the estimators do real work);
times are the thread's CPU time (``time.thread_time``), the minimum over repeats; each ratio is
the median over repeats of (case / reference) timed back to back, so both sides of a ratio
see the same load from other processes on the shared vCPUs.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Callable

import numba
import numpy as np

import dlsik
from _common import add_output_args, output_path
from dlsik.bench.results import Results
from dlsik.damping import Constant, SigmaBand
from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration


def _mean_call(fn: Callable[[np.ndarray, np.ndarray], object], mats: list[np.ndarray], v: np.ndarray,
               loops: int) -> float:
    t0 = time.thread_time()
    for _ in range(loops):
        for J in mats:
            fn(J, v)
    return (time.thread_time() - t0) / (loops * len(mats))


def _interleaved(cases: dict[str, Callable], mats: list[np.ndarray], v: np.ndarray, loops: int,
                 repeats: int, ref: str) -> dict[str, tuple[float, float]]:
    """{name: (best time, median of the per-repeat ratios to ``ref``)}.

    In every repeat each case is timed right after the reference, so each ratio compares
    two measurements taken under the same load; the median of those ratios is reported.
    """
    best = {name: np.inf for name in cases}
    ratios: dict[str, list[float]] = {name: [] for name in cases}
    for fn in cases.values():  # warm-up (compilation, caches)
        _mean_call(fn, mats[:5], v, 1)
    for _ in range(repeats):
        for name, fn in cases.items():
            if name == ref:
                continue
            t_ref = _mean_call(cases[ref], mats, v, loops)
            t = _mean_call(fn, mats, v, loops)
            best[ref] = min(best[ref], t_ref)
            best[name] = min(best[name], t)
            ratios[name].append(t / t_ref)
    return {name: (best[name], float(np.median(ratios[name])) if ratios[name] else 1.0) for name in cases}


def _path(q_of_t: Callable[[float], list[float]], steps: int, *, back: bool = False) -> list[np.ndarray]:
    """Jacobians along q(t), t from 1 to -1 (and back again when ``back``: no jump on repeat)."""
    robot = dlsik.load_robot("irb2000")
    mats = [np.ascontiguousarray(robot.jacobian(np.array(q_of_t(t)))) for t in np.linspace(1, -1, steps)]
    return mats + mats[::-1] if back else mats


def _speed(quick: bool) -> dict[str, list[dict]]:
    loops, repeats = (20, 5) if quick else (100, 9)
    v = np.array([0.1, -0.2, 0.05, 0.3, 0.1, -0.1])
    paths = {
        "outside the band": _path(lambda t: [0.2, 0.3, 0.1, 0.4, 0.8 + 0.1 * t, 0.1], 50, back=True),
        "inside the band": _path(lambda t: [0.2, 0.3, 0.1, 0.4, 0.02 * t, 0.1], 50, back=True),
    }
    out: dict[str, list[dict]] = {"solve": [], "update": []}
    print("\n## One damped solve on a 6x6 against np.linalg.solve on the same matrix [us per call]\n")
    print(f"{'path':<18} {'variant':<34} {'dlsik':>8} {'numpy':>8} {'ratio':>7}  (ratio: median)")
    for label, mats in paths.items():
        cases: dict[str, Callable] = {"np.linalg.solve": np.linalg.solve}
        variants = {
            "DampedInverse() [InverseIteration(2)]": dlsik.DampedInverse(),
            "InverseIteration(1)": dlsik.DampedInverse(estimator=InverseIteration(1)),
            "IncrementalSVD": dlsik.DampedInverse(estimator=IncrementalSVD()),
            "ExactSVD": dlsik.DampedInverse(estimator=ExactSVD()),
            "filtered, InverseIteration(2)": dlsik.DampedInverse(mode="filtered"),
            "Constant(0.01), InverseIteration(2)": dlsik.DampedInverse(Constant(0.01)),
        }
        cases.update({name: inv.solve for name, inv in variants.items()})
        res = _interleaved(cases, mats, v, loops, repeats, "np.linalg.solve")
        ref = res.pop("np.linalg.solve")[0]
        for name, (t, ratio) in res.items():
            print(f"{label:<18} {name:<34} {t * 1e6:8.2f} {ref * 1e6:8.2f} {ratio:7.2f}")
            out["solve"].append({"path": label, "variant": name, "us": t * 1e6, "numpy_us": ref * 1e6,
                                 "ratio": ratio})
        paths_used = {name: inv.last_path for name, inv in variants.items()}
        print(f"{'':<18} (last factorisation path: {paths_used['DampedInverse() [InverseIteration(2)]']})")
    print("\n## One estimator update against np.linalg.svd(J, compute_uv=False) [us per call]\n")
    print(f"{'path':<18} {'estimator':<34} {'dlsik':>8} {'numpy':>8} {'ratio':>7}")
    for label, mats in paths.items():
        ests = {"InverseIteration(1)": InverseIteration(1), "InverseIteration(2)": InverseIteration(2),
                "IncrementalSVD": IncrementalSVD()}
        cases = {"svd": lambda J, v: np.linalg.svd(J, compute_uv=False)}
        for name, est in ests.items():
            est.reset(mats[0])
            cases[name] = lambda J, v, est=est: est.update(J)
        res = _interleaved(cases, mats, v, loops, repeats, "svd")
        ref = res.pop("svd")[0]
        for name, (t, ratio) in res.items():
            print(f"{label:<18} {name:<34} {t * 1e6:8.2f} {ref * 1e6:8.2f} {ratio:7.2f}")
            out["update"].append({"path": label, "estimator": name, "us": t * 1e6, "numpy_us": ref * 1e6,
                                  "ratio": ratio})
    return out


def _crossing(steps: int) -> list[np.ndarray]:
    """U(t) diag(2, 1.5, 1, 0.7, 0.05 + 0.03 t, 0.05 - 0.03 t) V(t)^T, U and V turning slowly."""
    rng = np.random.default_rng(1)
    U0, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    V0, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    Su = rng.standard_normal((6, 6))
    Sv = rng.standard_normal((6, 6))
    Su, Sv = Su - Su.T, Sv - Sv.T

    def turn(S: np.ndarray, angle: float) -> np.ndarray:
        w, X = np.linalg.eig(S)
        return np.real(X @ np.diag(np.exp(angle * w)) @ np.linalg.inv(X))

    mats = []
    for t in np.linspace(-1.0, 1.0, steps):
        s = np.array([2.0, 1.5, 1.0, 0.7, 0.05 + 0.03 * t, 0.05 - 0.03 * t])
        mats.append(np.ascontiguousarray((U0 @ turn(Su, 0.05 * t) * s) @ (V0 @ turn(Sv, 0.05 * t)).T))
    return mats


def _accuracy(quick: bool) -> list[dict]:
    steps = 601 if quick else 2001
    paths = {
        "wrist (q5 through 0)": lambda t: [0.2, 0.3, 0.1, 0.4, 0.3 * t, 0.1],
        "shoulder (r through 0)": lambda t: [0.1, -0.6, -0.3393 + 0.15 * t, 0.3, 0.5, 0.2],
        "wrist + shoulder": lambda t: [0.1, -0.6, -0.3393 + 0.1 * t, 0.3, 0.05 * t, 0.2],
    }
    print(f"\n## Estimator error against the exact SVD along IRb2000 paths ({steps} steps)")
    print("## and along U(t) diag(s(t)) V(t)^T with s_5, s_6 crossing at 0.05 (turning slowly)\n")
    print(f"{'path':<24} {'estimator':<22} {'max |err|':>10} {'max |err|/s_1':>14} {'re-seeds':>9}")
    named = {label: _path(q_of_t, steps) for label, q_of_t in paths.items()}
    named["s_5, s_6 crossing"] = _crossing(steps)
    out = []
    for label, mats in named.items():
        exact = [np.sort(np.linalg.svd(J, compute_uv=False)) for J in mats]
        s1 = max(e[-1] for e in exact)
        for name, est in (("IncrementalSVD", IncrementalSVD()), ("InverseIteration(1)", InverseIteration(1)),
                          ("InverseIteration(2)", InverseIteration(2))):
            est.reset(mats[0])
            err = max(float(np.max(np.abs(est.update(J) - e[: (1 if name.endswith("(1)") else 2)])))
                      if name.startswith("Inverse") else float(np.max(np.abs(est.update(J) - e)))
                      for J, e in zip(mats[1:], exact[1:], strict=True))
            print(f"{label:<24} {name:<22} {err:10.2e} {err / s1:14.2e} {est.reseeds:9d}")
            out.append({"path": label, "estimator": name, "max_err": err, "max_rel_err": err / s1,
                        "reseeds": est.reseeds})
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer loops and repeats")
    add_output_args(parser)
    args = parser.parse_args()
    res = Results("inverse", args.quick)
    print("# dlsik inverse-layer benchmark\n")
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs; python {platform.python_version()}, numpy {np.__version__}, "
          f"numba {numba.__version__}, dlsik {dlsik.__version__}")
    speed = _speed(args.quick)
    res.figures = {**speed, "accuracy": _accuracy(args.quick)}
    band = SigmaBand(0.04, 0.04)
    print(f"\nschedule: {band} (worst-case gain {band.max_gain:.2f})")
    short = {"outside the band": "outside", "inside the band": "inside"}
    for row in speed["solve"]:
        if row["variant"] in ("DampedInverse() [InverseIteration(2)]", "filtered, InverseIteration(2)"):
            kind = "default" if row["variant"].startswith("DampedInverse") else "filtered"
            res.check(f"solve_{kind}_{short[row['path']]}_over_numpy", row["ratio"], better="lower",
                      unit="time ratio", peer="np.linalg.solve",
                      what=f"DampedInverse.solve ({row['variant']}), {row['path']} / np.linalg.solve (target <= 0.5)")
    for row in speed["update"]:
        if row["estimator"] in ("InverseIteration(2)", "IncrementalSVD"):
            kind = "ii2" if row["estimator"].startswith("Inverse") else "incremental"
            res.check(f"update_{kind}_{short[row['path']]}_over_svd", row["ratio"], better="lower",
                      unit="time ratio", peer="np.linalg.svd",
                      what=f"{row['estimator']}.update, {row['path']} / np.linalg.svd values only")
    for row in res.figures["accuracy"]:
        if row["path"] == "s_5, s_6 crossing" and row["estimator"] == "InverseIteration(2)":
            res.check("ii2_crossing_max_err", row["max_err"], better="lower", unit="abs error",
                      what="InverseIteration(2) largest error against the SVD where s_5, s_6 cross")
    res.write(output_path(args, "inverse"))


if __name__ == "__main__":
    main()
