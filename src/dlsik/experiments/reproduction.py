"""The whole reproduction on one arm: every method on every scenario the arm has, the sweeps,
the runs behind the claims' conditions, and the derived numbers (convergence rates, band
widths, gain-bound advice).

``quick`` keeps the experiment: the same paths, speeds, gains and band as the full run, only
fewer methods (:data:`QUICK_METHODS`, every run a verdict reads), fewer sweep points and no
rerun of C1 at other gains and orientation error forms (those rows: "not judged in the quick
run").
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from dlsik.errors import InputError
from dlsik.experiments.analysis import band_width, convergence_rates, gain_advice, theory_rates
from dlsik.experiments.conditions import condition_samples, run_conditions
from dlsik.experiments.methods import METHOD_NAMES, Parameters
from dlsik.experiments.runner import Progress, Results, run_scenario, samples_per_run, versions
from dlsik.experiments.scenarios import ALL_SCENARIOS, available_scenarios, band_scale
from dlsik.experiments.sweeps import run_sweeps, sweep_samples

__all__ = [
    "QUICK_TIME_SCALE",
    "QUICK_METHODS",
    "BAND_RULE",
    "arm_parameters",
    "check_start",
    "methods_for",
    "plan",
    "reproduce",
]

BAND_RULE = (
    "eps and lam_max are the IRb2000's 0.04 times the arm's size against the IRb2000's (the ratio of "
    "the largest singular values of J at the two arms' mid configurations), since s_min scales with "
    "the reach; 1 on the IRb2000"
)

QUICK_TIME_SCALE = 1.0  # --quick keeps every path's duration (the 7-joint scenario reads it too)
# the runs the premise and the claims read (and the two constants of the paper-style table)
QUICK_METHODS: tuple[str, ...] = (
    "pinv",
    "pinv-limited",
    "dls-constant-small",
    "dls-constant-large",
    "dls-band-exact",
    "dls-band-online",
    "dls-band-online-open",
    "dls-band-online-limited",
    "dls-band-online-1",
    "dls-band-isvd",
    "filtered",
    "filtered-1",
    "weighted",
    "weighted-limited",
    "velocity-bound",
)


def arm_parameters(robot: Any, params: Parameters | None = None) -> Parameters:
    """``params`` (default :class:`Parameters`) with the band scaled to the arm (:data:`BAND_RULE`)."""
    from dataclasses import replace

    p = params or Parameters()
    k = band_scale(robot)
    return replace(p, eps_band=p.eps_band * k, lam_max=p.lam_max * k)


def methods_for(quick: bool) -> tuple[str, ...]:
    """The runs of every scenario: all of :data:`METHOD_NAMES`, or :data:`QUICK_METHODS` when quick."""
    return QUICK_METHODS if quick else METHOD_NAMES


def plan(
    robot: Any,
    *,
    quick: bool,
    params: Parameters,
    names: Sequence[str] = ALL_SCENARIOS,
    sweeps: bool = True,
    hardware: bool = False,
) -> tuple[dict[str, Any], dict[str, str], int]:
    """The scenarios the arm has, why the others are not applicable, and the samples to simulate."""
    from dlsik.experiments.hardware import hardware_samples

    built, missing = available_scenarios(robot, tuple(names), eps_band=params.eps_band)
    total = samples_per_run(params, list(built.values()), methods_for(quick))
    if sweeps:
        total += sweep_samples(built, quick, params) + condition_samples(built, params, quick)
    if hardware:
        total += hardware_samples(built, params)
    return built, missing, total


def _rate_pose(robot: Any, built: dict[str, Any], eps: float) -> np.ndarray:
    """The best-conditioned of a few configurations (largest s_min), so that the hold is undamped.

    Candidates: a fixed well-conditioned pose of the IRb2000 clipped to the arm's limits, and
    every scenario's start. A pose inside the band would measure the damped rate, not the law's.
    """
    cands = [np.clip(np.array([0.2, 0.3, 0.1, 0.4, 0.8, 0.1]), robot.lower + 0.05, robot.upper - 0.05)]
    cands += [sc.q0 for sc in built.values()]
    return max(cands, key=lambda q: float(np.linalg.svd(robot.jacobian(q), compute_uv=False)[-1]))


def check_start(start: Any) -> np.ndarray:
    """``start`` as a finite (7,) float array [rad] (the 7-joint search's seed)."""
    q = np.asarray(start, dtype=np.float64)
    if q.shape != (7,) or not np.all(np.isfinite(q)):
        raise InputError(f"start: expected 7 finite joint positions [rad], got {np.asarray(start).tolist()!r}")
    return q


def reproduce(
    robot: Any,
    *,
    quick: bool = False,
    params: Parameters | None = None,
    names: Sequence[str] = ALL_SCENARIOS,
    progress: Progress | None = None,
    sweeps: bool = True,
    hardware: bool = False,
    start: Any = None,
    on_scenario: Callable[[str, float], None] | None = None,
) -> Any:
    """The arm's applicable scenarios in ``names``: their runs, the sweeps and the conditions' runs.

    A 7-joint arm runs its own scenario instead (:func:`dlsik.experiments.redundant.run_redundant`,
    a :class:`~dlsik.experiments.redundant.RedundantResult`; ``names``, ``sweeps`` and
    ``hardware`` do not apply): ``start`` (7,) [rad] is the seed of its search for the singular
    configuration (``dlsik reproduce --start``); on a 6-joint arm ``start`` raises
    :class:`dlsik.InputError`.

    Each scenario's runs, sweeps, conditions and hardware runs are done before the next
    scenario's; ``on_scenario(name, seconds)`` is called when one is done (the CLI's one line per
    scenario when stderr is not a terminal); ``progress(samples)`` as the samples are simulated.

    Unstable sweep points are skipped and listed (``res.sweeps["scenarios"][NAME]["skipped"]``),
    never raised; a scenario that cannot be built is in ``res.missing`` with its reason.
    Without ``params``, the band is scaled to the arm (:func:`arm_parameters`). ``hardware``:
    also the hardware-effects runs (:mod:`dlsik.experiments.hardware`) in ``res.extra["hardware"]``.
    """
    if robot.dof == 7:
        from dlsik.experiments.redundant import run_redundant

        seed = None if start is None else check_start(start)
        t1 = time.perf_counter()
        res = run_redundant(robot, params or arm_parameters(robot), progress=progress, seed=seed)
        if on_scenario is not None:
            on_scenario(res.scenario.name, time.perf_counter() - t1)
        return res
    if start is not None:
        raise InputError(
            f"start: a seed for the 7-joint scenario's search; {robot.name!r} has {robot.dof} joints "
            "(its scenarios are built from its geometry)"
        )
    p = params or arm_parameters(robot)
    built, missing, _ = plan(robot, quick=quick, params=p, names=names, sweeps=False)
    t0 = time.perf_counter()
    methods = methods_for(quick)
    results: dict[str, Any] = {}
    sw = run_sweeps({}, p, quick=quick) if sweeps else {}  # the grid; the scenarios' entries below
    conditions: dict[str, Any] = {}
    hw: dict[str, Any] = {}
    if hardware:
        from dlsik.experiments.hardware import run_hardware

        hw = run_hardware({}, p)  # the cases; the scenarios' entries below
    for name, sc in built.items():  # everything of one scenario, then the next
        t1, one = time.perf_counter(), {name: sc}
        results[name] = run_scenario(sc, p, methods, progress=progress)
        if sweeps:
            sw["scenarios"].update(run_sweeps(one, p, quick=quick, progress=progress)["scenarios"])
            conditions.update(run_conditions(one, p, quick=quick, progress=progress))
        if hardware:
            hw["scenarios"].update(run_hardware(one, p, progress=progress)["scenarios"])
        if on_scenario is not None:
            on_scenario(name, time.perf_counter() - t1)
    extra: dict[str, Any] = {
        "rates": {
            "measured": convergence_rates(robot, _rate_pose(robot, built, p.eps_band), p),
            "theory": theory_rates(p.k_p, p.k_o, p.dt, p.orientation_error),
        },
        "band_width": {},
        "gain_advice": {},
        "conditions": conditions,
        "band_rule": {"scale": p.eps_band / Parameters().eps_band, "rule": BAND_RULE},
    }
    if hardware:
        extra["hardware"] = hw
    for name, r in results.items():
        rec = r.recordings["dls-band-online"]
        extra["band_width"][name] = band_width(r.scenario, rec, p.eps_band)
        extra["gain_advice"][name] = gain_advice(robot, rec, r.scenario.trajectory, p)
    return Results(robot, results, p, sw, quick, versions(), time.perf_counter() - t0, missing, extra)
