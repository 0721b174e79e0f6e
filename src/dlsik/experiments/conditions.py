"""The runs behind the claims' conditions: C1 over the gain and the orientation error form, open
loop, and C3 over the weighted method's band scale (docs/reproduction.md, "Verdicts and their
conditions").

- C1, closed loop: for each (K, orientation error) of :data:`C1_GAINS` x :data:`C1_ERRORS` other
  than the project's own (K = k_p = k_o, quaternion), the band law and every constant of the
  constant-damping sweep, rerun with that feedback. The quick run leaves them out (its report
  says "not judged in the quick run" on those rows).
- C1, open loop: every constant of the sweep without feedback; the error each makes away from
  the singularity (``open_drift_outside_band``) against the band law's.
- C3: the weighted method and its ``-limited`` run at each band scale of :func:`c3_scales`.

Every point is one run of :func:`dlsik.experiments.runner.run_track`; unstable points (the
discrete loop, :func:`dlsik.experiments.sweeps.unstable`) are listed under ``"skipped"``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from dlsik.experiments.methods import Parameters, get_run
from dlsik.experiments.metrics import run_metrics
from dlsik.experiments.scenarios import SCENARIOS, Scenario
from dlsik.experiments.sweeps import KEYS, sweep_grid, unstable

__all__ = [
    "C1_GAINS",
    "C1_ERRORS",
    "C1_THRESHOLDS",
    "c3_scales",
    "run_conditions",
    "condition_samples",
]

C1_THRESHOLDS: tuple[float, ...] = (1e-6, 1e-5, 1e-4)  # [m] RMS |e_p| off the band that counts as accurate
C1_GAINS: tuple[float, ...] = (50.0, 100.0, 200.0)  # [1/s] K = k_p = k_o
C1_ERRORS: tuple[str, ...] = ("quaternion", "angle-axis")
_C3_KEYS = (
    "peak_joint_speed_ratio",
    "peak_position_error",
    "peak_orientation_error",
    "rms_position_error_outside_band",
    "rms_orientation_error_outside_band",
    "damped_fraction",
)


def c3_scales(p: Parameters) -> tuple[float, ...]:
    """The weighted method's band scales: weight_low (the weights' own factor), its square root, 1."""
    return (p.weight_low, math.sqrt(p.weight_low), 1.0)


def _closed_combos(p: Parameters, quick: bool) -> list[tuple[float, str]]:
    if quick:
        return []
    ref = (p.k_p, p.orientation_error)
    return [(k, oe) for k in C1_GAINS for oe in C1_ERRORS if (k, oe) != ref]


def condition_samples(scenarios: Mapping[str, Scenario], p: Parameters, quick: bool) -> int:
    """Samples of all the runs of :func:`run_conditions` (for a progress bar's total)."""
    lams = len(sweep_grid(quick)["lam"])
    per = len(_closed_combos(p, quick)) * (1 + lams) + lams + 2 * (len(c3_scales(p)) - 1)
    return sum(len(sc.trajectory.times(p.dt)) * per for n, sc in scenarios.items() if n in SCENARIOS)


def _metrics(
    sc: Scenario, inverse: Any, p: Parameters, feedback: bool, limited: bool, progress: Any, exact: bool
) -> dict[str, Any] | str:
    from dlsik.errors import DlsikError
    from dlsik.experiments.runner import _ticker, run_track

    why = unstable(p) if feedback else None
    if why is not None:
        if progress is not None:
            progress(len(sc.trajectory.times(p.dt)))
        return why
    rec = run_track(sc, inverse, p, feedback=feedback, limited=limited, progress=_ticker(progress))
    try:
        return run_metrics(rec, p.eps_band, p.settle_time, exact_estimator=exact)
    except DlsikError as exc:
        return str(exc)


def _constant(lam: float) -> Any:
    from dlsik import damping
    from dlsik.inverse import DampedInverse
    from dlsik.singular import ExactSVD

    return DampedInverse(schedule=damping.Constant(lam), estimator=ExactSVD())


def _keep(met: dict[str, Any] | str, keys: tuple[str, ...]) -> dict[str, Any]:
    return {"skipped": met} if isinstance(met, str) else {k: met[k] for k in keys}


def _c1_closed(sc: Scenario, p: Parameters, quick: bool, progress: Any) -> list[dict[str, Any]]:
    band = get_run("dls-band-online")
    out = []
    for k, oe in _closed_combos(p, quick):
        q = replace(p, k_p=k, k_o=k, orientation_error=oe)
        out.append(
            {
                "gain": k,
                "orientation_error": oe,
                "band": _keep(_metrics(sc, band.method.build(q, sc), q, True, False, progress, False), KEYS),
                "constant_sweep": [
                    {"lam": lam, **_keep(_metrics(sc, _constant(lam), q, True, False, progress, True), KEYS)}
                    for lam in sweep_grid(quick)["lam"]
                ],
            }
        )
    return out


def _c1_open(sc: Scenario, p: Parameters, quick: bool, progress: Any) -> list[dict[str, Any]]:
    return [
        {"lam": lam, **_keep(_metrics(sc, _constant(lam), p, False, False, progress, True), KEYS)}
        for lam in sweep_grid(quick)["lam"]
    ]


def _c3(sc: Scenario, p: Parameters, progress: Any) -> list[dict[str, Any]]:
    out = []
    for scale in c3_scales(p)[1:]:
        q = replace(p, weighted_band_scale=scale)
        w = get_run("weighted")
        row: dict[str, Any] = {"scale": scale}
        for limited, key in ((False, "weighted"), (True, "weighted-limited")):
            row[key] = _keep(_metrics(sc, w.method.build(q, sc), q, True, limited, progress, False), _C3_KEYS)
        out.append(row)
    return out


def run_conditions(
    scenarios: Mapping[str, Scenario], p: Parameters, *, quick: bool = False, progress: Any = None
) -> dict[str, Any]:
    """{NAME: {"c1_closed": [...], "c1_open_sweep": [...], "c3_scales": [...]}} per crossing scenario.

    The rows at the project's own parameters are not rerun: the claims read them from the
    methods' runs and the constant-damping sweep.
    """
    out: dict[str, Any] = {}
    for name, sc in scenarios.items():
        if name not in SCENARIOS:
            continue
        out[name] = {
            "c1_closed": _c1_closed(sc, p, quick, progress),
            "c1_open_sweep": _c1_open(sc, p, quick, progress),
            "c3_scales": _c3(sc, p, progress),
        }
    return out
