"""Numbers derived from runs for the report: band widths, convergence rates, the gain-bound advice.

- Band width: where the band (s_min < eps) is entered and left, how far the arm is from the
  singular set, in the scenario's own measure (|q5 - q5*| [deg] at the wrist, |r| [m] at the
  shoulder, |q3 - q3*| [deg] at the elbow).
- Convergence rates: the pose error of CLIK outside the band decays per sample as
  e_{k+1} = (1 - T k_p) e_k for position, so at the rate -ln(1 - T k_p) / T [1/s]; the vector
  part of the error quaternion obeys d eps/dt = -(k_o / 2) eta eps, so for small errors at
  -ln(1 - T k_o / 2) / T (docs/reproduction.md, "Convergence rates").
- Gain bound: band damping amplifies the command's component along the lost direction by at
  most the worst-case gain g = 1/eps if lam_max >= eps / sqrt(2), else
  1 / (2 lam_max sqrt(1 - lam_max^2 / eps^2)) (:func:`gain_advice`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.experiments import geometry as G

__all__ = ["band_width", "convergence_rates", "theory_rates", "worst_gain", "gain_advice"]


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


def theory_rates(
    k_p: float, k_o: float, dt: float, orientation_error: str = "quaternion"
) -> dict[str, float]:
    """Decay rates [1/s] of |e_p| and of the orientation error, from the discrete law.

    The quaternion error's vector part converges at about k_o / 2, the angle-axis error at k_o.
    """
    c = 0.5 if orientation_error == "quaternion" else 1.0
    return {"position": -math.log(1.0 - dt * k_p) / dt, "orientation": -math.log(1.0 - c * dt * k_o) / dt}


def convergence_rates(
    robot: Any,
    q: FloatArray,
    params: Any,
    *,
    error_p: float = 1e-3,
    error_o: float = 1e-3,
    window: tuple[float, float] = (0.005, 0.05),
) -> dict[str, float]:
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
    inv = DampedInverse(
        schedule=damping.SigmaBand(eps=params.eps_band, lam_max=params.lam_max),
        estimator=InverseIteration(count=2, certify=0.0),
    )
    rec = track(robot, traj, q, inverse=inv, gain=(params.k_p, params.k_o), dt=params.dt)
    sel = (rec.t >= window[0]) & (rec.t <= window[1])
    out = {}
    for key, e in (
        ("position", rec.position_error_norm),
        ("orientation", np.linalg.norm(rec.orientation_error, axis=1)),
    ):
        slope = np.polyfit(rec.t[sel], np.log(e[sel]), 1)[0]
        out[key] = float(-slope)
    out["damped"] = float(np.max(rec.lam2))
    return out


def worst_gain(eps: float, lam_max: float) -> float:
    """max_s s / (s^2 + lam^2(s)) of the band law with (eps, lam_max) (docs/theory.md)."""
    if lam_max >= eps / math.sqrt(2.0):
        return 1.0 / eps
    return 1.0 / (2.0 * lam_max * math.sqrt(1.0 - (lam_max / eps) ** 2))


def _split(robot: Any, rec: Any, traj: Any, eps: float) -> Callable[[float], tuple[FloatArray, FloatArray]]:
    """For a gain k, per sample and joint (N, n): the bound on |dq_i| from the directions outside
    the band, and the factor that multiplies the worst-case gain g for those inside it.

    With J = U S V^T and the command u = v_d + k e, c = U^T u. A direction with s_j >= eps has
    gain s_j / (s_j^2 + lam^2) <= 1 / s_j; one with s_j < eps at most g. By the triangle
    inequality |dq_i| <= sum_{s_j >= eps} |c_j| |V_ij| / s_j + g sum_{s_j < eps} |c_j| |V_ij|.
    The decompositions along the recording do not depend on k: they are computed once, here.
    """
    _, twists = traj.sample(rec.t)
    err = np.hstack([rec.position_error, rec.orientation_error])
    U, S, Vt = np.linalg.svd(robot.jacobian(rec.q))
    outside = S >= eps
    S_out = np.where(outside, S, 1.0)
    absV = np.abs(Vt)

    def at(k: float) -> tuple[FloatArray, FloatArray]:
        c = np.abs(np.einsum("kij,ki->kj", U, twists + k * err))
        a = np.einsum("kj,kjn->kn", np.where(outside, c / S_out, 0.0), absV)
        b = np.einsum("kj,kjn->kn", np.where(outside, 0.0, c), absV)
        return a, b

    return at


def gain_advice(robot: Any, rec: Any, traj: Any, params: Any) -> dict[str, float]:
    """The band (eps = lam_max) and the gain K that the worst-case gain bound keeps within the limits.

    Per sample and joint, |dq_i| <= a_i + g b_i (see :func:`_split`, directions split at the
    current eps); every joint stays within its limit l_i if g <= (l_i - a_i) / b_i at every
    sample, so eps = lam_max >= 1 / g_max (0 and inf when the directions outside the band alone
    exceed a limit). ``k_max``: the largest K (on a grid, 1 to 1000 1/s) whose command
    v_d + K e keeps that bound at the current band, with the errors e of this run (K = k_p).
    A sufficient condition, not a necessary one.
    """
    lim = robot.velocity_limits
    split = _split(robot, rec, traj, params.eps_band)

    def g_max(k: float) -> float:
        a, need = split(k)
        room = lim[None, :] - a
        if np.any(room <= 0):
            return 0.0
        with np.errstate(divide="ignore"):
            return float(np.min(np.where(need > 0, room / need, np.inf)))

    g_now = worst_gain(params.eps_band, params.lam_max)
    gm = g_max(params.k_p)
    ks = np.geomspace(1.0, 1000.0, 61)
    ok = [float(k) for k in ks if g_max(float(k)) >= g_now]
    return {
        "worst_gain": g_now,
        "max_gain": gm,
        "eps_needed": (1.0 / gm) if gm > 0 else math.inf,
        "k_max": max(ok) if ok else 0.0,
    }
