"""``--weights W1 .. W6`` and ``--position-only``: which task coordinates a target fixes.

The task weights [x y z | rx ry rz] are those of ``solve_ik(weights=)`` (the same name in
Python and on the command line). Without either option the task is the full pose, except on an
arm of fewer than 6 joints, which cannot reach every orientation: its default is the position
alone, with a one-line notice (``warning: ...`` on stderr) naming ``--weights``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import click
import numpy as np

from dlsik.model import Robot
from dlsik.validation import POSITION_ONLY_WEIGHTS, position_only_by_default

__all__ = ["weights_option", "task_weights", "is_position_only"]

_ASK = "give --weights 1 1 1 W W W to weight the orientation too"


def weights_option(f: Callable[..., Any]) -> Callable[..., Any]:
    """The ``--weights`` option (six numbers >= 0, not all 0; None when not given)."""
    return click.option(
        "--weights", nargs=6, type=float, default=None, metavar="X Y Z RX RY RZ",
        help="Task weights >= 0 of the position [m] and rotation [rad] errors (0 drops a coordinate; "
             "1 1 1 0 0 0 is --position-only). Default 1 1 1 0.1 0.1 0.1, or position-only for an arm "
             "of fewer than 6 joints.")(f)


def task_weights(weights: tuple[float, ...] | None, position_only: bool, robot: Robot) -> np.ndarray | None:
    """The weights to solve with: ``--weights``, position-only (``--position-only``, or an arm of
    fewer than 6 joints, with a notice), or None (the solver's default for a pose)."""
    if weights is not None and position_only:
        raise click.UsageError("give --weights or --position-only, not both")
    if weights is not None:
        w = np.array(weights, dtype=float)
        if not all(math.isfinite(v) and v >= 0.0 for v in weights) or not np.any(w > 0.0):
            raise click.BadParameter(f"expected 6 finite task weights >= 0, not all 0, got "
                                     f"{' '.join(f'{v:g}' for v in weights)}", param_hint="--weights")
        return w
    if position_only or position_only_by_default(robot.dof, robot.name, "dlsik ik", _ASK):
        return np.array(POSITION_ONLY_WEIGHTS)
    return None


def is_position_only(weights: np.ndarray | None) -> bool:
    """True when the rotation weights are all 0 (the orientation of the target is free)."""
    return weights is not None and not np.any(weights[3:] > 0.0)
