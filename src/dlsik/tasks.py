"""Lower-priority tasks of a servo step, solved in the null space of the tasks above them.

Pass a list to ``dlsik.Clik(..., tasks=[...])`` or ``dlsik.track(..., tasks=[...])``, highest
priority first, all below the main frame task (docs/servo.md). Each level i is solved by damped
least squares on its projected Jacobian J_i P_i, with its own damping schedule (``damping``)
on that matrix's smallest relevant singular value, so that a conflict with the levels above
(an algorithmic singularity) cannot make the speeds race:

- :class:`Posture`: J = diag(w), v = k w (q_rest - q) (a rest configuration);
- :class:`JointLimitDistance`: J = I on the bounded joints, v = -k dH/dq,
  H = 1/2 sum_j ((q_j - mid_j) / half_j)^2 (the distance to the joint limits);
- :class:`SingularityAvoidance`: one row g^T with g = d sigma_min / dq of the main Jacobian
  (or d w / dq, w the manipulability), v = k |g|^2 (the rate of a gradient ascent);
- :class:`Frame`: the pose (or position) of a named link that is not a tip (an elbow, a camera),
  J = the link's geometric Jacobian, v = v_d + K e (its own closed loop), on a chain or a tree;
- :class:`Custom`: any Jacobian with a desired velocity (a second frame, an elbow point, ...).

Tips of a kinematic tree at lower priority (``Clik(tree, priority=[[...], [...]])``) are frame
levels of the same kind, placed above these tasks (docs/trees.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.damping import Constant, Schedule, SigmaBand, VelocityBound
from dlsik.errors import InputError, ShapeError
from dlsik.validation import check_array, check_choice, check_pose, check_scalar

__all__ = ["Task", "Posture", "JointLimitDistance", "SingularityAvoidance", "Frame", "Custom",
           "sigma_min_gradient", "measure_gradient"]

_LEVEL_SCHEDULES = (Constant, SigmaBand, VelocityBound)


def _default_damping() -> Schedule:
    return SigmaBand(eps=0.04, lam_max=0.04)


def _check_common(task: Any) -> None:
    check_scalar(task.gain, "gain", low=0.0)
    if not isinstance(task.damping, _LEVEL_SCHEDULES):
        raise InputError(f"damping: expected a Constant, SigmaBand or VelocityBound schedule, got "
                         f"{type(task.damping).__name__}")


class Task:
    """A lower-priority task: its kind, row count and data for the compiled step (internal)."""

    gain: float
    damping: Schedule

    def _encode(self, robot: Any, limits: Any = None) -> tuple[int, int, FloatArray, int]:
        """(kind, m, data, option) for ``robot`` (and the JointLimits enforced, or None); raises
        for a task that does not fit them."""
        raise NotImplementedError


@dataclass(frozen=True)
class Posture(Task):
    """Pull towards a rest configuration: J = diag(w), v = gain * w * (q_rest - q).

    Args:
        q_rest: the rest configuration (n,) [rad]; None: the configuration at the first cycle
            after ``reset()`` (hold the start posture).
        gain: k [1/s], >= 0.
        weights: w (n,), >= 0 (0 leaves a joint out); None: all ones.
        damping: the level's damping schedule (default SigmaBand(eps=0.04, lam_max=0.04)).
    """

    q_rest: ArrayLike | None = None
    gain: float = 1.0
    weights: ArrayLike | None = None
    damping: Schedule = field(default_factory=_default_damping)

    def __post_init__(self) -> None:
        _check_common(self)
        if self.weights is not None:
            w = check_array(self.weights, "weights", [(None,)])
            if np.any(w < 0.0) or not np.any(w > 0.0):
                raise InputError(f"weights: expected weights >= 0, at least one > 0, got {w.tolist()}")

    def _encode(self, robot: Any, limits: Any = None) -> tuple[int, int, FloatArray, int]:
        from dlsik.clik._levels import POSTURE

        n = robot.dof
        w = np.ones(n) if self.weights is None else check_array(self.weights, "weights", [(n,)])
        rest = np.zeros(n) if self.q_rest is None else check_array(self.q_rest, "q_rest", [(n,)])
        idx = np.flatnonzero(w > 0.0)
        flag = 0.0 if self.q_rest is None else 1.0
        return POSTURE, idx.size, np.concatenate(([flag], rest, idx, w[idx])), 0


@dataclass(frozen=True)
class JointLimitDistance(Task):
    """Stay away from the position limits: descent of H = 1/2 sum ((q_j - mid_j) / half_j)^2 over
    the joints with finite limits (those enforced by the step, else robot.lower, robot.upper);
    J = I on those joints.

    Args:
        gain: k [rad^2/s], >= 0.
        damping: the level's damping schedule.
    """

    gain: float = 1.0
    damping: Schedule = field(default_factory=_default_damping)

    def __post_init__(self) -> None:
        _check_common(self)

    def _encode(self, robot: Any, limits: Any = None) -> tuple[int, int, FloatArray, int]:
        from dlsik.clik._levels import JOINT_LIMITS

        lower, upper = (robot.lower, robot.upper) if limits is None else (limits.lower, limits.upper)
        idx = np.flatnonzero(np.isfinite(lower) & np.isfinite(upper) & (upper > lower))
        if idx.size == 0:
            raise InputError(f"tasks: JointLimitDistance needs joints with finite limits; robot {robot.name!r} has none")
        mid = 0.5 * (lower[idx] + upper[idx])
        half = 0.5 * (upper[idx] - lower[idx])
        return JOINT_LIMITS, idx.size, np.concatenate((idx, mid, half)), 0


@dataclass(frozen=True)
class SingularityAvoidance(Task):
    """Raise the main Jacobian's smallest singular value (or its manipulability).

    One row g^T, g = d sigma_min / dq = u_min^T (dJ/dq_k) v_min (closed form, see
    docs/servo.md), with desired rate v = gain * |g|^2. The singular vectors come from the
    step's own eigen-decomposition of J J^T (exact to rounding, warm-started each cycle).

    Args:
        gain: k [1/s], >= 0.
        measure: ``"sigma_min"`` or ``"manipulability"`` (w = sqrt(det J J^T)).
        damping: the level's damping schedule.
    """

    gain: float = 10.0
    measure: Literal["sigma_min", "manipulability"] = "sigma_min"
    damping: Schedule = field(default_factory=_default_damping)

    def __post_init__(self) -> None:
        _check_common(self)
        check_choice(self.measure, "measure", ("sigma_min", "manipulability"))

    def _encode(self, robot: Any, limits: Any = None) -> tuple[int, int, FloatArray, int]:
        from dlsik.clik._levels import MANIPULABILITY, SIGMA_MIN, SINGULARITY

        return SINGULARITY, 1, np.zeros(0), SIGMA_MIN if self.measure == "sigma_min" else MANIPULABILITY


def _frame_gain(gain: Any) -> tuple[float, float]:
    """``(k_p, k_o)`` [1/s] of a frame task from a pair or one number (both >= 0)."""
    if isinstance(gain, (int, float, np.integer, np.floating)) and not isinstance(gain, bool):
        pair: tuple[Any, ...] = (gain, gain)
    else:
        try:
            pair = tuple(gain)
        except TypeError:
            raise InputError(f"gain: expected (k_p, k_o) or one number, got {type(gain).__name__}") from None
        if len(pair) != 2:
            raise InputError(f"gain: expected (k_p, k_o) or one number, got {len(pair)} values")
    return check_scalar(pair[0], "gain k_p", low=0.0), check_scalar(pair[1], "gain k_o", low=0.0)


def _frame_data(kp: float, ko: float, rows: int, count: int) -> FloatArray:
    """A frame level's data: k_p, k_o, rows per body, the body count, then one slot per body
    (filled by the servo step's packing, :class:`dlsik.clik.servo.Servo`)."""
    return np.concatenate(([kp, ko, float(rows), float(count)], np.full(count, -1.0)))


@dataclass(frozen=True)
class Frame(Task):
    """Hold or reach a pose of a named link (a frame that is not a tip: an elbow, a camera).

    J = the link's geometric Jacobian (6, n) over all joints (zero for joints off its path),
    v = twist + K e with e = [p_d - p; e_o] (as the main task, with this task's gain); with
    ``position_only`` the first three rows (3, n) and v = twist[:3] + k_p e_p. Solved as a
    lower level in the null space of the levels above, damped by its own schedule on its
    projected Jacobian's smallest singular value (docs/servo.md).

    Args:
        link: a name of ``robot.frame_names`` (a link of the chain or of the tree).
        target: the desired pose (4, 4) in the base frame; None: the link's pose at the first
            cycle after ``reset()`` (hold it).
        twist: the desired twist (6,) [m/s; rad/s] (feed-forward); None: zero.
        gain: ``(k_p, k_o)`` [1/s] or one number for both, >= 0.
        position_only: only the link's position (3 rows).
        damping: the level's damping schedule.
    """

    link: str
    target: ArrayLike | None = None
    twist: ArrayLike | None = None
    gain: Any = (10.0, 10.0)
    position_only: bool = False
    damping: Schedule = field(default_factory=_default_damping)

    def __post_init__(self) -> None:
        if not isinstance(self.link, str):
            raise InputError(f"link: expected a frame name (str), got {type(self.link).__name__} {self.link!r}")
        _frame_gain(self.gain)
        if not isinstance(self.damping, _LEVEL_SCHEDULES):
            raise InputError(f"damping: expected a Constant, SigmaBand or VelocityBound schedule, got "
                             f"{type(self.damping).__name__}")
        if not isinstance(self.position_only, bool):
            raise InputError(f"position_only: expected True or False, got {self.position_only!r}")
        if self.target is not None:
            check_pose(self.target, "target")
        if self.twist is not None:
            check_array(self.twist, "twist", [(6,)])

    @property
    def links(self) -> tuple[str, ...]:
        """The frames this level tracks (one)."""
        return (self.link,)

    def pose_target(self) -> FloatArray | None:
        """The target (4, 4) as float64, or None (hold the first cycle's pose)."""
        return None if self.target is None else check_pose(self.target, "target")

    def twist_target(self) -> FloatArray:
        """The feed-forward twist (6,)."""
        return np.zeros(6) if self.twist is None else check_array(self.twist, "twist", [(6,)])

    def _encode(self, robot: Any, limits: Any = None) -> tuple[int, int, FloatArray, int]:
        from dlsik.clik._levels import FRAME

        if self.link not in robot.frame_names:
            from dlsik.model._frames import unknown_frame

            raise unknown_frame(self.link, robot.name, tuple(robot.frame_names))
        kp, ko = _frame_gain(self.gain)
        rows = 3 if self.position_only else 6
        return FRAME, rows, _frame_data(kp, ko, rows, 1), 0


def _value_at(fn: Any, q: FloatArray) -> Any:
    return fn(q) if callable(fn) else fn


@dataclass(frozen=True)
class Custom(Task):
    """Any task: a Jacobian (m, n) and a desired velocity (m,), constants or functions of q.

    Both are evaluated in Python each cycle (the only part of the step outside the compiled
    call), e.g. ``Custom(lambda q: robot.jacobian(q, frame="panda_link4")[:3], np.zeros(3))``
    to hold an elbow point still.

    Args:
        jacobian: an array (m, n) or a function q -> (m, n).
        velocity: an array (m,) or a function q -> (m,) [task units / s].
        damping: the level's damping schedule.
        gain: a factor >= 0 on the desired velocity (1: as given).
    """

    jacobian: Callable[[FloatArray], ArrayLike] | ArrayLike
    velocity: Callable[[FloatArray], ArrayLike] | ArrayLike
    damping: Schedule = field(default_factory=_default_damping)
    gain: float = 1.0

    def __post_init__(self) -> None:
        _check_common(self)

    def rows(self, q: FloatArray, n: int) -> tuple[FloatArray, FloatArray]:
        """J (m, n) and v (m,) at q, checked (ShapeError / NonFiniteError naming the argument)."""
        J = check_array(_value_at(self.jacobian, q), "jacobian", [(None, n)])
        v = check_array(_value_at(self.velocity, q), "velocity", [(J.shape[0],)])
        if J.shape[0] < 1:
            raise ShapeError(f"jacobian: expected at least one row, got shape {J.shape}")
        return J, v

    def _encode(self, robot: Any, limits: Any = None) -> tuple[int, int, FloatArray, int]:
        from dlsik.clik._levels import CUSTOM

        q = np.clip(np.zeros(robot.dof), robot.lower, robot.upper)
        J, v = self.rows(q, robot.dof)
        return CUSTOM, J.shape[0], np.concatenate((J.ravel(), v)), 0


def sigma_min_gradient(robot: Any, q: ArrayLike) -> FloatArray:
    """d sigma_min / dq (n,) of the tip Jacobian at q, in closed form (docs/servo.md)."""
    from dlsik.clik._gradient import singular_value_gradient

    qc = check_array(q, "q", [(robot.dof,)])
    J = np.ascontiguousarray(robot.jacobian(qc))
    U, _, Vt = np.linalg.svd(J)
    p = min(J.shape)
    g = np.zeros(robot.dof)
    singular_value_gradient(J, np.ascontiguousarray(U[:, p - 1]), np.ascontiguousarray(Vt[p - 1]), 1.0, g)
    return g


def measure_gradient(robot: Any, q: ArrayLike, measure: Literal["sigma_min", "manipulability"] = "sigma_min") -> FloatArray:
    """The gradient (n,) that :class:`SingularityAvoidance` follows at q, computed by the servo
    step's own compiled code: d sigma_min / dq, or d w / dq with w = sqrt(det J J^T)."""
    from dlsik.clik._levels import MANIPULABILITY, SIGMA_MIN, measure_gradient as _grad

    check_choice(measure, "measure", ("sigma_min", "manipulability"))
    qc = check_array(q, "q", [(robot.dof,)])
    g = np.empty(robot.dof)
    _grad(np.ascontiguousarray(robot.jacobian(qc)), SIGMA_MIN if measure == "sigma_min" else MANIPULABILITY, g)
    return g

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
