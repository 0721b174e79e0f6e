"""The accuracy / joint-speed trade-off: sweeps over (eps, lam_max), qd_max and the sample time.

Every point is one run of band damping on the two-value on-line estimate (or the velocity-bound
schedule) on the ``wrist`` and ``shoulder`` scenarios; a point is summarised by its peak joint
speed ratio (to the limits) and its peak position and orientation errors.
"""

from __future__ import annotations

from typing import Any

from dlsik.experiments.methods import Parameters, get_method
from dlsik.experiments.metrics import run_metrics
from dlsik.experiments.scenarios import SCENARIOS, build_scenario

__all__ = ["run_sweeps", "sweep_grid", "SWEEP_SCENARIOS"]

SWEEP_SCENARIOS: tuple[str, ...] = ("wrist", "shoulder")


def sweep_grid(quick: bool) -> dict[str, tuple[float, ...]]:
    """The swept values: eps_band, lam_max, qd_max [-], dt [s] and the scale of the scenarios' miss."""
    if quick:
        return {"eps_band": (0.02, 0.08), "lam_max": (0.01, 0.16), "qd_max": (0.5, 1.0), "dt": (1e-3, 4e-3),
                "miss_scale": (2.0,)}
    return {"eps_band": (0.01, 0.02, 0.04, 0.08, 0.16), "lam_max": (0.005, 0.01, 0.02, 0.04, 0.08, 0.16),
            "qd_max": (0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 4.0), "dt": (5e-4, 1e-3, 2e-3, 4e-3, 8e-3, 1.6e-2),
            "miss_scale": (0.25, 0.5, 1.0, 2.0, 4.0)}


def sweep_samples(quick: bool, p: Parameters) -> int:
    """Samples of all sweep runs (for a progress bar's total)."""
    g = sweep_grid(quick)
    total = 0
    for name in SWEEP_SCENARIOS:
        dur = build_scenario(name).trajectory.duration
        total += int((len(g["eps_band"]) * len(g["lam_max"]) + len(g["qd_max"])) * (dur / p.dt + 1))
        total += int(sum(dur / dt + 1 for dt in g["dt"]))
    for name in SCENARIOS:
        total += int(len(g["miss_scale"]) * (build_scenario(name).trajectory.duration / p.dt + 1))
    return total


def _point(sc: Any, method: str, p: Parameters, progress: Any) -> dict[str, float]:
    from dlsik.experiments.runner import run_method

    done = [0]

    def tick(k: int) -> None:
        if progress is not None:
            progress(k - done[0])
        done[0] = k

    m = get_method(method)
    rec = run_method(sc, m, p, tick)
    met = run_metrics(rec, p.eps_band, p.settle_time, exact_estimator=m.exact_estimator)
    return {key: met[key] for key in ("peak_joint_speed_ratio", "peak_position_error", "peak_orientation_error",
                                      "rms_position_error_outside_band", "final_position_error", "time_in_band")}


def run_sweeps(p: Parameters, *, quick: bool = False, progress: Any = None) -> dict[str, Any]:
    """{"grid": ..., SCENARIO: {"band": [...], "velocity_bound": [...], "dt": [...]}, "miss": {SCENARIO: [...]}}.

    "miss" scales every scenario's miss distance(s) and reruns dls-band-online: how the band's
    peak speed and error depend on how close the path passes the singular configuration.
    """
    from dataclasses import replace

    g = sweep_grid(quick)
    out: dict[str, Any] = {"grid": {k: list(v) for k, v in g.items()}}
    for name in SWEEP_SCENARIOS:
        sc = build_scenario(name)
        band = [{"eps_band": e, "lam_max": lam, **_point(sc, "dls-band-online", replace(p, eps_band=e, lam_max=lam),
                                                          progress)}
                for e in g["eps_band"] for lam in g["lam_max"]]
        vb = [{"qd_max": v, **_point(sc, "velocity-bound", replace(p, qd_max=v), progress)} for v in g["qd_max"]]
        dts = [{"dt": dt, **_point(sc, "dls-band-online", replace(p, dt=dt), progress)} for dt in g["dt"]]
        out[name] = {"band": band, "velocity_bound": vb, "dt": dts}
    out["miss"] = {}
    for name in SCENARIOS:
        base = build_scenario(name).parameters
        keys = [k for k in ("miss", "wrist_miss") if k in base]
        out["miss"][name] = [{"miss_scale": f, **{k: base[k] * f for k in keys},
                              **_point(build_scenario(name, **{k: base[k] * f for k in keys}), "dls-band-online", p,
                                       progress)} for f in g["miss_scale"]]
    return out
