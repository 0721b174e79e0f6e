"""Run the methods on the scenarios and collect recordings and metrics (no files, no plots)."""

from __future__ import annotations

import platform
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dlsik.clik import Recording, track
from dlsik.experiments.methods import METHOD_NAMES, Method, Parameters, get_method, weights
from dlsik.experiments.metrics import run_details, run_metrics
from dlsik.experiments.scenarios import SCENARIOS, Scenario, build_scenario
from dlsik.validation import check_choice

__all__ = ["ScenarioResult", "Results", "run_method", "run_scenario", "reproduce", "metrics_json", "versions",
           "Progress"]

Progress = Callable[[int], None]


@dataclass(frozen=True)
class ScenarioResult:
    """The runs of one scenario: recordings, metrics (metrics.json) and details, per method."""

    scenario: Scenario
    recordings: dict[str, Recording]
    metrics: dict[str, dict[str, Any]]
    details: dict[str, dict[str, Any]]
    seconds: dict[str, float]


@dataclass(frozen=True)
class Results:
    """A whole reproduction: per-scenario results, the sweeps, parameters and versions."""

    scenarios: dict[str, ScenarioResult]
    parameters: Parameters
    sweeps: dict[str, Any] = field(default_factory=dict)
    quick: bool = False
    versions: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0


def versions() -> dict[str, str]:
    """Versions of Python, dlsik and the numeric libraries, and the machine."""
    import numba

    import dlsik

    return {"python": platform.python_version(), "dlsik": dlsik.__version__, "numpy": np.__version__,
            "numba": numba.__version__, "platform": platform.platform(), "machine": platform.machine()}


def _sigma_seen(sc: Scenario, method: Method, params: Parameters, rec: Recording) -> np.ndarray:
    """The exact s_min of the matrix the estimator sees (W J for the weighted method)."""
    if method.name != "weighted":
        return rec.sigma_min
    J = sc.robot.jacobian(rec.q) * weights(params, sc)[None, :, None]
    return np.linalg.svd(J, compute_uv=False)[:, -1]


def run_method(sc: Scenario, method: Method | str, params: Parameters, progress: Progress | None = None) -> Recording:
    """One run of ``method`` on scenario ``sc`` with ``params``."""
    return _run(sc, method, params, progress)[0]


def _run(sc: Scenario, method: Method | str, params: Parameters,
         progress: Progress | None = None) -> tuple[Recording, int | None]:
    """The recording and the estimator's re-seed count (None where the exact SVD is used)."""
    m = get_method(method) if isinstance(method, str) else method
    gain = (params.k_p, params.k_o) if m.feedback else None
    inverse = m.build(params, sc)
    rec = track(sc.robot, sc.trajectory, sc.q0, inverse=inverse, gain=gain, dt=params.dt,
                orientation_error=params.orientation_error, progress=progress, limits=None)  # type: ignore[arg-type]
    reseeds = None if m.exact_estimator else getattr(inverse, "reseeds", None)
    return rec, reseeds


def run_scenario(sc: Scenario, params: Parameters, methods: Sequence[str] = METHOD_NAMES,
                 progress: Progress | None = None) -> ScenarioResult:
    """Every method in ``methods`` on ``sc``; ``progress`` gets the samples done since its last call."""
    recs, mets, dets, secs = {}, {}, {}, {}
    for name in methods:
        m = get_method(name)
        done = [0]

        def tick(k: int, done: list[int] = done) -> None:
            if progress is not None:
                progress(k - done[0])
            done[0] = k

        t0 = time.perf_counter()
        rec, reseeds = _run(sc, m, params, tick)
        secs[name] = time.perf_counter() - t0
        recs[name] = rec
        mets[name] = run_metrics(rec, params.eps_band, params.settle_time, sigma_true=_sigma_seen(sc, m, params, rec),
                                 exact_estimator=m.exact_estimator)
        dets[name] = run_details(rec, params.eps_band, params.settle_time)
        dets[name]["estimator_reseeds"] = reseeds
    return ScenarioResult(sc, recs, mets, dets, secs)


def samples_per_run(params: Parameters, scenarios: Sequence[str] = SCENARIOS) -> int:
    """Samples of all runs of all methods on ``scenarios`` (for a progress bar's total)."""
    return sum(len(build_scenario(s).trajectory.times(params.dt)) for s in scenarios) * len(METHOD_NAMES)


def reproduce(*, quick: bool = False, params: Parameters | None = None, scenarios: Sequence[str] = SCENARIOS,
              progress: Progress | None = None, sweeps: bool = True) -> Results:
    """All methods on all scenarios, then the sweeps (coarser with ``quick``)."""
    from dlsik.experiments.sweeps import run_sweeps

    p = params or Parameters()
    for s in scenarios:
        check_choice(s, "scenario", SCENARIOS)
    t0 = time.perf_counter()
    results = {s: run_scenario(build_scenario(s), p, progress=progress) for s in scenarios}
    sw = run_sweeps(p, quick=quick, progress=progress) if sweeps else {}
    return Results(results, p, sw, quick, versions(), time.perf_counter() - t0)


def metrics_json(res: Results) -> dict[str, Any]:
    """The metrics.json document: {"scenarios": {NAME: {"methods": {...}}}, "parameters", "versions"}."""
    params = res.parameters.to_dict()
    params["quick"] = res.quick
    params["scenarios"] = {name: dict(r.scenario.parameters) for name, r in res.scenarios.items()}
    return {
        "scenarios": {name: {"methods": r.metrics} for name, r in res.scenarios.items()},
        "parameters": params,
        "versions": res.versions,
    }
