"""A joint of a serial chain in URDF form: a fixed origin, then motion about or along an axis."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import ModelInputError

__all__ = ["Joint", "JointType", "JOINT_TYPES", "MAX_ABS"]

MAX_ABS = 1e6  # largest |value| of a translation, limit or offset [m or rad]: far below overflow

JointType = Literal["revolute", "continuous", "prismatic"]
JOINT_TYPES: tuple[str, ...] = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class Joint:
    """One actuated joint: ``T_parent_child(q) = origin @ motion(axis, q + offset)``.

    Attributes:
        name: the joint's name.
        type: ``"revolute"``, ``"continuous"`` (revolute without position limits) or
            ``"prismatic"``.
        origin: fixed transform (4, 4) from the previous joint's moving frame (or the base) to
            this joint's frame.
        axis: unit axis (3,) of motion in this joint's frame.
        lower, upper: position limits [rad or m]; ``-inf``/``inf`` for continuous joints.
        velocity_limit: speed limit [rad/s or m/s]; ``inf`` when unknown.
        offset: added to q before the motion (DH's theta offset) [rad or m].
    """

    name: str
    type: JointType
    origin: FloatArray = field(default_factory=lambda: np.eye(4))
    axis: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    lower: float = -math.inf
    upper: float = math.inf
    velocity_limit: float = math.inf
    offset: float = 0.0

    def __post_init__(self) -> None:
        if self.type not in JOINT_TYPES:
            raise ModelInputError(
                f"joint {self.name!r}: unsupported type {self.type!r}; expected one of: "
                + ", ".join(JOINT_TYPES)
            )
        origin = np.array(self.origin, dtype=np.float64)
        axis = np.array(self.axis, dtype=np.float64).reshape(-1)
        if origin.shape != (4, 4):
            raise ModelInputError(f"joint {self.name!r}: origin must be a finite (4, 4) transform, got shape {origin.shape}")
        if not np.isfinite(origin).all():
            raise ModelInputError(f"joint {self.name!r}: origin must be a finite (4, 4) transform, got non-finite "
                                  f"values {origin[:3].tolist()}")
        self._check_ranges(origin)
        norm = float(np.linalg.norm(axis)) if axis.shape == (3,) else 0.0
        if axis.shape != (3,) or not math.isfinite(norm) or norm < 1e-12:
            raise ModelInputError(f"joint {self.name!r}: axis must be a non-zero finite 3-vector, got {axis.tolist()}")
        if self.type == "continuous" and (math.isfinite(self.lower) or math.isfinite(self.upper)):
            lower, upper = -math.inf, math.inf
        else:
            lower, upper = float(self.lower), float(self.upper)
        if math.isnan(lower) or math.isnan(upper) or lower > upper:
            raise ModelInputError(f"joint {self.name!r}: limits must satisfy lower <= upper, got [{lower}, {upper}]")
        if not self.velocity_limit > 0:
            raise ModelInputError(f"joint {self.name!r}: velocity limit must be > 0, got {self.velocity_limit}")
        origin.setflags(write=False)
        axis = axis / norm
        axis.setflags(write=False)
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "axis", axis)
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)
        object.__setattr__(self, "velocity_limit", float(self.velocity_limit))
        object.__setattr__(self, "offset", float(self.offset))

    def _check_ranges(self, origin: FloatArray) -> None:
        """A rigid origin, and translations, finite limits and offset within +-MAX_ABS."""
        from dlsik.validation import check_pose

        try:
            check_pose(origin, "origin")
        except ValueError as exc:
            raise ModelInputError(f"joint {self.name!r}: {exc}") from None
        if np.abs(origin[:3, 3]).max() > MAX_ABS:
            raise ModelInputError(f"joint {self.name!r}: origin translation expected within +-{MAX_ABS:g} m, "
                                  f"got {origin[:3, 3].tolist()}")
        for what, value in (("lower", self.lower), ("upper", self.upper), ("offset", self.offset)):
            v = float(value)
            if math.isfinite(v) and abs(v) > MAX_ABS or (what == "offset" and not math.isfinite(v)):
                raise ModelInputError(f"joint {self.name!r}: {what} expected a finite value within +-{MAX_ABS:g}, got {v}")
