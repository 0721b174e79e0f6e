"""The sweeps of the reproduction: constant damping, (eps, lam_max), feedback gain, sample time,
the velocity bound and the miss distance.

Every point is one closed-loop run without limits (:func:`dlsik.experiments.runner.run_track`)
summarised by its peak joint speed ratio (to the limits) and its errors. The band-law points
run on the two-value on-line estimate.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from dlsik.experiments.methods import Parameters, get_run
from dlsik.experiments.metrics import run_metrics
from dlsik.experiments.scenarios import SCENARIOS, Scenario, build_scenario

__all__ = ["run_sweeps", "sweep_grid", "SWEEP_SCENARIOS", "KEYS"]

SWEEP_SCENARIOS: tuple[str, ...] = ("wrist", "shoulder")
KEYS = (
    "peak_joint_speed_ratio",
    "peak_position_error",
    "peak_orientation_error",
    "rms_position_error_outside_band",
    "rms_orientation_error_outside_band",
    "final_position_error",
    "final_orientation_error",
    "time_in_band",
    "damped_fraction",
)


def sweep_grid(quick: bool) -> dict[str, tuple[float, ...]]:
    """The swept values: lam (constant), eps_band, lam_max, gain [1/s], dt [s], qd_max [-], miss scale."""
    lams = tuple(float(x) for x in np.geomspace(1e-3, 0.3, 9))
    if quick:
        return {
            "lam": lams,
            "eps_band": (0.02, 0.08),
            "lam_max": (0.01, 0.04),
            "gain": (25.0, 400.0),
            "dt": (1e-3, 4e-3),
            "qd_max": (0.5, 1.0),
            "miss_scale": (2.0,),
            "kt": (0.1,),
        }
    return {
        "lam": lams,
        "eps_band": (0.01, 0.02, 0.04, 0.08, 0.16),
        "lam_max": (0.005, 0.01, 0.02, 0.04, 0.08, 0.16),
        "gain": (25.0, 50.0, 100.0, 200.0, 400.0),
        "dt": (5e-4, 1e-3, 2e-3, 4e-3, 8e-3, 1.6e-2),
        "qd_max": (0.25, 0.5, 1.0, 2.0, 4.0),
        "miss_scale": (0.25, 0.5, 1.0, 2.0, 4.0),
        "kt": (0.1,),
    }


def _point(
    sc: Scenario, inverse_name: str, p: Parameters, progress: Any, lam: float | None = None
) -> dict[str, float]:
    from dlsik import damping
    from dlsik.experiments.runner import _ticker, run_track
    from dlsik.inverse import DampedInverse
    from dlsik.singular import ExactSVD

    if lam is not None:
        inverse = DampedInverse(schedule=damping.Constant(lam), estimator=ExactSVD())
        exact = True
    else:
        run = get_run(inverse_name)
        inverse, exact = run.method.build(p, sc), run.exact_estimator
    rec = run_track(sc, inverse, p, feedback=True, limited=False, progress=_ticker(progress))
    met = run_metrics(rec, p.eps_band, p.settle_time, exact_estimator=exact)
    return {key: met[key] for key in KEYS}


def sweep_samples(scenarios: Mapping[str, Scenario], quick: bool, p: Parameters) -> int:
    """Samples of all sweep runs (for a progress bar's total)."""
    g = sweep_grid(quick)
    total = 0
    for name, sc in scenarios.items():
        n = sc.trajectory.duration / p.dt + 1
        if name in SCENARIOS:
            total += int((len(g["lam"]) + len(g["gain"]) + len(g["miss_scale"])) * n)
        if name in SWEEP_SCENARIOS:
            total += int((len(g["eps_band"]) * len(g["lam_max"]) + len(g["qd_max"])) * n)
            total += int(sum(sc.trajectory.duration / dt + 1 for dt in g["dt"]) * (1 + len(g["kt"])))
    return total


def _per_scenario(
    sc: Scenario, g: dict[str, tuple[float, ...]], p: Parameters, progress: Any
) -> dict[str, Any]:
    out: dict[str, Any] = {}
    out["constant_sweep"] = [{"lam": lam, **_point(sc, "", p, progress, lam=lam)} for lam in g["lam"]]
    out["gain"] = [
        {"gain": k, **_point(sc, "dls-band-online", replace(p, k_p=k, k_o=k), progress)} for k in g["gain"]
    ]
    base = sc.parameters
    keys = [k for k in ("miss", "wrist_miss") if k in base]
    scale = {"duration": base["duration"], "hold": base["hold"]}
    out["miss"] = [
        {
            "miss_scale": f,
            **{k: base[k] * f for k in keys},
            **_point(
                build_scenario(sc.name, sc.robot, **scale, **{k: base[k] * f for k in keys}),
                "dls-band-online",
                p,
                progress,
            ),
        }
        for f in g["miss_scale"]
    ]
    return out


def _tradeoff(sc: Scenario, g: dict[str, tuple[float, ...]], p: Parameters, progress: Any) -> dict[str, Any]:
    band = [
        {
            "eps_band": e,
            "lam_max": lam,
            **_point(sc, "dls-band-online", replace(p, eps_band=e, lam_max=lam), progress),
        }
        for e in g["eps_band"]
        for lam in g["lam_max"]
    ]
    vb = [{"qd_max": v, **_point(sc, "velocity-bound", replace(p, qd_max=v), progress)} for v in g["qd_max"]]
    fixed_gain = [
        {
            "dt": dt,
            "gain": p.k_p,
            "kt": dt * p.k_p,
            **_point(sc, "dls-band-online", replace(p, dt=dt), progress),
        }
        for dt in g["dt"]
    ]
    fixed_kt = [
        {
            "dt": dt,
            "gain": kt / dt,
            "kt": kt,
            **_point(sc, "dls-band-online", replace(p, dt=dt, k_p=kt / dt, k_o=kt / dt), progress),
        }
        for kt in g["kt"]
        for dt in g["dt"]
    ]
    return {"band": band, "velocity_bound": vb, "dt_fixed_gain": fixed_gain, "dt_fixed_kt": fixed_kt}


def run_sweeps(
    scenarios: Mapping[str, Scenario], p: Parameters, *, quick: bool = False, progress: Any = None
) -> dict[str, Any]:
    """{"grid": ..., "scenarios": {NAME: {"constant_sweep", "gain", "miss"[, "band", "velocity_bound",
    "dt_fixed_gain", "dt_fixed_kt"]}}} over the crossing scenarios of ``scenarios``."""
    g = sweep_grid(quick)
    out: dict[str, Any] = {"grid": {k: list(v) for k, v in g.items()}, "scenarios": {}}
    for name, sc in scenarios.items():
        if name not in SCENARIOS:
            continue
        entry = _per_scenario(sc, g, p, progress)
        if name in SWEEP_SCENARIOS:
            entry.update(_tradeoff(sc, g, p, progress))
        out["scenarios"][name] = entry
    return out
