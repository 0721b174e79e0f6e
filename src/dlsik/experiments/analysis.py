"""Numbers derived from runs for the report: band widths, convergence rates, the gain-bound advice.

- Band width: where the band (s_min < eps) is entered and left, how far the arm is from the
  singular set, in the scenario's own measure (|q5 - q5*| [deg] at the wrist, |r| [m] at the
  shoulder, |q3 - q3*| [deg] at the elbow).
- Convergence rates: the pose error of CLIK outside the band decays per sample as
  e_{k+1} = (1 - T k_p) e_k for position, so at the rate -ln(1 - T k_p) / T [1/s]; the vector
  part of the error quaternion obeys d eps/dt = -(k_o / 2) eta eps, so for small errors at
  -ln(1 - T k_o / 2) / T (docs/reproduction.md, "Convergence rates").
- Gain bound: band damping bounds |dq| <= g |v_d + K e| with the worst-case gain
  g = 1/eps if lam_max >= eps / sqrt(2), else 1 / (2 lam_max sqrt(1 - lam_max^2 / eps^2)).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.experiments import geometry as G

__all__ = ["band_width", "convergence_rates", "theory_rates", "worst_gain", "gain_advice", "command_norm"]


def _measure(sc: Any, q: FloatArray) -> tuple[float, str]:
    name = sc.name
    if name.startswith("wrist") and name != "wrist-shoulder":
        return abs(math.degrees(q[4] - sc.q_crossing[4])), "deg of q5 from its singular value"
    if name == "elbow":
        return abs(math.degrees(q[2] - sc.q_crossing[2])), "deg of q3 from its singular value"
    return abs(G.shoulder_measure(sc.robot, q)), "m of the wrist centre from the plane of axis 1"


def band_width(sc: Any, rec: Any, eps: float) -> dict[str, Any]:
    """The scenario's singular measure at every entry into and exit from the band: {"values", "unit"}."""
    inside = rec.sigma_min < eps
    edges = np.flatnonzero(inside[1:] != inside[:-1]) + 1
    vals = [_measure(sc, rec.q[k])[0] for k in edges]
    return {"values": vals, "unit": _measure(sc, rec.q[0])[1]}


def theory_rates(k_p: float, k_o: float, dt: float) -> dict[str, float]:
    """Decay rates [1/s] of |e_p| and of the quaternion error's vector part, from the discrete law."""
    return {"position": -math.log(1.0 - dt * k_p) / dt, "orientation": -math.log(1.0 - 0.5 * dt * k_o) / dt}


def convergence_rates(robot: Any, q: FloatArray, params: Any, *, error_p: float = 1e-3,
                      error_o: float = 1e-3, window: tuple[float, float] = (0.005, 0.05)) -> dict[str, float]:
    """Measured decay rates [1/s] of |e_p| and |e_o| holding the pose of q displaced by a small error.

    The arm starts at q (well conditioned, so undamped) with the goal ``error_p`` [m] and
    ``error_o`` [rad] away; the rates are least-squares slopes of ln|e| over ``window`` [s].
    """
    from dlsik import damping
    from dlsik.clik import track
    from dlsik.inverse import DampedInverse
    from dlsik.singular import InverseIteration
    from dlsik.spatial import _nb_exp_so3
    from dlsik.trajectory import Trajectory

    T = robot.fk(q)
    R = np.empty((3, 3))
    _nb_exp_so3(np.array([error_o, 0.0, 0.0]), R)
    T[:3, :3] = R @ T[:3, :3]
    T[:3, 3] += np.array([0.0, error_p, 0.0])
    traj = Trajectory.waypoints(np.stack([T, T]), [window[1] + 0.01], "quintic")
    inv = DampedInverse(schedule=damping.SigmaBand(eps=params.eps_band, lam_max=params.lam_max),
                        estimator=InverseIteration(count=2))
    rec = track(robot, traj, q, inverse=inv, gain=(params.k_p, params.k_o), dt=params.dt)
    sel = (rec.t >= window[0]) & (rec.t <= window[1])
    out = {}
    for key, e in (("position", rec.position_error_norm), ("orientation", np.linalg.norm(rec.orientation_error, axis=1))):
        slope = np.polyfit(rec.t[sel], np.log(e[sel]), 1)[0]
        out[key] = float(-slope)
    out["damped"] = float(np.max(rec.lam2))
    return out


def worst_gain(eps: float, lam_max: float) -> float:
    """max_s s / (s^2 + lam^2(s)) of the band law with (eps, lam_max) (docs/theory.md)."""
    if lam_max >= eps / math.sqrt(2.0):
        return 1.0 / eps
    return 1.0 / (2.0 * lam_max * math.sqrt(1.0 - (lam_max / eps) ** 2))


def command_norm(rec: Any, traj: Any, k_p: float, k_o: float) -> FloatArray:
    """|v_d + K e| (N,) along a recording (m and rad mixed, as J maps them)."""
    _, twists = traj.sample(rec.t)
    u = twists.copy()
    u[:, :3] += k_p * rec.position_error
    u[:, 3:] += k_o * rec.orientation_error
    return np.linalg.norm(u, axis=1)


def gain_advice(rec: Any, traj: Any, params: Any, qd_limit: float) -> dict[str, float]:
    """The (eps = lam_max, K) the gain bound guarantees feasible for this path (a sufficient condition).

    With u = v_d + K e measured along the band run, |dq|_2 <= g |u| <= qd_limit (the slowest
    joint's limit) holds if g <= qd_limit / max|u|. For lam_max = eps: eps >= max|u| / qd_limit.
    The largest K for the current band: K <= (qd_limit / g - max|v_d|) / max|e|.
    """
    _, twists = traj.sample(rec.t)
    u = command_norm(rec, traj, params.k_p, params.k_o)
    e = np.linalg.norm(np.hstack([rec.position_error, rec.orientation_error]), axis=1)
    g = worst_gain(params.eps_band, params.lam_max)
    v = float(np.linalg.norm(twists, axis=1).max())
    e_max = float(e.max())
    k_max = (qd_limit / g - v) / e_max if e_max > 0 else math.inf
    return {"max_command": float(u.max()), "max_twist": v, "max_error": e_max, "worst_gain": g,
            "eps_needed": float(u.max()) / qd_limit, "k_max": float(k_max), "qd_limit": qd_limit}
