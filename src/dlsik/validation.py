"""Validation at the public boundary (docs/architecture.md rule 5: validate once, coerce to float64).

Each ``check_*`` function raises from the :mod:`dlsik.errors` tree with a message that names
the argument, what was expected and what came. Inner kernels trust their input.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from typing import Any, TypeVar

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import InputError, NonFiniteError, ReducedTaskWarning, ShapeError, UnknownNameError

__all__ = [
    "check_array",
    "check_finite",
    "check_scalar",
    "check_choice",
    "check_pose",
    "check_int",
    "format_shape",
    "FULL_POSE_JOINTS",
    "POSITION_ONLY_WEIGHTS",
    "position_only_by_default",
]

# an arm needs at least this many joints to reach a full 6-D pose (3 for the position, 3 for
# the orientation); with fewer, a pose target is over-determined and the default task is the
# position alone
FULL_POSE_JOINTS = 6
POSITION_ONLY_WEIGHTS = (1.0, 1.0, 1.0, 0.0, 0.0, 0.0)  # task weights [x y z | rx ry rz]

T = TypeVar("T")


def format_shape(shape: Sequence[int | None]) -> str:
    """Format an expected shape, ``None`` standing for any size, as ``(B, 6)``-like text."""
    parts = ["*" if s is None else str(s) for s in shape]
    return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"


def _shape_matches(actual: tuple[int, ...], expected: Sequence[int | None]) -> bool:
    if len(actual) != len(expected):
        return False
    return all(e is None or a == e for a, e in zip(actual, expected, strict=True))


def check_array(
    value: Any,
    name: str,
    shapes: Sequence[Sequence[int | None]] | None = None,
    *,
    finite: bool = True,
) -> FloatArray:
    """Coerce ``value`` to a C-contiguous, writable float64 array and check its shape and values.

    Every layout (read-only, strided, Fortran order, other dtypes, lists) comes out as the one
    the compiled kernels are built for, so each kernel keeps a single compiled signature.

    Args:
        value: anything :func:`numpy.asarray` accepts as a real number array.
        name: the argument's name, used in messages.
        shapes: accepted shapes; ``None`` in a shape accepts any size on that axis.
            ``None`` accepts every shape.
        finite: reject NaN and infinity.

    Raises:
        InputError: ``value`` is not a real number array (strings, objects, complex).
        ShapeError: the shape is not one of ``shapes``.
        NonFiniteError: ``finite`` and the array holds NaN or infinity.
    """
    if isinstance(value, (str, bytes)) or value is None:
        raise InputError(f"{name}: expected an array of real numbers, got {type(value).__name__}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected an array of real numbers, got {type(value).__name__}") from exc
    if arr.dtype.kind not in "biuf":
        raise InputError(
            f"{name}: expected an array of real numbers, got dtype {arr.dtype} ({type(value).__name__})"
        )
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if not arr.flags.writeable:  # the kernels are compiled for writable arrays only
        arr = arr.copy()
    if shapes is not None and not any(_shape_matches(arr.shape, s) for s in shapes):
        expected = " or ".join(format_shape(s) for s in shapes)
        raise ShapeError(f"{name}: expected shape {expected}, got {arr.shape}")
    if finite:
        check_finite(arr, name)
    return arr


def check_finite(arr: FloatArray, name: str) -> None:
    """Raise :class:`NonFiniteError` if ``arr`` holds NaN or infinity, naming the first bad entry."""
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        index = tuple(int(i) for i in bad)
        where = f" at index {index[0] if len(index) == 1 else index}" if arr.ndim else ""
        raise NonFiniteError(f"{name}: expected finite values, got {arr[tuple(bad)]}{where}")


def check_scalar(
    value: Any,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Coerce ``value`` to a finite float and check it against optional bounds.

    ``low_open``/``high_open`` make the bound strict (``> low`` instead of ``>= low``).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name}: expected a real number, got {type(value).__name__} {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise NonFiniteError(f"{name}: expected a finite number, got {x}")
    if low is not None and (x < low or (low_open and x == low)):
        op = ">" if low_open else ">="
        raise InputError(f"{name}: expected a number {op} {low}, got {x}")
    if high is not None and (x > high or (high_open and x == high)):
        op = "<" if high_open else "<="
        raise InputError(f"{name}: expected a number {op} {high}, got {x}")
    return x


def check_int(value: Any, name: str, *, low: int | None = None, high: int | None = None) -> int:
    """Check that ``value`` is an integer (not a bool) within optional inclusive bounds."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name}: expected an integer, got {type(value).__name__} {value!r}")
    x = int(value)
    if low is not None and x < low:
        raise InputError(f"{name}: expected an integer >= {low}, got {x}")
    if high is not None and x > high:
        raise InputError(f"{name}: expected an integer <= {high}, got {x}")
    return x


def check_choice(value: T, name: str, choices: Iterable[T]) -> T:
    """Check that ``value`` is one of ``choices``; the message lists them."""
    options = list(choices)
    if value not in options:
        listed = ", ".join(repr(c) if not isinstance(c, str) else c for c in options)
        raise UnknownNameError(f"unknown {name} {value!r}; expected one of: {listed}")
    return value


def check_pose(value: Any, name: str, *, batch: bool = False, rot_tol: float = 1e-6) -> FloatArray:
    """Check a homogeneous transform (4, 4), or a batch (B, 4, 4) when ``batch``.

    The rotation block must be orthonormal with determinant +1 to within ``rot_tol``
    and the last row must be (0, 0, 0, 1).
    """
    shapes: list[Sequence[int | None]] = [(None, 4, 4)] if batch else [(4, 4)]
    T = check_array(value, name, shapes)
    R = T[..., :3, :3]
    eye = np.eye(3)
    orth_err = np.abs(np.einsum("...ji,...jk->...ik", R, R) - eye).max(axis=(-2, -1))
    det = np.linalg.det(R)
    bottom_err = np.abs(T[..., 3, :] - np.array([0.0, 0.0, 0.0, 1.0])).max(axis=-1)
    bad = (orth_err > rot_tol) | (np.abs(det - 1.0) > rot_tol) | (bottom_err > rot_tol)
    if np.any(bad):
        k = int(np.argmax(np.atleast_1d(bad)))  # the first bad pose: report its own numbers
        where = f" (first bad pose at index {k})" if batch else ""
        raise InputError(
            f"{name}: expected a homogeneous transform with an orthonormal rotation (det +1) "
            f"and last row (0, 0, 0, 1){where}; rotation error "
            f"{float(np.atleast_1d(orth_err)[k]):.3g}, det {float(np.atleast_1d(det)[k]):.6g}, "
            f"last row {np.atleast_2d(T[..., 3, :].reshape(-1, 4))[k].tolist()}"
        )
    return T


def position_only_by_default(dof: int, robot_name: str, what: str, ask: str, *, stacklevel: int = 2) -> bool:
    """True, after one :class:`~dlsik.errors.ReducedTaskWarning`, when an arm of ``dof`` joints
    (fewer than :data:`FULL_POSE_JOINTS`) gets a pose task without the caller saying which
    task coordinates count: the default task is then what the arm can do, the position alone
    (:data:`POSITION_ONLY_WEIGHTS`). ``what`` names the call in the notice, ``ask`` says how to
    ask for more (``"pass weights=(1, 1, 1, w, w, w) to weight the orientation too"``). ``stacklevel``: as
    ``warnings.warn``'s, counted from the function that calls this one (2: its caller)."""
    if dof >= FULL_POSE_JOINTS:
        return False
    warnings.warn(f"{what}: {robot_name} has {dof} joints (fewer than {FULL_POSE_JOINTS}, so it cannot reach "
                  f"every orientation): the target is position-only by default (task weights 1 1 1 0 0 0); "
                  f"{ask}", ReducedTaskWarning, stacklevel=stacklevel + 1)
    return True


from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
