"""Units on the command line: radians and metres everywhere, degrees only where ``--deg`` asks.

Only revolute and continuous joints change with ``--deg``; prismatic joints stay in metres
(and m/s). JSON output is always in radians and metres, whatever ``--deg`` says.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import click
import numpy as np

from dlsik.model import Robot

__all__ = ["deg_option", "angular_mask", "joint_unit", "to_display", "from_display", "scalar"]


def deg_option(help_text: str) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """The ``--deg`` flag of a command (radians without it)."""
    return click.option("--deg", is_flag=True, help=help_text)


def angular_mask(robot: Robot) -> np.ndarray:
    """(n,) True for each revolute or continuous joint, False for prismatic ones."""
    return np.array([j.type != "prismatic" for j in robot.joints], dtype=bool)


def joint_unit(angular: bool, deg: bool, *, rate: bool = False) -> str:
    """``"rad"``, ``"deg"`` or ``"m"`` (with ``/s`` for a rate)."""
    unit = ("deg" if deg else "rad") if angular else "m"
    return unit + "/s" if rate else unit


def to_display(values: np.ndarray, robot: Robot, deg: bool) -> np.ndarray:
    """Joint values (n,) [rad or m] in the units a person asked for."""
    out = np.array(values, dtype=float)
    if deg:
        mask = angular_mask(robot)
        out[mask] = np.degrees(out[mask])
    return out


def from_display(values: np.ndarray, robot: Robot, deg: bool) -> np.ndarray:
    """Joint values (n,) typed by a person (degrees where ``deg``) in rad or m."""
    out = np.array(values, dtype=float)
    if deg:
        mask = angular_mask(robot)
        out[mask] = np.radians(out[mask])
    return out


def scalar(x: float | None, angular: bool, deg: bool) -> str:
    """One limit for a table: ``-`` when absent; 3 decimals in rad or m, 1 in degrees."""
    if x is None or not math.isfinite(x):
        return "-"
    return f"{math.degrees(x):.1f}" if (angular and deg) else f"{x:.3f}"
