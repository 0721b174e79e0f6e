"""The exception tree of dlsik.

Every exception raised on purpose by the library derives from :class:`DlsikError`.
Errors caused by bad input also derive from :class:`ValueError`, so callers that
already catch ``ValueError`` keep working. Failure to converge is never an exception:
solvers report it in their result (``success=False`` with a ``reason``).
"""

from __future__ import annotations

__all__ = [
    "DlsikError",
    "InputError",
    "ShapeError",
    "NonFiniteError",
    "UnknownNameError",
    "ModelError",
    "ModelInputError",
    "UrdfError",
    "UnsafeXacroError",
    "RangeError",
    "ConcurrentUseError",
    "DlsikWarning",
    "ReducedTaskWarning",
]


class DlsikError(Exception):
    """Base class of every error raised by dlsik."""


class InputError(DlsikError, ValueError):
    """An argument has the wrong type, shape, value or range."""


class ShapeError(InputError):
    """An array argument has the wrong shape."""


class NonFiniteError(InputError):
    """An array argument holds NaN or infinity."""


class UnknownNameError(InputError):
    """A name (robot, link, joint, scenario, method, ...) is not one of the valid choices."""


class ModelError(DlsikError):
    """A robot model cannot be built (bad chain, unsupported joint, ...)."""


class ModelInputError(ModelError, InputError):
    """A robot model's parameters are invalid (a DH table, a joint, limits, names)."""


class UrdfError(ModelError, InputError):
    """A URDF file is missing, malformed, or describes a chain dlsik cannot use."""


class UnsafeXacroError(UrdfError):
    """An untrusted xacro file asks for something untrusted mode refuses.

    A xacro file is a program (xacro evaluates ``${...}`` as Python). Loaded untrusted (the
    default), it may use arithmetic and comparisons on numbers, strings and its properties,
    math functions, ``$(arg)`` and ``$(find)``, and read files only in its own folder and its
    packages; any other Python, ``$(env)``, ``$(optenv)``, ``$(cwd)`` or a file elsewhere
    raises this error before anything runs. ``trusted=True`` (CLI: ``--trust-xacro``) gives
    full xacro.
    """


class RangeError(InputError):
    """Finite input whose result is not representable in float64 (it would overflow or underflow).

    Raised instead of returning NaN, infinity, or a result outside its documented bound.
    """


class ConcurrentUseError(DlsikError, RuntimeError):
    """A stateful object (a damped inverse, an estimator) was used by two threads at once.

    Such objects carry memory from one call to the next (the estimate, the last damping);
    give each thread its own. Immutable objects (``Robot``, schedules) may be shared.
    """


class DlsikWarning(UserWarning):
    """Base class of every warning dlsik issues (the command line prints each as one line)."""


class ReducedTaskWarning(DlsikWarning):
    """The task was reduced to what the arm can do: an arm of fewer than six joints cannot meet
    a full 6-D pose, so by default it is given position-only targets (task weights
    ``(1, 1, 1, 0, 0, 0)``). Pass ``weights=`` (CLI: ``--weights``) to ask for more."""


from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
