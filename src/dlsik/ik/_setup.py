"""Boundary checks and per-robot kernel arrays of position IK (validated once, here)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.errors import InputError
from dlsik.ik._kernels import project_rows
from dlsik.ik._targets import POSITION_MAX, POSITION_ONLY, as_poses, check_position_range
from dlsik.model import Robot
from dlsik.model.tree import require_chain
from dlsik.validation import check_array, check_int, check_pose, check_scalar

__all__ = [
    "DEFAULT_WEIGHTS", "Chain", "chain_of", "check_target", "check_targets", "check_weights", "check_q0",
    "check_budgets",
]

_F64 = np.dtype(np.float64)
POSE_TOL = 1e-6  # as dlsik.validation.check_pose: orthonormality and det within this


@dataclass(frozen=True)
class Chain:
    """What the kernels need of a robot (see :func:`dlsik.ik._kernels.solve_attempts`).

    ``limits`` (4, n): clamping bounds lower, upper, then the sampling box of the restarts
    (the limits, or [-pi, pi] for unbounded joints). ``wrap`` (n,): 1 for revolute joints
    without limits (continuous), wrapped to (-pi, pi]. ``origin`` (3,) and ``reach`` [m]:
    a ball centred at the first joint frame's origin that contains every reachable tip
    position (sum of the link translations plus the prismatic strokes).
    """

    robot: Robot
    F: FloatArray
    jtype: IntArray
    limits: FloatArray
    wrap: IntArray
    q_mid: FloatArray
    origin: FloatArray
    reach: float


def chain_of(robot: Any) -> Chain:
    """The kernel arrays of ``robot``, kept on the robot (robots are immutable; not pickled)."""
    if not isinstance(robot, Robot):
        raise InputError(f"robot: expected a dlsik.Robot, got {type(robot).__name__}")
    hit = robot._cache.get("ik.chain")
    if hit is not None:
        return hit
    require_chain(robot, "a single target (give solve_ik and solve_ik_batch a dict {tip: target})")
    F, jtype = robot.chain
    lower, upper = robot.lower, robot.upper
    wrap = (jtype == 0) & ~np.isfinite(lower) & ~np.isfinite(upper)
    lo = np.where(np.isfinite(lower), lower, -math.pi)
    hi = np.where(np.isfinite(upper), upper, math.pi)
    limits = np.ascontiguousarray(np.stack([lower, upper, lo, hi]))
    stroke = np.where(jtype == 1, np.maximum(np.abs(lo), np.abs(hi)), 0.0)
    if np.any((jtype == 1) & ~(np.isfinite(lower) & np.isfinite(upper))):
        reach = math.inf  # an unbounded prismatic joint reaches anywhere along its axis
    else:
        reach = float(np.linalg.norm(F[1:, :3, 3], axis=1).sum() + stroke.sum())
    chain = Chain(robot, F, jtype, limits, wrap.astype(np.int64), robot.mid_configuration().copy(),
                  np.array(F[0, :3, 3]), reach)
    robot._cache["ik.chain"] = chain
    return chain


@nb.njit(cache=True)
def _is_pose(T: FloatArray, tol: float) -> bool:
    """Fast accept of a finite (4, 4) transform with orthonormal rotation, det +1, last row 0001."""
    for i in range(4):
        for j in range(4):
            if not math.isfinite(T[i, j]):
                return False
    if abs(T[0, 3]) > POSITION_MAX or abs(T[1, 3]) > POSITION_MAX or abs(T[2, 3]) > POSITION_MAX:
        return False  # the slow path raises RangeError
    if abs(T[3, 0]) > tol or abs(T[3, 1]) > tol or abs(T[3, 2]) > tol or abs(T[3, 3] - 1.0) > tol:
        return False
    for i in range(3):
        for j in range(3):
            s = T[0, i] * T[0, j] + T[1, i] * T[1, j] + T[2, i] * T[2, j]
            if abs(s - (1.0 if i == j else 0.0)) > tol:
                return False
    det = (T[0, 0] * (T[1, 1] * T[2, 2] - T[1, 2] * T[2, 1])
           - T[0, 1] * (T[1, 0] * T[2, 2] - T[1, 2] * T[2, 0])
           + T[0, 2] * (T[1, 0] * T[2, 1] - T[1, 1] * T[2, 0]))
    return abs(det - 1.0) <= tol


def check_target(target: Any, *, xyzw: bool = False) -> tuple[FloatArray, bool]:
    """The target pose (4, 4) and whether it is a position only (see :mod:`dlsik.ik._targets`).

    A fast path for a C-contiguous float64 (4, 4); (3,) and (7,) targets become poses.
    """
    if (type(target) is np.ndarray and target.dtype == _F64 and target.shape == (4, 4)
            and target.flags.c_contiguous and target.flags.writeable and _is_pose(target, POSE_TOL)):
        return target, False
    built = as_poses(target, "target", batch=False, xyzw=xyzw)
    if built is not None:
        return built[0][0], built[1]
    T = _writable(check_pose(target, "target"))
    check_position_range(T[None, :3, 3], "target")
    return T, False


@nb.njit(cache=True)
def _are_poses(T: FloatArray, tol: float) -> bool:
    """:func:`_is_pose` of every T[b] of a batch (B, 4, 4)."""
    for b in range(T.shape[0]):
        if not _is_pose(T[b], tol):
            return False
    return True


def check_targets(targets: Any, *, xyzw: bool = False) -> tuple[FloatArray, bool]:
    """A batch of target poses (B, 4, 4) from (B, 4, 4), (B, 3) or (B, 7); position-only flag.

    A fast path for a C-contiguous writable float64 (B, 4, 4) (compiled: the checks of
    :func:`dlsik.validation.check_pose` on whole arrays cost about 1 us per pose, as much as
    a fifth of a batch's wall clock for a 6-joint arm on two cores)."""
    if (type(targets) is np.ndarray and targets.dtype == _F64 and targets.ndim == 3 and targets.shape[1:] == (4, 4)
            and targets.flags.c_contiguous and targets.flags.writeable and _are_poses(targets, POSE_TOL)):
        return targets, False
    built = as_poses(targets, "targets", batch=True, xyzw=xyzw)
    if built is not None:
        return built
    T = _writable(check_pose(targets, "targets", batch=True))
    check_position_range(T[:, :3, 3], "targets")
    return T, False


def _writable(a: FloatArray) -> FloatArray:
    """The kernels are compiled for writable arrays: a read-only input is copied (not retyped)."""
    return a if a.flags.writeable else a.copy()


# Default task weights: 1 rad of rotation error costs as much as sqrt(0.1) = 0.32 m of position
# error. They shape the path only (success is judged by pos_tol and rot_tol); on the TRAC-IK
# protocol this cuts the mean iterations by about 20 % against all-ones (benchmarks/ik.py).
DEFAULT_WEIGHTS = np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])


@nb.njit(cache=True)
def _weights_max(w: FloatArray) -> float:
    """max w_i of valid weights (finite, >= 0, one > 0), else -1."""
    big = 0.0
    for v in w:
        if not (math.isfinite(v) and v >= 0.0):
            return -1.0
        big = max(big, v)
    return big if big > 0.0 else -1.0


def check_weights(weights: Any, *, position_only: bool = False) -> FloatArray:
    """Task weights (6,) [position x y z; rotation x y z], each finite and >= 0, not all 0.

    Returned divided by their largest entry, so the solve does not depend on their overall
    scale (the damping mu and the stall thresholds are absolute numbers in units of E).
    ``None`` gives the defaults, or position-only weights for a position target.
    """
    if weights is None:
        return POSITION_ONLY if position_only else DEFAULT_WEIGHTS
    if (type(weights) is np.ndarray and weights.dtype == _F64 and weights.shape == (6,)
            and weights.flags.c_contiguous and weights.flags.writeable):  # one compiled layout
        big = _weights_max(weights)
        if big == 1.0:
            return weights
        if big > 0.0:
            return weights / big
    w = check_array(weights, "weights", [(6,)])
    if np.any(w < 0.0):
        raise InputError(f"weights: expected 6 values >= 0, got {w.tolist()}")
    if not np.any(w > 0.0):
        raise InputError("weights: expected at least one positive weight, got all zero")
    return w / w.max()


def check_q0(q0: Any, chain: Chain, batch: int | None = None) -> FloatArray:
    """Start configuration (n,) (or (B, n) for a batch), projected into the limits.

    Bounded joints are clamped into [lower, upper], continuous ones wrapped to (-pi, pi]
    (the kernels' projection). Returns a new array (or the robot's cached mid configuration).
    """
    n = chain.F.shape[0] - 1
    if q0 is None:
        q = chain.q_mid
        return q if batch is None else np.repeat(q[None], batch, axis=0)
    if type(q0) is np.ndarray and q0.dtype == _F64 and q0.shape == (n,) and batch is None:
        q = q0.copy()
    else:
        shapes: list[tuple[int | None, ...]] = [(n,)] if batch is None else [(n,), (batch, n)]
        q = check_array(q0, "q0", shapes)
        q = np.array(np.broadcast_to(q, (batch, n)) if batch is not None else q, order="C")  # one kernel layout
    if not project_rows(q.reshape(-1, n), chain.limits[0], chain.limits[1], chain.wrap):
        check_array(q, "q0")  # raises NonFiniteError naming the entry
    return q


def _check_pos(value: Any, name: str) -> float:
    if type(value) is float and 0.0 < value < math.inf:
        return value
    return check_scalar(value, name, low=0.0, low_open=True)


def _check_count(value: Any, name: str, low: int, high: int | None = None) -> int:
    if type(value) is int and value >= low and (high is None or value <= high):
        return value
    return check_int(value, name, low=low, high=high)


def check_budgets(
    pos_tol: Any, rot_tol: Any, max_iterations: Any, restarts: Any, seed: Any, attempt_iterations: Any
) -> tuple[float, float, int, int, int, int]:
    """Tolerances > 0 and integer budgets; seed an integer in [0, 2**63)."""
    return (
        _check_pos(pos_tol, "pos_tol"),
        _check_pos(rot_tol, "rot_tol"),
        _check_count(max_iterations, "max_iterations", 1),
        _check_count(restarts, "restarts", 0),
        _check_count(seed, "seed", 0, 2**63 - 1),
        _check_count(attempt_iterations, "attempt_iterations", 1),
    )
