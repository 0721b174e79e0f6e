"""The named scenarios of the reproduction, built from the robot's geometry (any 6R arm).

Every scenario is a straight-line tip motion (quintic timing, then a hold at the goal) that
passes *near* a singular configuration q_c, built in three steps (docs/reproduction.md):

1. q_c is found on the arm's own geometry (:mod:`dlsik.experiments.geometry`): q5 where axes 4
   and 6 align (wrist), q3 where the wrist centre reaches the plane of axis 1 (shoulder), q3
   where the forearm is in line with the upper arm (elbow);
2. a path that crosses the singularity smoothly: the exact motion through q_c exists along a
   direction the arm can still produce there (a rotation about axis 5; the wrist centre moving
   in the arm's plane over axis 1);
3. a small *miss*: the path is shifted off the singular set by ``miss`` (a rotation about the
   lost wrist direction m = z5 x z6 [rad], a lateral offset of the wrist centre [m]), so that
   following it exactly needs a flip (q4/q6 or q1 by about pi) at about path speed / miss.

Variants: ``wrist-end`` ends on the singular pose and holds there; ``wrist-stay`` ends at the
singular pose turned by the miss about the lost direction (a goal only the flip reaches) and
holds. A new 6R scenario is one more entry of :data:`BUILDERS`; a 7-joint arm has its own
scenario in :mod:`dlsik.experiments.redundant`.

Before anything is simulated, :func:`check_scenario` proves the experiment is what it says on
this arm: start, singular and end configurations inside the joint limits; the path starts
outside the band (s_min >= eps) and, for the crossing scenarios, ends outside it; its closest
approach (the exact solution at the path's midpoint, found from q_c) lies inside the band; and
the singularity the scenario names is the one approached there (its measure at the midpoint is
below a quarter of the measure at the start). A scenario that fails is *not applicable* on the
arm, with the reason (:func:`available_scenarios`), never a failed run.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import DlsikError, ModelError
from dlsik.experiments import geometry as G
from dlsik.experiments.paths import crossing_line, line, solve_pose, unit
from dlsik.spatial import _nb_exp_so3
from dlsik.validation import check_choice

__all__ = [
    "Scenario",
    "SCENARIOS",
    "VARIANTS",
    "ALL_SCENARIOS",
    "BUILDERS",
    "build_scenario",
    "solve_pose",
    "shoulder_radius",
    "available_scenarios",
    "check_scenario",
    "search_scenario",
    "band_scale",
]

SCENARIOS: tuple[str, ...] = ("wrist", "shoulder", "wrist-shoulder", "elbow")
VARIANTS: tuple[str, ...] = ("wrist-end", "wrist-stay")
ALL_SCENARIOS: tuple[str, ...] = SCENARIOS + VARIANTS


@dataclass(frozen=True)
class Scenario:
    """A named experiment: robot, trajectory and start configuration.

    Attributes:
        name: one of :data:`ALL_SCENARIOS`.
        description: one sentence for the report.
        robot: the arm.
        trajectory: the desired tip motion.
        q0: start joint positions (n,), exact for ``trajectory.pose(0)``.
        q_crossing: the singular configuration the path passes near (n,).
        deweighted: ``"orientation"`` or ``"position"``, the coordinates the ``weighted`` method
            de-weights (where its error should go).
        parameters: the numbers that define the path (for metrics.json and the report).
    """

    name: str
    description: str
    robot: Any
    trajectory: Any
    q0: FloatArray
    q_crossing: FloatArray
    deweighted: str
    parameters: dict[str, float] = field(default_factory=dict)


def shoulder_radius(q: FloatArray, robot: Any = None) -> FloatArray:
    """The signed shoulder measure r [m] (0 on the shoulder singularity) of q (n,) or (N, n)."""
    if robot is None:
        from dlsik.model.registry import load_robot

        robot = load_robot("irb2000")
    q = np.asarray(q, dtype=np.float64)
    if q.ndim == 1:
        return np.asarray(G.shoulder_measure(robot, q))
    return np.array([G.shoulder_measure(robot, qk) for qk in q])


def _limits(robot: Any, i: int, margin: float = 0.05) -> tuple[float, float]:
    lo, hi = robot.lower[i], robot.upper[i]
    lo = -math.pi if not math.isfinite(lo) else lo + margin
    hi = math.pi if not math.isfinite(hi) else hi - margin
    return float(lo), float(hi)


def _arm_sigma(robot: Any, q: FloatArray) -> float:
    """Smallest singular value [m] of the wrist centre's velocity from joints 1-3 (the arm part)."""
    z, o, pw = G.axes(robot, q), G.axis_points(robot, q), G.wrist_centre(robot, q)
    return float(np.linalg.svd(np.cross(z[:3], pw - o[:3]).T, compute_uv=False)[-1])


def _root(
    robot: Any, q: FloatArray, joint: int, measure: Callable[[Any, FloatArray], float], near: float
) -> float | None:
    def f(x: float) -> float:
        qq = q.copy()
        qq[joint] = x
        return measure(robot, qq)

    return G.find_root(f, *_limits(robot, joint), near=near)


def _wrist_q5(robot: Any, q: FloatArray) -> float:
    q5 = _root(robot, q, 4, G.wrist_measure, near=0.0)
    if q5 is None:
        raise ModelError(
            f"robot {robot.name!r}: axes 4 and 6 never align within q5's range (no wrist singularity)"
        )
    return q5


def _arm_pose(robot: Any) -> FloatArray:
    """q2, q3 with a well-conditioned arm: (0.3, 0.1) if good enough, else the best of a grid."""
    q = np.clip(np.array([0.2, 0.3, 0.1, 0.4, 0.0, 0.1]), robot.lower + 0.05, robot.upper - 0.05)
    grid = [
        (a, b)
        for a in np.linspace(*_limits(robot, 1, 0.3), 9)
        for b in np.linspace(*_limits(robot, 2, 0.3), 9)
    ]
    best = max(grid, key=lambda ab: _arm_sigma(robot, np.r_[q[0], ab, q[3:]]))
    if _arm_sigma(robot, q) < 0.5 * _arm_sigma(robot, np.r_[q[0], best, q[3:]]):
        q[1:3] = best
    q[4] = _wrist_q5(robot, q)
    return q


def _shoulder_poses(robot: Any, q5_offset: float) -> Iterator[FloatArray]:
    """Candidates q_c with the wrist centre on the shoulder singularity: q2 = -0.6 first, then a grid."""
    lo, hi = _limits(robot, 1, 0.2)
    for q2 in (-0.6, *np.linspace(lo, hi, 13)):
        q = np.clip(np.array([0.0, q2, 0.0, 0.0, 0.0, 0.0]), robot.lower, robot.upper)
        q3 = _root(robot, q, 2, G.shoulder_measure, near=0.0)
        if q3 is None:
            continue
        q[2] = q3
        q[4] = _wrist_q5(robot, q) + q5_offset
        s = np.linalg.svd(robot.jacobian(q), compute_uv=False)
        if robot.within_limits(q) and s[-2] > 0.05 * s[0]:
            yield q


def _wrist(robot: Any, p: dict[str, float]) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The tool turns by 2 ``sweep`` about axis 5 (q5 through q5*), tool point fixed; miss about m."""
    q_c = _arm_pose(robot)
    z = G.axes(robot, q_c)
    xi = np.concatenate([np.zeros(3), -2.0 * p["sweep"] * z[4]])
    T0, T1, q0 = crossing_line(robot, q_c, xi, np.zeros(3), p["miss"] * unit(np.cross(z[3], z[4])))
    return q_c, q0, T0, T1


def _shoulder(robot: Any, p: dict[str, float], both: bool) -> Iterator[Candidate]:
    """Candidates of the shoulder line: one per shoulder-singular q_c of :func:`_shoulder_poses`.

    The wrist centre moves ``travel`` along the arm's plane over axis 1, ``miss`` [m] to its side.
    ``both``: the wrist turns by 2 ``sweep`` about axis 5 at the same time, ``wrist_miss`` [rad]
    about m, the midpoint at q4 = 90 deg + ``q4_shift``, q5 = q5* + ``q5_mid`` (both shifts 0: a
    rank-4 configuration, two singular values 0 at once). The shifts make the damped path meet
    a genuine crossing of s5 and s6 while both are small (on the IRb2000: s5 = s6 = 0.009 < eps);
    a generic path meets only an avoided crossing (two conditions must hold at once).
    """
    found = False
    for q_c in _shoulder_poses(robot, p["q5_mid"] if both else 0.5):
        found = True
        if both:
            q_c[3], q_c[5] = math.pi / 2 + p["q4_shift"], -(math.pi / 2 + p["q4_shift"])
        try:
            yield _shoulder_line(robot, q_c, p, both)
        except ModelError as exc:
            yield exc
    if not found:
        yield ModelError(
            f"robot {robot.name!r}: no shoulder singularity (wrist centre on the plane of axis 1) with one "
            "singular value lost"
        )


def _shoulder_line(
    robot: Any, q_c: FloatArray, p: dict[str, float], both: bool
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(q_c, q0, T0, T1) of the shoulder line through the candidate q_c."""
    z, o, wc = G.axes(robot, q_c), G.axis_points(robot, q_c), G.wrist_centre(robot, q_c)
    T_c = robot.fk(q_c)
    along = unit(np.cross(z[1], z[0]))
    # away from axis 1 on offset arms (on one without offset, (wc - o_1) . z2 is rounding: keep +z2)
    side = unit(z[1]) * (-1.0 if (wc - o[0]) @ z[1] < -1e-9 else 1.0)
    omega = -2.0 * p.get("sweep", 0.0) * z[4] if both else np.zeros(3)
    xi = np.concatenate([-p["travel"] * along + np.cross(omega, T_c[:3, 3] - wc), omega])
    miss_w = p["wrist_miss"] * unit(np.cross(z[3], z[4])) if both else np.zeros(3)
    T0, T1, q0 = crossing_line(robot, q_c, xi, p["miss"] * side, miss_w)
    return q_c, q0, T0, T1


def _elbow(robot: Any, p: dict[str, float]) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The tool translates across the stretched arm's reach, ``miss`` [m] inside it (q3 near q3*).

    A straight line passing ``miss`` inside the sphere of reach R (about axis 2) stays reachable
    over a chord of half-length sqrt(2 R miss - miss^2); the path runs ``chord_fraction`` of it.
    """
    q = _arm_pose(robot)
    q[4] += 0.5
    q3 = _root(robot, q, 2, G.elbow_measure, near=float(robot.mid_configuration()[2]))
    if q3 is None:
        raise ModelError(
            f"robot {robot.name!r}: the elbow singularity (forearm in line with the upper arm) "
            f"lies outside q3's range [{math.degrees(robot.lower[2]):.0f}, "
            f"{math.degrees(robot.upper[2]):.0f}] deg"
        )
    q_c = q.copy()
    q_c[2] = q3
    z, o, wc = G.axes(robot, q_c), G.axis_points(robot, q_c), G.wrist_centre(robot, q_c)
    o2 = o[1] + ((wc - o[1]) @ z[1]) * z[1]
    radial = unit(wc - o2)
    reach = float(np.linalg.norm(wc - o2))
    half = p["chord_fraction"] * math.sqrt(2 * reach * p["miss"] - p["miss"] ** 2)
    T_mid = robot.fk(q_c)
    T_mid[:3, 3] -= p["miss"] * radial
    across = unit(np.cross(z[1], radial))
    T0, T1 = T_mid.copy(), T_mid.copy()
    T0[:3, 3] -= half * across
    T1[:3, 3] += half * across
    bent = q_c.copy()
    bent[2] += 0.2 if q3 + 0.2 <= robot.upper[2] else -0.2
    q0 = solve_pose(robot, T0, bent)
    return q_c, q0, T0, T1


_DEFAULTS: dict[str, dict[str, float]] = {
    "wrist": {"sweep": 0.35, "miss": 0.01, "duration": 4.0, "hold": 1.0},
    "shoulder": {"travel": 0.3, "miss": 0.005, "duration": 4.0, "hold": 1.0},
    "wrist-shoulder": {
        "travel": 0.3,
        "miss": 0.005,
        "sweep": 0.35,
        "wrist_miss": 0.01,
        "q5_mid": 0.1,
        "q4_shift": -0.08,
        "duration": 4.0,
        "hold": 1.0,
    },
    "elbow": {"miss": 0.02, "chord_fraction": 0.8, "duration": 4.0, "hold": 1.0},
    "wrist-end": {"sweep": 0.35, "miss": 0.0, "duration": 2.0, "hold": 2.0},
    "wrist-stay": {"sweep": 0.35, "miss": 0.01, "duration": 2.0, "hold": 2.0},
}
_TEXT = {
    "wrist": "q5 passes through its singular value: the tool turns by 2 x {sweep} rad about axis 5, the tool "
    "point held, {miss} rad off the singular orientation",
    "shoulder": "the tool moves {travel} m along a straight line that takes the wrist centre across the "
    "plane "
    "of axis 1, {miss_mm:.0f} mm to the side of it, at constant orientation",
    "wrist-shoulder": "the shoulder line with the wrist turning through q5* close to it, the midpoint at "
    "r = 0, "
    "q4 = 90 deg {q4_shift:+g} rad, q5 = q5* {q5_mid:+g} rad: s5 and s6 small together",
    "elbow": "the tool translates across the stretched arm's reach, {miss_mm:.0f} mm inside it (q3 near its "
    "singular value), at constant orientation",
    "wrist-end": "the first half of the wrist path, ending exactly on the wrist-singular pose; hold "
    "{hold:g} s",
    "wrist-stay": "the first half of the wrist path, ending at the singular pose turned by {miss} rad "
    "about the "
    "lost direction (a goal only a flip reaches); hold {hold:g} s",
}
DEWEIGHTED = {
    "wrist": "orientation",
    "shoulder": "position",
    "wrist-shoulder": "orientation",
    "elbow": "position",
    "wrist-end": "orientation",
    "wrist-stay": "orientation",
}


def _build_wrist_end(robot: Any, p: dict[str, float]) -> Iterator[Candidate]:
    q_c, q0, T0, _ = _wrist(robot, p)
    z = G.axes(robot, q_c)
    T_goal = robot.fk(q_c)
    R = np.empty((3, 3))
    _nb_exp_so3(p["miss"] * unit(np.cross(z[3], z[4])), R)
    T_goal[:3, :3] = R @ T_goal[:3, :3]
    yield q_c, q0, T0, T_goal


Candidate = tuple[FloatArray, FloatArray, FloatArray, FloatArray] | DlsikError
"""One candidate of a scenario's search: (q_c, q0, T0, T1), or why the candidate could not be built."""

# every builder yields the candidates of its search (most have one; the shoulder has a grid)
BUILDERS: dict[str, Callable[[Any, dict[str, float]], Iterator[Candidate]]] = {
    "wrist": lambda r, p: iter([_wrist(r, p)]),
    "shoulder": lambda r, p: _shoulder(r, p, False),
    "wrist-shoulder": lambda r, p: _shoulder(r, p, True),
    "elbow": lambda r, p: iter([_elbow(r, p)]),
    "wrist-end": _build_wrist_end,
    "wrist-stay": _build_wrist_end,
}


def search_scenario(
    name: str,
    robot: Any,
    candidates: Iterator[Candidate],
    make: Callable[[FloatArray, FloatArray, Any], Scenario],
    p: dict[str, float],
    eps_band: float | None,
) -> Scenario:
    """The first candidate that makes a valid scenario: the search of every scenario, 6- or 7-joint.

    Each candidate (q_c, q0, T0, T1) becomes ``make(q_c, q0, line(T0, T1, duration, hold))``; it is
    taken if its start q0 lies within the joint limits and, with ``eps_band``, if
    :func:`check_scenario` finds nothing wrong. A candidate that could not be built (a
    :class:`dlsik.DlsikError` yielded) or fails is passed over. Raises :class:`dlsik.ModelError`
    with the last candidate's reason if none is valid.
    """
    why = "no candidate"
    try:
        for c in candidates:
            if isinstance(c, DlsikError):
                why = str(c)
                continue
            q_c, q0, T0, T1 = c
            sc = make(q_c, q0, line(T0, T1, p["duration"], p["hold"]))
            if not robot.within_limits(q0):
                why = (
                    f"scenario {name!r} on {robot.name!r}: its start configuration is outside the joint "
                    f"limits ({_outside(robot, q0)})"
                )
                continue
            problem = None if eps_band is None else check_scenario(sc, eps_band)
            if problem is None:
                return sc
            why = f"scenario {name!r} on {robot.name!r}: {problem}"
    except DlsikError as exc:  # a builder that cannot even propose a candidate
        why = str(exc)
    raise ModelError(why)


def build_scenario(
    name: str, robot: Any = None, *, eps_band: float | None = None, **overrides: float
) -> Scenario:
    """The scenario ``name`` (one of :data:`ALL_SCENARIOS`) on ``robot`` (default the IRb2000).

    Path numbers are overridable by keyword. The candidates of the scenario's builder are
    searched by :func:`search_scenario` (with ``eps_band``, each is also checked by
    :func:`check_scenario`). Raises :class:`dlsik.ModelError` when the arm has no such singular
    configuration within its limits, or no valid candidate (the message says why).
    """
    check_choice(name, "scenario", ALL_SCENARIOS)
    if robot is None:
        from dlsik.model.registry import load_robot

        robot = load_robot("irb2000")
    G.check_six_joint_arm(robot)
    p = dict(_DEFAULTS[name])
    for key, value in overrides.items():
        check_choice(key, f"{name} parameter", tuple(p))
        p[key] = float(value)
    text = _TEXT[name].format(**p, miss_mm=1000 * p.get("miss", 0.0))

    def make(q_c: FloatArray, q0: FloatArray, traj: Any) -> Scenario:
        return Scenario(name, text, robot, traj, q0, q_c, DEWEIGHTED[name], p)

    return search_scenario(name, robot, BUILDERS[name](robot, p), make, p, eps_band)


def band_scale(robot: Any) -> float:
    """The arm's size against the IRb2000's: s_max(J) at the mid configurations, their ratio.

    The band (eps, lam_max) is scaled by this factor on other arms (1 on the IRb2000), since
    the singular values of J grow with the reach (docs/reproduction.md, "The band on other arms").
    """
    from dlsik.model.registry import load_robot

    def s_max(r: Any) -> float:
        return float(np.linalg.svd(r.jacobian(r.mid_configuration()), compute_uv=False)[0])

    ref = load_robot("irb2000")
    return 1.0 if robot.name == ref.name and robot.dof == ref.dof else s_max(robot) / s_max(ref)


_MEASURES: dict[str, Callable[[Any, FloatArray], float]] = {
    "wrist": G.wrist_measure,
    "shoulder": G.shoulder_measure,
    "wrist-shoulder": G.shoulder_measure,
    "elbow": G.elbow_measure,
    "wrist-end": G.wrist_measure,
    "wrist-stay": G.wrist_measure,
}


def _s_min(robot: Any, q: FloatArray) -> float:
    return float(np.linalg.svd(robot.jacobian(q), compute_uv=False)[-1])


def _outside(robot: Any, q: FloatArray) -> str:
    return ", ".join(
        f"{j} = {math.degrees(v):.0f} deg"
        for j, v, lo, hi in zip(robot.joint_names, q, robot.lower, robot.upper, strict=True)
        if not lo <= v <= hi
    )


def check_scenario(sc: Scenario, eps_band: float) -> str | None:
    """Why ``sc`` is not the experiment it claims to be on its arm (a sentence), or None if it is.

    Cheap: a few Newton solves and SVDs, no simulation (see the module's docstring). The
    variants (``wrist-end``, ``wrist-stay``) end at their closest approach,
    inside the band by design.
    """
    robot, traj, d = sc.robot, sc.trajectory, sc.parameters["duration"]
    crossing = sc.name not in VARIANTS  # the 6R crossings and the 7-joint scenario
    try:
        if crossing:
            q_mid = solve_pose(robot, traj.pose(0.5 * d), sc.q_crossing)
            q_end = solve_pose(robot, traj.pose(d), 2.0 * sc.q_crossing - sc.q0)
        else:  # the variants end at their closest approach
            q_mid = q_end = solve_pose(robot, traj.pose(d), sc.q_crossing)
    except DlsikError as exc:
        return f"the path cannot be solved exactly ({exc})"
    for label, q in (("start", sc.q0), ("singular", sc.q_crossing), ("closest", q_mid), ("end", q_end)):
        if not robot.within_limits(q):
            return f"its {label} configuration is outside the joint limits ({_outside(robot, q)})"
    s0, s_mid, s_end = _s_min(robot, sc.q0), _s_min(robot, q_mid), _s_min(robot, q_end)
    if s0 < eps_band:
        return f"the path starts inside the band (s_min = {s0:.3g} < eps = {eps_band:.3g})"
    if crossing and s_end < eps_band:
        return (
            f"the path ends inside the band and never leaves it (s_min = {s_end:.3g} < eps = {eps_band:.3g})"
        )
    if s_mid >= eps_band:
        return (
            f"the path never enters the band: its closest approach has s_min = {s_mid:.3g} >= eps = "
            f"{eps_band:.3g}"
        )
    measure = _MEASURES.get(sc.name, _s_min)  # the 7-joint scenario's singularity: s_min itself
    m0, m_mid = abs(measure(robot, sc.q0)), abs(measure(robot, q_mid))
    if m_mid > 0.25 * m0:
        return (
            f"the band is entered away from the {sc.name} singularity: its measure is {m_mid:.3g} at the "
            f"closest approach against {m0:.3g} at the start"
        )
    return None


def available_scenarios(
    robot: Any,
    names: tuple[str, ...] = ALL_SCENARIOS,
    *,
    time_scale: float = 1.0,
    eps_band: float | None = None,
) -> tuple[dict[str, Scenario], dict[str, str]]:
    """The scenarios of ``names`` valid on the arm ({name: Scenario}) and why the others are not.

    ``time_scale`` multiplies every duration and hold. With ``eps_band``, every scenario is also
    checked by :func:`check_scenario` (before any simulation); a failed build or check makes it
    not applicable, with its reason.
    """
    built, missing = {}, {}
    for name in names:
        d = _DEFAULTS[name]
        try:
            built[name] = build_scenario(
                name, robot, eps_band=eps_band, duration=d["duration"] * time_scale, hold=d["hold"] * time_scale
            )
        except np.linalg.LinAlgError as exc:  # a degenerate geometry the builders did not foresee
            missing[name] = (
                f"scenario {name!r} on {robot.name!r}: the arm's geometry is degenerate for it ({exc})"
            )
        except DlsikError as exc:
            text = str(exc)
            missing[name] = (
                text
                if (repr(name) in text or "robot" in text[:6])
                else f"scenario {name!r} on {robot.name!r}: {text}"
            )
    return built, missing
