"""The task weights of the main frame task of :class:`dlsik.Clik` and :func:`dlsik.track`.

``weights=`` (6,) [x y z | rx ry rz] go to the default inverse (``DampedInverse(weights=)``, the
same keyword as ``solve_ik``); None keeps the full 6-D task, except on an arm of fewer than 6
joints, which cannot reach every orientation: its default task is the position alone
(weights ``(1, 1, 1, 0, 0, 0)``, with a :class:`dlsik.errors.ReducedTaskWarning`). An inverse
given by the caller is used as it is (its own weights decide).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from dlsik.errors import InputError, ReducedTaskWarning
from dlsik.validation import FULL_POSE_JOINTS, POSITION_ONLY_WEIGHTS, check_array, position_only_by_default

__all__ = ["frame_inverse"]

_ASK = "pass weights=(1, 1, 1, w, w, w) to weight the orientation too"


def _checked(weights: Any) -> np.ndarray:
    w = check_array(weights, "weights", [(6,)])
    if np.any(w < 0.0) or not np.any(w > 0.0):
        raise InputError(f"weights: expected 6 task weights >= 0 [x y z | rx ry rz], not all 0, got {w.tolist()}")
    return w


def frame_inverse(inverse: Any, weights: Any, robot: Any, collision: Any, what: str, *, stacklevel: int = 3) -> Any:
    """The inverse of the frame task: ``inverse`` itself, or the default one with ``weights``
    (or, on an arm of fewer than 6 joints without weights, position-only ones)."""
    from dlsik.clik.step import default_inverse
    from dlsik.inverse import DampedInverse

    if weights is not None:
        w = _checked(weights)
        if inverse is None:
            return default_inverse(weights=w)
        own = inverse.weights if isinstance(inverse, DampedInverse) else None
        if own is not None and own.shape == w.shape and np.array_equal(own, w):
            return inverse
        raise InputError(f"weights: with inverse= given, put the task weights in that inverse "
                         f"(DampedInverse(weights=...)); got weights={w.tolist()} and {inverse!r}")
    if inverse is not None:
        return inverse
    dof = getattr(robot, "dof", FULL_POSE_JOINTS)
    name = f"robot {getattr(robot, 'name', '?')!r}"
    if not (isinstance(dof, int) and dof < FULL_POSE_JOINTS):
        return default_inverse()
    if collision is not None:  # the collision rows of the servo step need an unweighted inverse
        warnings.warn(f"{what}: {name} has {dof} joints (fewer than {FULL_POSE_JOINTS}): with collision= the "
                      "frame task stays 6-D (collision avoidance needs an unweighted inverse), so the tip may "
                      "miss its path where the orientation cannot be followed", ReducedTaskWarning,
                      stacklevel=stacklevel)
        return default_inverse()
    position_only_by_default(dof, name, what, _ASK, stacklevel=stacklevel)
    return default_inverse(weights=np.array(POSITION_ONLY_WEIGHTS))
