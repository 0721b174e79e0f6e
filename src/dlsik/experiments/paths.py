"""Path construction shared by the scenarios: the crossing line, the timed line, the start solve."""

from __future__ import annotations

from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import ModelError
from dlsik.spatial import _nb_exp_so3, _nb_log_so3, _nb_pose_error
from dlsik.trajectory import Trajectory

__all__ = ["solve_pose", "line", "unit", "crossing_line"]


def solve_pose(
    robot: Any,
    T: FloatArray,
    q_guess: FloatArray,
    *,
    tol: float = 1e-13,
    iterations: int = 100,
    max_step: float = 0.05,
) -> FloatArray:
    """Newton iteration (lightly damped, log pose error, steps <= ``max_step`` [rad]) to T (4, 4)."""
    q = np.array(q_guess, dtype=np.float64)
    e = np.empty(6)
    for _ in range(iterations):
        Tq, J = robot.fk_jacobian(q)
        _nb_pose_error(Tq, T, 2, e)
        if np.abs(e).max() < tol:
            return q
        step = J.T @ np.linalg.solve(J @ J.T + 1e-12 * np.eye(6), e)
        # short steps keep Newton on the branch of q_guess (a long one can land on another)
        q = q + step * min(1.0, max_step / max(float(np.abs(step).max()), 1e-300))
    raise ModelError(
        f"scenario start pose not solved from {q_guess.tolist()}: residual {np.abs(e).max():.3g}"
    )


def line(T0: FloatArray, T1: FloatArray, duration: float, hold: float) -> Trajectory:
    """Quintic straight line (slerp for the orientation) from T0 to T1 in ``duration`` [s], then a hold."""
    return Trajectory.waypoints(np.stack([T0, T1, T1]), [duration, hold], "quintic")


def unit(x: FloatArray) -> FloatArray:
    """x / |x|; a zero vector (a degenerate geometry: parallel axes) raises :class:`dlsik.ModelError`."""
    n = float(np.linalg.norm(x))
    if not n > 1e-12:
        raise ModelError(
            f"a direction of the scenario is undefined (|x| = {n:.3g}): the arm's axes are degenerate here"
        )
    return x / n


def crossing_line(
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
