"""The whole reproduction on one arm: every method on every scenario the arm has, the sweeps,
and the derived numbers (convergence rates, band widths, gain-bound advice)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from dlsik.experiments.analysis import band_width, convergence_rates, gain_advice, theory_rates
from dlsik.experiments.methods import METHOD_NAMES, Parameters
from dlsik.experiments.runner import Progress, Results, run_scenario, samples_per_run, versions
from dlsik.experiments.scenarios import ALL_SCENARIOS, available_scenarios
from dlsik.experiments.sweeps import run_sweeps, sweep_samples

__all__ = ["QUICK_TIME_SCALE", "plan", "reproduce"]

QUICK_TIME_SCALE = 0.25  # --quick: every path 4x shorter and faster (a test of the pipeline, not the report)


def plan(
    robot: Any, *, quick: bool, params: Parameters, names: Sequence[str] = ALL_SCENARIOS, sweeps: bool = True
) -> tuple[dict[str, Any], dict[str, str], int]:
    """The scenarios the arm has, why the others are missing, and the samples to simulate."""
    built, missing = available_scenarios(robot, tuple(names), time_scale=QUICK_TIME_SCALE if quick else 1.0)
    total = samples_per_run(params, list(built.values()), METHOD_NAMES)
    if sweeps:
        total += sweep_samples(built, quick, params)
    return built, missing, total


def _rate_pose(robot: Any) -> np.ndarray:
    """A well-conditioned configuration for the rate measurement (undamped there)."""
    q = np.clip(np.array([0.2, 0.3, 0.1, 0.4, 0.8, 0.1]), robot.lower + 0.05, robot.upper - 0.05)
    return q


def reproduce(
    robot: Any,
    *,
    quick: bool = False,
    params: Parameters | None = None,
    names: Sequence[str] = ALL_SCENARIOS,
    progress: Progress | None = None,
    sweeps: bool = True,
) -> Results:
    """All methods on all the arm's scenarios in ``names``, then the sweeps (coarser with ``quick``)."""
    p = params or Parameters()
    built, missing, _ = plan(robot, quick=quick, params=p, names=names, sweeps=False)
    t0 = time.perf_counter()
    results = {name: run_scenario(sc, p, progress=progress) for name, sc in built.items()}
    sw = run_sweeps(built, p, quick=quick, progress=progress) if sweeps else {}
    extra: dict[str, Any] = {
        "rates": {
            "measured": convergence_rates(robot, _rate_pose(robot), p),
            "theory": theory_rates(p.k_p, p.k_o, p.dt),
        },
        "band_width": {},
        "gain_advice": {},
    }
    for name, r in results.items():
        rec = r.recordings["dls-band-online"]
        extra["band_width"][name] = band_width(r.scenario, rec, p.eps_band)
        extra["gain_advice"][name] = gain_advice(robot, rec, r.scenario.trajectory, p)
    return Results(robot, results, p, sw, quick, versions(), time.perf_counter() - t0, missing, extra)
