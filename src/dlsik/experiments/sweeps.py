"""The sweeps of the reproduction: constant damping, (eps, lam_max), feedback gain, sample time,
the velocity bound and the miss distance.

Every point is one closed-loop run without limits (:func:`dlsik.experiments.runner.run_track`)
summarised by its peak joint speed ratio (to the limits) and its errors. The band-law points
run on the two-value on-line estimate.

A point whose discrete loop is unstable (T K >= 2 for the position error, whose per-sample
factor is 1 - T K; the quaternion error's factor is 1 - T K / 2, the angle-axis one 1 - T K)
is not simulated; a run that diverges all the same is dropped. Both are listed under
``"skipped"`` of their scenario with the reason, never raised.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from dlsik.experiments.methods import Parameters, get_run
from dlsik.experiments.metrics import run_metrics
from dlsik.experiments.scenarios import SCENARIOS, Scenario, build_scenario

__all__ = ["run_sweeps", "sweep_grid", "SWEEP_SCENARIOS", "KEYS", "unstable"]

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
    "open_drift_outside_band",
)


def unstable(p: Parameters) -> str | None:
    """Why the discrete CLIK loop of ``p`` is unstable (its error factor |1 - T k| >= 1), else None."""
    factor = 0.5 if p.orientation_error == "quaternion" else 1.0
    for label, kt in (
        ("T k_p", p.dt * p.k_p),
        ("T k_o" + (" / 2" if factor < 1 else ""), p.dt * p.k_o * factor),
    ):
        if kt >= 2.0:
            return (
                f"{label} = {kt:.3g} >= 2: the discrete loop is unstable "
                f"(T = {p.dt:g} s, K = {p.k_p:g}/{p.k_o:g} 1/s)"
            )
    return None


def sweep_grid(quick: bool) -> dict[str, tuple[float, ...]]:
    """The swept values: lam (constant), eps_band, lam_max, gain [1/s], dt [s], qd_max [-], miss scale.

    eps_band and lam_max are the IRb2000's; :func:`run_sweeps` scales them by the run's band
    against the IRb2000's (eps_band / 0.04), as the band itself is scaled to the arm."""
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
) -> dict[str, float] | str:
    """The point's metrics (:data:`KEYS`), or the reason it was skipped (a string)."""
    from dlsik import damping
    from dlsik.errors import DlsikError
    from dlsik.experiments.runner import _ticker, run_track
    from dlsik.inverse import DampedInverse
    from dlsik.singular import ExactSVD

    why = unstable(p)
    if why is not None:
        if progress is not None:
            progress(len(sc.trajectory.times(p.dt)))
        return why

    if lam is not None:
        inverse = DampedInverse(schedule=damping.Constant(lam), estimator=ExactSVD())
        exact = True
    else:
        run = get_run(inverse_name)
        inverse, exact = run.method.build(p, sc), run.exact_estimator
    rec = run_track(sc, inverse, p, feedback=True, limited=False, progress=_ticker(progress))
    try:
        met = run_metrics(rec, p.eps_band, p.settle_time, exact_estimator=exact)
    except DlsikError as exc:  # a diverged run: listed, not raised
        return str(exc)
    return {key: met[key] for key in KEYS}


def _collect(
    points: list[tuple[dict[str, Any], dict[str, float] | str]], sweep: str, skipped: list[Any]
) -> list[Any]:
    """The simulated points {**key, **metrics}; the others go to ``skipped`` with their reason."""
    out = []
    for key, met in points:
        if isinstance(met, str):
            skipped.append({"sweep": sweep, **key, "reason": met})
        else:
            out.append({**key, **met})
    return out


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
    sc: Scenario, g: dict[str, tuple[float, ...]], p: Parameters, progress: Any, skipped: list[Any]
) -> dict[str, Any]:
    out: dict[str, Any] = {}
    out["constant_sweep"] = _collect(
        [({"lam": lam}, _point(sc, "", p, progress, lam=lam)) for lam in g["lam"]], "constant_sweep", skipped
    )
    out["gain"] = _collect(
        [({"gain": k}, _point(sc, "dls-band-online", replace(p, k_p=k, k_o=k), progress)) for k in g["gain"]],
        "gain",
        skipped,
    )
    base = sc.parameters
    keys = [k for k in ("miss", "wrist_miss") if k in base]
    scale = {"duration": base["duration"], "hold": base["hold"]}
    out["miss"] = _collect(
        [
            (
                {"miss_scale": f, **{k: base[k] * f for k in keys}},
                _point(
                    build_scenario(sc.name, sc.robot, **scale, **{k: base[k] * f for k in keys}),
                    "dls-band-online",
                    p,
                    progress,
                ),
            )
            for f in g["miss_scale"]
        ],
        "miss",
        skipped,
    )
    return out


def _tradeoff(
    sc: Scenario, g: dict[str, tuple[float, ...]], p: Parameters, progress: Any, skipped: list[Any]
) -> dict[str, Any]:
    band = _collect(
        [
            (
                {"eps_band": e, "lam_max": lam},
                _point(sc, "dls-band-online", replace(p, eps_band=e, lam_max=lam), progress),
            )
            for e in g["eps_band"]
            for lam in g["lam_max"]
        ],
        "band",
        skipped,
    )
    vb = _collect(
        [({"qd_max": v}, _point(sc, "velocity-bound", replace(p, qd_max=v), progress)) for v in g["qd_max"]],
        "velocity_bound",
        skipped,
    )
    fixed_gain = _collect(
        [
            (
                {"dt": dt, "gain": p.k_p, "kt": dt * p.k_p},
                _point(sc, "dls-band-online", replace(p, dt=dt), progress),
            )
            for dt in g["dt"]
        ],
        "dt_fixed_gain",
        skipped,
    )
    fixed_kt = _collect(
        [
            (
                {"dt": dt, "gain": kt / dt, "kt": kt},
                _point(sc, "dls-band-online", replace(p, dt=dt, k_p=kt / dt, k_o=kt / dt), progress),
            )
            for kt in g["kt"]
            for dt in g["dt"]
        ],
        "dt_fixed_kt",
        skipped,
    )
    return {"band": band, "velocity_bound": vb, "dt_fixed_gain": fixed_gain, "dt_fixed_kt": fixed_kt}


def run_sweeps(
    scenarios: Mapping[str, Scenario], p: Parameters, *, quick: bool = False, progress: Any = None
) -> dict[str, Any]:
    """{"grid": ..., "scenarios": {NAME: {"constant_sweep", "gain", "miss"[, "band", "velocity_bound",
    "dt_fixed_gain", "dt_fixed_kt"], "skipped": [{"sweep", point keys..., "reason"}]}}} over the
    crossing scenarios of ``scenarios``; unstable or diverged points are in "skipped", not raised."""
    g = sweep_grid(quick)
    scale = p.eps_band / Parameters().eps_band  # the band grid follows the band (scaled to the arm)
    g = {**g, **{k: tuple(scale * x for x in g[k]) for k in ("eps_band", "lam_max")}}
    out: dict[str, Any] = {"grid": {k: list(v) for k, v in g.items()}, "scenarios": {}}
    for name, sc in scenarios.items():
        if name not in SCENARIOS:
            continue
        skipped: list[Any] = []
        entry = _per_scenario(sc, g, p, progress, skipped)
        if name in SWEEP_SCENARIOS:
            entry.update(_tradeoff(sc, g, p, progress, skipped))
        entry["skipped"] = skipped
        out["scenarios"][name] = entry
    return out
