"""``dlsik.Scene``: named obstacles in the robot's base frame, kept in arrays the kernels read.

Each obstacle is a shape given in the base frame; ``scene.move(name, pose)`` places it at
``pose`` (4, 4) relative to where it was given (the given coordinates are the obstacle's own
frame, at the identity pose), ``scene.update(name, shape)`` replaces it by another shape (any
kind) given in the base frame. Both write in place into the scene's arrays: nothing is
recompiled or reallocated, so a controller can move obstacles between steps.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from dlsik._typing import ArrayLike, FloatArray, IntArray
from dlsik.errors import InputError, RangeError, UnknownNameError
from dlsik.geometry._layout import KIND_NAMES, WIDTH
from dlsik.geometry._place import place_row
from dlsik.geometry.shapes import MAX_ABS, Shape, check_shape, shape_from_row
from dlsik.validation import check_pose

__all__ = ["Scene"]


class Scene:
    """Named obstacles ``{name: shape}`` in the base frame.

    Attributes (read-only views of the arrays that :meth:`move` and :meth:`update` write):
        names: the obstacle names, in the order given.
        kinds: (M,) int64 shape codes (0 sphere, 1 capsule, 2 box, 3 plane).
        rows: (M, 16) float64 placed shapes in the kernels' layout (``dlsik.geometry._layout``).
    """

    __slots__ = ("_names", "_index", "_kinds", "_given", "_rows", "_poses", "_version")

    def __init__(self, shapes: Mapping[str, Shape] | None = None) -> None:
        shapes = {} if shapes is None else shapes
        if not isinstance(shapes, Mapping):
            raise InputError(f"shapes: expected a mapping name -> shape, got {type(shapes).__name__}")
        for name in shapes:
            if not isinstance(name, str) or not name:
                raise InputError(f"shapes: expected non-empty str names, got {name!r}")
        self._names = tuple(shapes)
        self._index = {name: i for i, name in enumerate(self._names)}
        m = len(self._names)
        self._kinds = np.zeros(m, dtype=np.int64)
        self._given = np.zeros((m, WIDTH))
        self._rows = np.zeros((m, WIDTH))
        self._poses = np.tile(np.eye(4), (m, 1, 1))
        self._version = np.zeros(1, dtype=np.int64)  # one word: the servo step's built-in reads it
        for name, shape in shapes.items():
            self._set(self._index[name], check_shape(shape, f"shapes[{name!r}]"))

    @classmethod
    def from_file(cls, path: Any) -> Scene:
        """The scene of an obstacle file (JSON or YAML): see :func:`dlsik.geometry.load_scene`."""
        from dlsik.geometry.files import load_scene

        return load_scene(path)

    def _set(self, i: int, shape: Shape) -> None:
        kind, row = shape.encode()
        self._kinds[i] = kind
        self._given[i] = row
        self._rows[i] = row
        self._poses[i] = np.eye(4)
        self._version[0] += 1

    def _find(self, name: Any) -> int:
        i = self._index.get(name) if isinstance(name, str) else None
        if i is None:
            listed = ", ".join(self._names) or "(none)"
            raise UnknownNameError(f"name: unknown obstacle {name!r}; obstacles: {listed}")
        return i

    def move(self, name: str, pose: ArrayLike) -> None:
        """Place obstacle ``name`` at ``pose`` (4, 4), relative to the shape as it was given."""
        i = self._find(name)
        T = check_pose(pose, "pose")
        if np.abs(T[:3, 3]).max() > MAX_ABS:
            raise RangeError(f"pose: translation expected within +-{MAX_ABS:g} m, got {T[:3, 3].tolist()}")
        self._poses[i] = T
        place_row(self._kinds[i], self._given[i], T, self._rows[i])
        self._version[0] += 1

    def update(self, name: str, shape: Shape) -> None:
        """Replace obstacle ``name`` by ``shape`` (any kind), given in the base frame."""
        i = self._find(name)
        self._set(i, check_shape(shape, "shape"))

    def shape(self, name: str) -> Shape:
        """Obstacle ``name`` as it is placed now."""
        i = self._find(name)
        return shape_from_row(int(self._kinds[i]), self._rows[i])

    def pose(self, name: str) -> FloatArray:
        """The pose (4, 4) given to the last :meth:`move` of ``name`` (identity since its update)."""
        return self._poses[self._find(name)].copy()

    @property
    def names(self) -> tuple[str, ...]:
        return self._names

    @property
    def kinds(self) -> IntArray:
        view = self._kinds.view()
        view.setflags(write=False)
        return view

    @property
    def rows(self) -> FloatArray:
        view = self._rows.view()
        view.setflags(write=False)
        return view

    @property
    def version(self) -> int:
        """Counts the changes made (each move or update adds one)."""
        return int(self._version[0])

    def version_word(self) -> IntArray:
        """The live (1,) int64 array holding :attr:`version`, for compiled code only."""
        return self._version

    def arrays(self) -> tuple[IntArray, FloatArray]:
        """The kernels' ``(kinds (M,), rows (M, 16))``: the live arrays, for compiled code only."""
        return self._kinds, self._rows

    def __len__(self) -> int:
        return len(self._names)

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __repr__(self) -> str:
        items = ", ".join(f"{n}: {KIND_NAMES[int(k)]}" for n, k in zip(self._names, self._kinds))
        return f"Scene({{{items}}})"
