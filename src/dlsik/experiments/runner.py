"""Run the methods on the scenarios and collect recordings and metrics (no files, no plots).

Every simulation of the reproduction goes through :func:`run_track`, the one place that decides
how joint limits are handled: ``limited=False`` is plain CLIK (no limits); ``limited=True`` is a
saturation model of the hardware, the joint speeds scaled down to their limits and joints
stopped on their position limits (``dlsik.track(..., enforce_limits=True)``).
"""

from __future__ import annotations

import platform
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dlsik.clik import Recording, track
from dlsik.experiments.methods import METHOD_NAMES, Parameters, Run, get_run, weights
from dlsik.experiments.metrics import run_details, run_metrics
from dlsik.experiments.scenarios import Scenario

__all__ = [
    "ScenarioResult",
    "Results",
    "run_track",
    "run_method",
    "run_scenario",
    "versions",
    "Progress",
    "samples_per_run",
]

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
    """A whole reproduction: per-scenario results, the sweeps, parameters, versions, timings."""

    robot: Any
    scenarios: dict[str, ScenarioResult]
    parameters: Parameters
    sweeps: dict[str, Any] = field(default_factory=dict)
    quick: bool = False
    versions: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0
    missing: dict[str, str] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)


def versions() -> dict[str, str]:
    """Versions of Python, dlsik and the numeric libraries, and the machine."""
    import numba

    import dlsik

    return {
        "python": platform.python_version(),
        "dlsik": dlsik.__version__,
        "numpy": np.__version__,
        "numba": numba.__version__,
        "platform": platform.platform(),
        "machine": platform.machine(),
    }


def run_track(
    sc: Scenario,
    inverse: Any,
    params: Parameters,
    *,
    feedback: bool,
    limited: bool,
    progress: Progress | None = None,
) -> Recording:
    """One CLIK simulation of ``sc`` with ``inverse``; the only call of :func:`dlsik.track` here.

    ``limited``: the saturation model of the hardware (speeds scaled to the limits, positions
    stopped at the limits) applied to the method's own dq; otherwise no limits at all. The
    servo step's SNS enforcement (``limits=``) is off in both: it would replace the method
    under test (and takes only damped inverses).
    """
    gain = (params.k_p, params.k_o) if feedback else None
    return track(
        sc.robot,
        sc.trajectory,
        sc.q0,
        inverse=inverse,
        gain=gain,
        dt=params.dt,
        orientation_error=params.orientation_error,
        limits=None,
        enforce_limits=limited,
        progress=progress,
    )


def _sigma_seen(sc: Scenario, run: Run, params: Parameters, rec: Recording) -> np.ndarray:
    """The exact s_min of the matrix the estimator sees (W J for the weighted method)."""
    if run.method.name != "weighted":
        return rec.sigma_min
    J = sc.robot.jacobian(rec.q) * weights(params, sc)[None, :, None]
    return np.linalg.svd(J, compute_uv=False)[:, -1]


def run_method(
    sc: Scenario, method: Run | str, params: Parameters, progress: Progress | None = None
) -> Recording:
    """One run of ``method`` (a name of :data:`METHOD_NAMES` or a :class:`Run`) on ``sc``."""
    return _run(sc, method, params, progress)[0]


def _run(
    sc: Scenario, method: Run | str, params: Parameters, progress: Progress | None = None
) -> tuple[Recording, int | None]:
    """The recording and the estimator's re-seed count (None where the exact SVD is used)."""
    run = get_run(method) if isinstance(method, str) else method
    inverse = run.method.build(params, sc)
    rec = run_track(sc, inverse, params, feedback=run.feedback, limited=run.limited, progress=progress)
    reseeds = None if run.exact_estimator else getattr(inverse, "reseeds", None)
    return rec, reseeds


def _ticker(progress: Progress | None) -> Progress:
    done = [0]

    def tick(k: int) -> None:
        if progress is not None:
            progress(k - done[0])
        done[0] = k

    return tick


def run_scenario(
    sc: Scenario, params: Parameters, methods: Sequence[str] = METHOD_NAMES, progress: Progress | None = None
) -> ScenarioResult:
    """Every method in ``methods`` on ``sc``; ``progress`` gets the samples done since its last call."""
    recs, mets, dets, secs = {}, {}, {}, {}
    for name in methods:
        run = get_run(name)
        t0 = time.perf_counter()
        rec, reseeds = _run(sc, run, params, _ticker(progress))
        secs[name] = time.perf_counter() - t0
        recs[name] = rec
        eps = params.eps_band
        mets[name] = run_metrics(
            rec,
            eps,
            params.settle_time,
            sigma_true=_sigma_seen(sc, run, params, rec),
            exact_estimator=run.exact_estimator,
        )
        dets[name] = run_details(rec, eps, params.settle_time)
        dets[name]["estimator_reseeds"] = reseeds
        mets[name]["estimator_reseed_fraction"] = None if reseeds is None else reseeds / len(rec)
    return ScenarioResult(sc, recs, mets, dets, secs)


def samples_per_run(
    params: Parameters, scenarios: Sequence[Scenario], methods: Sequence[str] = METHOD_NAMES
) -> int:
    """Samples of all runs of all methods on ``scenarios`` (for a progress bar's total)."""
    return sum(len(sc.trajectory.times(params.dt)) for sc in scenarios) * len(methods)
