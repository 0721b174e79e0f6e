"""World-placed primitive shapes: sphere, capsule, box and half-space (all lengths in metres).

Each shape is a frozen dataclass, validated when it is made (a negative radius or size, a
zero normal, NaN or infinity, a coordinate or length beyond ``MAX_ABS`` = 1e6 m raise from
the :class:`dlsik.InputError` tree naming the argument), with read-only float64 arrays. ``shape.placed(T)`` is the same shape moved by a
rigid transform T (4, 4); ``shape.encode()`` gives the compiled kernels' ``(kind, row)`` (see
:mod:`dlsik.geometry._layout`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Union

import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.errors import InputError, RangeError
from dlsik.geometry._layout import BOX, CAPSULE, PLANE, SPHERE, WIDTH
from dlsik.validation import check_array, check_pose, check_scalar

__all__ = ["Sphere", "Capsule", "Box", "Plane", "Shape", "MIN_NORMAL", "MAX_ABS", "check_shape", "shape_from_row"]

MIN_NORMAL = 1e-9  # shortest plane normal accepted before it is made unit
MAX_ABS = 1e6  # [m] largest |coordinate|, radius or side: far beyond any workcell, far below overflow


def _vec(value: Any, name: str) -> FloatArray:
    a = np.array(check_array(value, name, [(3,)]))
    if np.abs(a).max() > MAX_ABS:
        raise RangeError(f"{name}: expected values within +-{MAX_ABS:g} m, got {a.tolist()}")
    a.setflags(write=False)
    return a


def _length(value: Any, name: str) -> float:
    return check_scalar(value, name, low=0.0, high=MAX_ABS)


def _set(obj: Any, **values: Any) -> None:
    for key, value in values.items():
        object.__setattr__(obj, key, value)


@dataclass(frozen=True, eq=False)
class Sphere:
    """A solid ball: ``center`` (3,) [m], ``radius`` >= 0 [m]."""

    center: FloatArray
    radius: float

    def __post_init__(self) -> None:
        _set(self, center=_vec(self.center, "center"), radius=_length(self.radius, "radius"))

    def encode(self) -> tuple[int, FloatArray]:
        row = np.zeros(WIDTH)
        row[0:3] = row[3:6] = self.center
        row[6] = self.radius
        return SPHERE, row

    def placed(self, T: ArrayLike) -> Sphere:
        T = check_pose(T, "pose")
        return Sphere(T[:3, :3] @ self.center + T[:3, 3], self.radius)


@dataclass(frozen=True, eq=False)
class Capsule:
    """The points within ``radius`` >= 0 [m] of the segment from ``a`` (3,) to ``b`` (3,) [m]
    (a sphere when a = b)."""

    a: FloatArray
    b: FloatArray
    radius: float

    def __post_init__(self) -> None:
        _set(self, a=_vec(self.a, "a"), b=_vec(self.b, "b"), radius=_length(self.radius, "radius"))

    def encode(self) -> tuple[int, FloatArray]:
        row = np.zeros(WIDTH)
        row[0:3] = self.a
        row[3:6] = self.b
        row[6] = self.radius
        return CAPSULE, row

    def placed(self, T: ArrayLike) -> Capsule:
        T = check_pose(T, "pose")
        return Capsule(T[:3, :3] @ self.a + T[:3, 3], T[:3, :3] @ self.b + T[:3, 3], self.radius)


@dataclass(frozen=True, eq=False)
class Box:
    """A solid box: ``pose`` (4, 4) places its centre and axes, ``size`` (3,) >= 0 its full
    side lengths [m] along those axes (as URDF's ``<box size>``; a zero side makes it flat)."""

    pose: FloatArray
    size: FloatArray

    def __post_init__(self) -> None:
        pose = np.array(check_pose(self.pose, "pose"))
        _vec(pose[:3, 3], "pose")
        pose.setflags(write=False)
        size = _vec(self.size, "size")
        if (size < 0).any():
            raise InputError(f"size: expected side lengths >= 0, got {size.tolist()}")
        _set(self, pose=pose, size=size)

    def encode(self) -> tuple[int, FloatArray]:
        row = np.zeros(WIDTH)
        row[0:9] = self.pose[:3, :3].reshape(9)
        row[9:12] = self.pose[:3, 3]
        row[12:15] = 0.5 * self.size
        return BOX, row

    def placed(self, T: ArrayLike) -> Box:
        return Box(check_pose(T, "pose") @ self.pose, self.size)


@dataclass(frozen=True, eq=False)
class Plane:
    """The solid half-space behind a plane: the points x with ``normal . (x - point) <= 0``.

    ``point`` (3,) [m] lies on the plane; ``normal`` (3,) points out of the solid and is
    stored as a unit vector (a normal shorter than ``MIN_NORMAL`` is refused).
    """

    point: FloatArray
    normal: FloatArray

    def __post_init__(self) -> None:
        point = _vec(self.point, "point")
        normal = np.array(_vec(self.normal, "normal"))
        length = float(np.linalg.norm(normal))
        if not length >= MIN_NORMAL:
            raise InputError(f"normal: expected a vector of length >= {MIN_NORMAL:g}, got {normal.tolist()}")
        normal /= length
        normal.setflags(write=False)
        _set(self, point=point, normal=normal)

    def encode(self) -> tuple[int, FloatArray]:
        row = np.zeros(WIDTH)
        row[0:3] = self.point
        row[3:6] = self.normal
        return PLANE, row

    def placed(self, T: ArrayLike) -> Plane:
        T = check_pose(T, "pose")
        return Plane(T[:3, :3] @ self.point + T[:3, 3], T[:3, :3] @ self.normal)


Shape = Union[Sphere, Capsule, Box, Plane]
SHAPES = (Sphere, Capsule, Box, Plane)


def check_shape(value: Any, name: str) -> Shape:
    """``value`` if it is a shape of this module; else an InputError naming ``name``."""
    if not isinstance(value, SHAPES):
        raise InputError(f"{name}: expected a dlsik.geometry shape (Sphere, Capsule, Box, Plane), "
                         f"got {type(value).__name__}")
    return value


def shape_from_row(kind: int, row: FloatArray) -> Shape:
    """The shape a kernel row describes (the inverse of ``encode``)."""
    if kind == SPHERE:
        return Sphere(row[0:3].copy(), float(row[6]))
    if kind == CAPSULE:
        return Capsule(row[0:3].copy(), row[3:6].copy(), float(row[6]))
    if kind == BOX:
        T = np.eye(4)
        T[:3, :3] = row[0:9].reshape(3, 3)
        T[:3, 3] = row[9:12]
        return Box(T, 2.0 * row[12:15])
    return Plane(row[0:3].copy(), row[3:6].copy())
