"""The 7-joint scenario of the reproduction (the Panda): a line past a rank-5 configuration.

On a redundant arm a singular configuration is found, not read off the geometry: from a seed
configuration, a Newton descent on s_min (q <- q - s_min g / |g|^2, g = d s_min / dq in closed
form, joints kept inside their limits) ends where s_min of the 6 x 7 Jacobian is below
``SINGULAR_TOL``; the report then says what is singular there (the measured angle between axes
1 and 3, the rank). The path is built as for the 6R scenarios (docs/reproduction.md): the tip
motion xi = J(q_c) (2 sweep d) through the pose of q_c, d the unit direction of the row space of
J(q_c) along which s_min grows fastest, shifted by ``miss`` along the lost task direction u_min
(split into [m] and [rad]). The plain step (minimum-norm, no null-space task) follows the joint
line through q_c and so runs into the singular neighbourhood; a null-space task can use the
self-motion to pass the same tip path with s_min kept high (docs/reproduction.md, "The 7-joint
scenario").
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dlsik import damping, tasks
from dlsik._typing import FloatArray
from dlsik.errors import ModelError
from dlsik.experiments.methods import Parameters
from dlsik.experiments.metrics import run_details, run_metrics
from dlsik.experiments.paths import crossing_line
from dlsik.experiments.scenarios import Scenario
from dlsik.inverse import DampedInverse
from dlsik.singular import ExactSVD, InverseIteration

__all__ = [
    "REDUNDANT_RUNS",
    "SCENARIO_NAME",
    "SINGULAR_TOL",
    "RedundantResult",
    "RedundantRun",
    "build_redundant_scenario",
    "find_singular",
    "redundant_samples",
    "run_redundant",
    "singularity_report",
]

SCENARIO_NAME = "redundant"
SINGULAR_TOL = 1e-10  # s_min [-] at which the descent stops: the configuration is singular
# seed of the descent per built-in arm (any other 7-joint arm: its mid configuration)
_SEEDS = {"panda": (-1.1, 0.0, -1.57, -1.75, -1.65, 1.01, 1.4)}
_DEFAULTS = {"sweep": 0.35, "miss": 0.0005, "duration": 4.0, "hold": 1.0}


def _sigma(robot: Any, q: FloatArray) -> FloatArray:
    return np.linalg.svd(robot.jacobian(q), compute_uv=False)


def find_singular(robot: Any, seed: FloatArray | None = None, *, iterations: int = 200) -> FloatArray:
    """A configuration q_c (n,) within the limits with s_min(J(q_c)) < :data:`SINGULAR_TOL`.

    Newton's method on s_min(q) = 0 along its gradient, from ``seed`` (default: the arm's seed
    in this module, else its mid configuration). Raises :class:`dlsik.ModelError` if it stalls.
    """
    from dlsik.tasks import sigma_min_gradient

    lo, hi = robot.lower + 1e-3, robot.upper - 1e-3
    if seed is None:
        seed = np.array(_SEEDS.get(robot.name, robot.mid_configuration()), dtype=np.float64)
    q = np.clip(np.asarray(seed, dtype=np.float64), lo, hi)
    for _ in range(iterations):
        s = _sigma(robot, q)[-1]
        if s < SINGULAR_TOL:
            return q
        g = sigma_min_gradient(robot, q)
        q = np.clip(q - s * g / max(float(g @ g), 1e-300), lo, hi)
    raise ModelError(
        f"robot {robot.name!r}: no singular configuration found from the seed {np.round(seed, 3).tolist()} "
        f"(s_min stalled at {_sigma(robot, q)[-1]:.3g} after {iterations} steps)"
    )


def singularity_report(robot: Any, q_c: FloatArray) -> dict[str, Any]:
    """What is singular at q_c: singular values, rank, the angle [rad] between axes 1 and 3, u_min."""
    J = robot.jacobian(q_c)
    U, s, _ = np.linalg.svd(J)
    z = J[3:].T
    cos13 = float(np.clip(abs(z[0] @ z[2]), 0.0, 1.0))
    return {
        "q_c": q_c.tolist(),
        "singular_values": s.tolist(),
        "rank": int(np.sum(s > 1e-9 * s[0])),
        "axes_1_3_angle": math.acos(cos13),
        "lost_direction": U[:, -1].tolist(),
    }


SEARCH_SEEDS = 8  # seeds tried after the arm's own when no start is given (deterministic, within limits)


def _seeds(robot: Any, seed: FloatArray | None) -> list[FloatArray | None]:
    """The seeds to try: the given one only; else the arm's own, then SEARCH_SEEDS spread in its limits."""
    if seed is not None:
        return [np.asarray(seed, dtype=np.float64)]
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    rng = np.random.default_rng(0)
    return [None, *(lo + (hi - lo) * (0.15 + 0.7 * rng.random(robot.dof)) for _ in range(SEARCH_SEEDS))]


def build_redundant_scenario(
    robot: Any, *, seed: FloatArray | None = None, eps_band: float | None = None, **overrides: float
) -> Scenario:
    """The 7-joint scenario on ``robot`` (path numbers ``sweep`` [rad], ``miss`` [-], ``duration``,
    ``hold`` [s] overridable); raises :class:`dlsik.ModelError` if the arm is not redundant or no
    candidate is valid.

    The start is found by the search every scenario uses (:func:`dlsik.experiments.scenarios.search_scenario`):
    each candidate singular configuration (:func:`find_singular` from a seed) gives a path and its
    start; the first whose start lies within the limits (and, with ``eps_band``, passes
    :func:`dlsik.experiments.scenarios.check_scenario`: it enters and leaves the band) is taken.
    ``seed`` (7,) [rad] (``--start``, ``reproduce(start=...)``): the only seed; without it the
    arm's own seed, then :data:`SEARCH_SEEDS` seeds spread within the limits.
    """
    from dlsik.experiments.scenarios import search_scenario
    from dlsik.validation import check_choice

    if robot.dof != 7:
        raise ModelError(
            f"robot: the redundant scenario needs a 7-joint arm, got {robot.name!r} with {robot.dof}"
        )
    p = dict(_DEFAULTS)
    for key, value in overrides.items():
        check_choice(key, "redundant parameter", tuple(p))
        p[key] = float(value)
    text = (
        f"the tip moves along a line past a rank-5 configuration of the 7-joint arm (joint speeds "
        f"2 x {p['sweep']} rad along the row space at the crossing), {p['miss']:g} off it along the lost "
        f"direction"
    )

    def make(q_c: FloatArray, q0: FloatArray, traj: Any) -> Scenario:
        return Scenario(SCENARIO_NAME, text, robot, traj, q0, q_c, "orientation", p)

    try:
        return search_scenario(SCENARIO_NAME, robot, _candidates(robot, seed, p), make, p, eps_band)
    except ModelError as exc:
        tried = "the seed given" if seed is not None else f"the arm's seed and {SEARCH_SEEDS} more"
        raise ModelError(f"robot {robot.name!r}: no 7-joint scenario from {tried}: {exc}") from None


def _candidates(robot: Any, seed: FloatArray | None, p: dict[str, float]) -> Iterator[Any]:
    """One candidate (q_c, q0, T0, T1) per seed of :func:`_seeds`, or why that seed gave none."""
    for s in _seeds(robot, seed):
        try:
            yield _redundant_line(robot, find_singular(robot, s), p)
        except ModelError as exc:
            yield exc


def _redundant_line(
    robot: Any, q_c: FloatArray, p: dict[str, float]
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(q_c, q0, T0, T1): the line through the pose of q_c along the direction where s_min grows."""
    from dlsik.tasks import sigma_min_gradient

    J = robot.jacobian(q_c)
    U, _, Vt = np.linalg.svd(J)
    rows = Vt[:5]
    # s_min is not differentiable on the singular set: its gradient is taken just beside it
    g = sigma_min_gradient(robot, q_c + 0.02 * Vt[5])
    d = rows.T @ (rows @ g)
    d /= np.linalg.norm(d)
    u = U[:, -1]
    T0, T1, q0 = crossing_line(robot, q_c, J @ (2.0 * p["sweep"] * d), p["miss"] * u[:3], p["miss"] * u[3:])
    return q_c, q0, T0, T1


@dataclass(frozen=True)
class RedundantRun:
    """One run: inverse builder, feedback, the servo's limits (None or ``"robot"``) and tasks."""

    name: str
    description: str
    build: Callable[[Parameters], DampedInverse]
    feedback: bool = True
    limits: Any = None
    tasks: Callable[[], tuple[Any, ...]] = tuple
    exact_estimator: bool = False


def _band(p: Parameters) -> DampedInverse:
    return DampedInverse(
        schedule=damping.SigmaBand(eps=p.eps_band, lam_max=p.lam_max), estimator=InverseIteration(count=2)
    )


def _pinv(p: Parameters) -> DampedInverse:
    return DampedInverse(schedule=damping.Constant(0.0), estimator=ExactSVD())


_TASKS: dict[str, Callable[[], tuple[Any, ...]]] = {
    "": tuple,
    "+avoid": lambda: (tasks.SingularityAvoidance(),),
    "+avoid+posture": lambda: (tasks.SingularityAvoidance(), tasks.Posture()),
    "+posture": lambda: (tasks.Posture(),),
}


def _runs() -> tuple[RedundantRun, ...]:
    out = [
        RedundantRun("pinv", "pseudoinverse, no null-space task, no limits", _pinv, exact_estimator=True),
        RedundantRun(
            "dls-band-online-open", "band DLS, open loop (K = 0), no task, no limits", _band, feedback=False
        ),
    ]
    for suffix, make in _TASKS.items():
        for limited in (False, True):
            what = suffix.lstrip("+").replace("+", " + ") or "no null-space task"
            out.append(
                RedundantRun(
                    "dls-band-online" + suffix + ("-limited" if limited else ""),
                    f"band DLS, {what}, {'the robot limits enforced (limits=)' if limited else 'limits=None'}",
                    _band,
                    limits="robot" if limited else None,
                    tasks=make,
                )
            )
    return tuple(out)


REDUNDANT_RUNS: tuple[RedundantRun, ...] = _runs()


@dataclass(frozen=True)
class RedundantResult:
    """The runs of the 7-joint scenario: recordings, metrics, details, the singularity found."""

    scenario: Scenario
    recordings: dict[str, Any]
    metrics: dict[str, dict[str, Any]]
    details: dict[str, dict[str, Any]]
    singularity: dict[str, Any]
    seconds: dict[str, float] = field(default_factory=dict)


def run_redundant(
    robot: Any,
    params: Parameters | None = None,
    *,
    time_scale: float = 1.0,
    progress: Callable[[int], None] | None = None,
    seed: FloatArray | None = None,
) -> RedundantResult:
    """Every run of :data:`REDUNDANT_RUNS` on the 7-joint scenario (paths ``time_scale`` x as long;
    ``seed``: see :func:`build_redundant_scenario`)."""
    from dlsik.clik import track

    p = params or Parameters()
    sc = build_redundant_scenario(
        robot,
        seed=seed,
        eps_band=p.eps_band,
        duration=_DEFAULTS["duration"] * time_scale,
        hold=_DEFAULTS["hold"] * time_scale,
    )
    recs, mets, dets, secs = {}, {}, {}, {}
    for run in REDUNDANT_RUNS:
        t0 = time.perf_counter()
        rec = track(
            robot,
            sc.trajectory,
            sc.q0,
            inverse=run.build(p),
            gain=(p.k_p, p.k_o) if run.feedback else None,
            dt=p.dt,
            orientation_error=p.orientation_error,
            limits=run.limits,
            tasks=run.tasks(),
        )
        secs[run.name] = time.perf_counter() - t0
        if progress is not None:
            progress(len(rec))
        recs[run.name] = rec
        mets[run.name] = run_metrics(rec, p.eps_band, p.settle_time, exact_estimator=run.exact_estimator)
        mets[run.name]["start_sigma"] = float(rec.sigma_min[0])
        mets[run.name]["within_position_limits"] = bool(np.all(rec.position_limits.samples == 0))
        dets[run.name] = run_details(rec, p.eps_band, p.settle_time)
    return RedundantResult(sc, recs, mets, dets, singularity_report(robot, sc.q_crossing), secs)


def redundant_samples(robot: Any, params: Parameters, time_scale: float) -> int:
    """Samples of all the runs (for a progress bar's total)."""
    n = round((_DEFAULTS["duration"] + _DEFAULTS["hold"]) * time_scale / params.dt) + 1
    return n * len(REDUNDANT_RUNS)
