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
