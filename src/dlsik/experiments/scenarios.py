"""The named scenarios of the IRb2000 reproduction (docs/theory.md section 7).

Every scenario is a straight-line tip motion (quintic timing, then a hold at the goal) that
passes *near* a singular configuration q_c, built in three steps:

1. a path that crosses the singularity smoothly: with q_c singular, the exact motion through it
   exists when the path goes along a direction the arm can still produce there (for the wrist:
   a rotation about axis 5 with q5 passing through 0; for the shoulder: the wrist centre moving
   in the arm's plane over the top of axis 1);
2. a small *miss*: the path is shifted off the singular set by ``miss`` (a rotation about the
   lost wrist direction m = z4 x z5 [rad], a lateral offset of the wrist centre from axis 1
   [m]);
3. the consequence, which the methods are compared on: following the shifted path exactly
   needs a flip (q4 and q6 by about pi at the wrist, q1 by about pi at the shoulder) in the
   short time the path spends near the singularity, at a joint speed of about
   (path speed) / miss -- far above the speed limits -- while a damped solution keeps its
   joints and passes through the singularity itself (q5 = 0, or r = 0 at the shoulder) with an
   error of about ``miss``, which feedback removes afterwards.

q0 solves the start pose exactly (to 1e-13), on the branch of q_c's neighbourhood.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import ModelError
from dlsik.spatial import _nb_exp_so3, _nb_log_so3, _nb_pose_error
from dlsik.trajectory import Trajectory
from dlsik.validation import check_choice

__all__ = ["Scenario", "SCENARIOS", "build_scenario", "solve_pose", "shoulder_radius"]

SCENARIOS: tuple[str, ...] = ("wrist", "shoulder", "wrist-shoulder")
A2, A3, D4 = 0.71, 0.125, 0.85  # docs/theory.md section 8


@dataclass(frozen=True)
class Scenario:
    """A named experiment: robot, trajectory and start configuration.

    Attributes:
        name: ``"wrist"``, ``"shoulder"`` or ``"wrist-shoulder"``.
        description: one sentence for the report.
        robot: the IRb2000 model.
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
    trajectory: Trajectory
    q0: FloatArray
    q_crossing: FloatArray
    deweighted: str
    parameters: dict[str, float] = field(default_factory=dict)


def shoulder_radius(q: FloatArray) -> FloatArray:
    """r = a2 sin q2 + a3 sin(q2+q3) + d4 cos(q2+q3) [m] (docs/theory.md section 8): 0 on the shoulder singularity."""
    q = np.asarray(q)
    return A2 * np.sin(q[..., 1]) + A3 * np.sin(q[..., 1] + q[..., 2]) + D4 * np.cos(q[..., 1] + q[..., 2])


def _shoulder_q3(q2: float) -> float:
    rho, beta = math.hypot(A3, D4), math.atan2(D4, A3)
    return math.asin(-A2 * math.sin(q2) / rho) - beta - q2


def solve_pose(robot: Any, T: FloatArray, q_guess: FloatArray, *, tol: float = 1e-13,
               iterations: int = 100) -> FloatArray:
    """Newton iteration (lightly damped, log pose error) from ``q_guess`` to the pose T (4, 4)."""
    q = np.array(q_guess, dtype=np.float64)
    e = np.empty(6)
    for _ in range(iterations):
        Tq, J = robot.fk_jacobian(q)
        _nb_pose_error(Tq, T, 2, e)
        if np.abs(e).max() < tol:
            return q
        q = q + J.T @ np.linalg.solve(J @ J.T + 1e-12 * np.eye(6), e)
    raise ModelError(f"scenario start pose not solved from {q_guess.tolist()}: residual {np.abs(e).max():.3g}")


def _axes(robot: Any, q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Axis 2 (normal to the arm's plane), axes 4 and 5, and the wrist centre at q (base frame)."""
    F = robot.frames(q)
    return F[1][:3, 2], F[3][:3, 2], F[4][:3, 2], F[4][:3, 3]


def _line(T0: FloatArray, T1: FloatArray, duration: float, hold: float) -> Trajectory:
    return Trajectory.waypoints(np.stack([T0, T1, T1]), [duration, hold], "quintic")


def _unit(x: FloatArray) -> FloatArray:
    return x / np.linalg.norm(x)


def _crossing_line(
    robot: Any, q_c: FloatArray, xi: FloatArray, miss_p: FloatArray, miss_w: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Start pose, goal pose and q0 of a line through the pose of q_c displaced by the miss.

    ``xi`` (6,) is the whole displacement [m; rad] as a twist at q_c; it must lie in the range of
    J(q_c) (a motion the singular arm can make), so that with zero miss the line crosses the
    singularity smoothly. The end points are fk(q_c -+ dq), dq = J(q_c)^+ xi / 2 (their chord is
    J dq to third order), then moved rigidly so that the line's midpoint is exactly
    (p_c + miss_p, exp(S(miss_w)) R_c).
    """
    T_c, J = robot.fk_jacobian(q_c)
    dq = np.linalg.pinv(J, rcond=1e-9) @ (0.5 * xi)
    qa, qb = q_c - dq, q_c + dq
    Ta, Tb = robot.fk(qa), robot.fk(qb)
    w = np.empty(3)
    _nb_log_so3(np.ascontiguousarray(Tb[:3, :3] @ Ta[:3, :3].T), w)
    R_half = np.empty((3, 3))
    _nb_exp_so3(0.5 * w, R_half)
    R_mid = R_half @ Ta[:3, :3]
    R_miss = np.empty((3, 3))
    _nb_exp_so3(np.asarray(miss_w, dtype=np.float64), R_miss)
    C = R_miss @ T_c[:3, :3] @ R_mid.T
    shift = T_c[:3, 3] + miss_p - 0.5 * (Ta[:3, 3] + Tb[:3, 3])
    for T in (Ta, Tb):
        T[:3, :3] = C @ T[:3, :3]
        T[:3, 3] += shift
    return Ta, Tb, solve_pose(robot, Ta, qa)


def _wrist(robot: Any, p: dict[str, float]) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The tool turns by 2 ``sweep`` about axis 5 (q5 through 0), tool point fixed; miss about m = z4 x z5."""
    q_c = np.array([0.2, 0.3, 0.1, 0.4, 0.0, 0.1])
    _, z4, z5, _ = _axes(robot, q_c)
    xi = np.concatenate([np.zeros(3), -2.0 * p["sweep"] * z5])
    T0, T1, q0 = _crossing_line(robot, q_c, xi, np.zeros(3), p["miss"] * _unit(np.cross(z4, z5)))
    return q_c, q0, T0, T1


def _shoulder(robot: Any, p: dict[str, float], both: bool) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The wrist centre moves ``travel`` along the arm's plane over axis 1, ``miss`` [m] to its side.

    ``both``: the wrist turns by 2 ``sweep`` about axis 5 at the same time, ``wrist_miss`` [rad]
    about m = z4 x z5, and the line's midpoint is the pose of q_c with r = 0, q4 = 90 deg +
    ``q4_shift``, q5 = ``q5_mid`` (both shifts 0: the rank-4 configuration, two singular values
    0 at once). Why shift them: near that configuration the two small singular values are those
    of a 2 x 2 block that is, to first order (left/right singular bases of the rank-4 J),

        M = [[1.029 dq2 + 0.581 dq3, 0], [-0.258 dq4 + 0.176 dq5, 0.399 dq5]]

    (shoulder-type: r, wrist-type: q5). Its two singular values are equal only where the
    coupling -0.258 dq4 + 0.176 dq5 vanishes *and* the diagonal entries have equal size: two
    conditions, so a generic path (the unshifted one) meets only an avoided crossing (gap about
    the coupling, 1.2e-2 there). The default shifts were chosen numerically (exact SVD along the
    damped run) so that the damped path meets both conditions at once at s5 = s6 = 0.009 < eps.
    """
    if both:
        q4, q5 = math.pi / 2 + p["q4_shift"], p["q5_mid"]
        q_c = np.array([0.0, -0.6, _shoulder_q3(-0.6), q4, q5, -q4])
    else:
        q_c = np.array([0.0, -0.6, _shoulder_q3(-0.6), 0.0, 0.5, 0.0])
    y, z4, z5, wc = _axes(robot, q_c)
    T_c = robot.fk(q_c)
    along = _unit(np.cross(y, np.array([0.0, 0.0, 1.0])))  # horizontal, in the arm's plane
    v_w = -p["travel"] * along
    omega = -2.0 * p.get("sweep", 0.0) * z5 if both else np.zeros(3)
    # tool-point displacement of a wrist-centre displacement v_w with the wrist turning by omega
    xi = np.concatenate([v_w + np.cross(omega, T_c[:3, 3] - wc), omega])
    miss_w = p["wrist_miss"] * _unit(np.cross(z4, z5)) if both else np.zeros(3)
    T0, T1, q0 = _crossing_line(robot, q_c, xi, p["miss"] * _unit(y), miss_w)
    return q_c, q0, T0, T1


_DEFAULTS: dict[str, dict[str, float]] = {
    "wrist": {"sweep": 0.35, "miss": 0.01, "duration": 4.0, "hold": 1.0},
    "shoulder": {"travel": 0.3, "miss": 0.005, "duration": 4.0, "hold": 1.0},
    "wrist-shoulder": {"travel": 0.3, "miss": 0.005, "sweep": 0.35, "wrist_miss": 0.01, "q5_mid": 0.1,
                       "q4_shift": -0.08, "duration": 4.0, "hold": 1.0},
}
_TEXT = {
    "wrist": "q5 passes through 0: the tool turns by 2 x {sweep} rad about axis 5, the tool point "
             "held, {miss} rad off the singular orientation",
    "shoulder": "the tool moves {travel} m along a straight line that takes the wrist centre across "
                "axis 1, {miss_mm:.0f} mm to the side of it, at constant orientation",
    "wrist-shoulder": "the shoulder line with the wrist turning through q5 = 0 close to it, the line's midpoint "
                      "at r = 0, q4 = 90 deg {q4_shift:+g} rad, q5 = {q5_mid:g} rad: s5 and s6 small together, "
                      "timed so that the wrist-type and the shoulder-type value become equal while both are small",
}


def build_scenario(name: str, robot: Any = None, **overrides: float) -> Scenario:
    """The scenario ``name`` (one of :data:`SCENARIOS`), its path numbers overridable by keyword."""
    check_choice(name, "scenario", SCENARIOS)
    if robot is None:
        from dlsik.model.registry import load_robot

        robot = load_robot("irb2000")
    p = dict(_DEFAULTS[name])
    for key, value in overrides.items():
        check_choice(key, f"{name} parameter", tuple(p))
        p[key] = float(value)
    if name == "wrist":
        q_c, q0, T0, T1 = _wrist(robot, p)
        dew = "orientation"
    elif name == "shoulder":
        q_c, q0, T0, T1 = _shoulder(robot, p, False)
        dew = "position"
    else:
        q_c, q0, T0, T1 = _shoulder(robot, p, True)
        dew = "orientation"
    text = _TEXT[name].format(**p, travel_mm=1000 * p.get("travel", 0.0), miss_mm=1000 * p.get("miss", 0.0))
    traj = _line(T0, T1, p["duration"], p["hold"])
    return Scenario(name, text, robot, traj, q0, q_c, dew, p)
