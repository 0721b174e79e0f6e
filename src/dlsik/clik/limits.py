"""Hard joint limits of a servo step: :class:`JointLimits` (docs/servo.md, "Bounds").

Each cycle, position, velocity and (optional) acceleration limits become bounds on the joint
speed of the next sample, T being the sample time::

    dq_max = min(v, (upper - margin - q) / T, dq_prev + a T)
    dq_min = max(-v, (lower + margin - q) / T, dq_prev - a T)

so that q + T dq stays within [lower + margin, upper - margin] and |dq| <= v. When the bounds
conflict (a start outside the position range, or a brake the acceleration limit cannot give),
position and velocity win: the joint is driven back at the velocity limit and the conflict is
reported in the step, never raised.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.errors import InputError, ShapeError
from dlsik.validation import check_array, check_scalar

__all__ = ["JointLimits", "resolve_limits"]


def _vector(value: ArrayLike, name: str, n: int | None) -> FloatArray:
    a = check_array(value, name, [(None,)], finite=False)
    if np.isnan(a).any():
        raise InputError(f"{name}: expected numbers (infinity allowed for an unbounded joint), got NaN in {a.tolist()}")
    if n is not None and a.shape[0] != n:
        raise ShapeError(f"{name}: expected shape ({n},), got {a.shape}")
    return a


@dataclass(frozen=True)
class JointLimits:
    """Position, velocity and acceleration limits of the n joints, enforced in every servo step.

    Args:
        lower, upper: position limits (n,) [rad or m]; +-inf for an unbounded joint; lower <= upper
            (lower == upper: a fixed joint, held at speed 0 by the servo step).
        velocity: speed limits (n,) [rad/s or m/s], > 0 (inf allowed: no speed limit).
        acceleration: optional acceleration limits (n,) [rad/s^2 or m/s^2], > 0; they need
            finite velocity limits. None: no acceleration bound.
        margin: distance [rad or m] kept from each finite position limit, >= 0 and less than
            half of every finite range wider than 0.

    Raises:
        ShapeError: the arrays differ in length.
        InputError: NaN, lower > upper, a velocity or acceleration limit <= 0, an acceleration
            limit without a finite velocity limit, or a margin too large.
    """

    lower: FloatArray
    upper: FloatArray
    velocity: FloatArray
    acceleration: FloatArray | None = None
    margin: float = 0.0

    def __post_init__(self) -> None:
        lower = _vector(self.lower, "lower", None)
        n = lower.shape[0]
        upper = _vector(self.upper, "upper", n)
        vel = _vector(self.velocity, "velocity", n)
        bad = np.flatnonzero(lower > upper)
        if bad.size:
            j = int(bad[0])
            raise InputError(f"lower: expected lower <= upper for every joint, got lower[{j}] = {lower[j]:g} "
                             f"> upper[{j}] = {upper[j]:g}")
        if np.any(vel <= 0.0):
            raise InputError(f"velocity: expected limits > 0 [rad/s], got {vel.tolist()}")
        acc = None
        if self.acceleration is not None:
            acc = _vector(self.acceleration, "acceleration", n)
            if np.any(acc <= 0.0):
                raise InputError(f"acceleration: expected limits > 0 [rad/s^2], got {acc.tolist()}")
            if not np.all(np.isfinite(vel[np.isfinite(acc)])):
                raise InputError("acceleration: an acceleration limit needs a finite velocity limit on the same "
                                 f"joint, got velocity {vel.tolist()}")
        margin = check_scalar(self.margin, "margin", low=0.0)
        span = upper - lower
        finite = np.isfinite(span) & (span > 0.0)  # a zero-width joint is held where it is: no margin needed
        if np.any(2.0 * margin >= span[finite]) and margin > 0.0:
            raise InputError(f"margin: expected less than half of every finite range "
                             f"({0.5 * float(span[finite].min()):g}), got {margin:g}")
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)
        object.__setattr__(self, "velocity", vel)
        object.__setattr__(self, "acceleration", acc)
        object.__setattr__(self, "margin", margin)

    @property
    def dof(self) -> int:
        return int(self.lower.shape[0])

    @classmethod
    def from_robot(cls, robot: Any, *, acceleration: ArrayLike | None = None, margin: float = 0.0) -> JointLimits:
        """The robot's own position and velocity limits (``robot.lower``, ``upper``, ``velocity_limits``)."""
        return cls(robot.lower, robot.upper, robot.velocity_limits, acceleration, margin)

    def packed(self) -> FloatArray:
        """lower, upper, velocity, acceleration (inf when none) as one (4, n) array for the kernel."""
        acc = np.full(self.dof, np.inf) if self.acceleration is None else self.acceleration
        return np.ascontiguousarray(np.stack([self.lower, self.upper, self.velocity, acc]))


_ROBOT = "robot"


def resolve_limits(limits: Any, robot: Any) -> JointLimits | None:
    """``"robot"`` (the default) -> the robot's limits; None -> None; a JointLimits of the right size."""
    if limits is None:
        return None
    if isinstance(limits, str) and limits == _ROBOT:
        return JointLimits.from_robot(robot)
    if not isinstance(limits, JointLimits):
        raise InputError(f"limits: expected 'robot', None or a dlsik.JointLimits, got {type(limits).__name__}")
    if limits.dof != robot.dof:
        raise ShapeError(f"limits: expected limits for {robot.dof} joints, got {limits.dof}")
    return limits
