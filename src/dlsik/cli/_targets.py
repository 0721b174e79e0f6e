"""The targets of ``dlsik ik`` on a robot with several tips (a kinematic tree, docs/trees.md).

Two spellings, not mixed in one command:

- ``--xyz X Y Z`` (and ``--quat W X Y Z``) repeated, one per tip **in the order of the
  tips** (the ``--tip`` order, ``robot.tips``): the i-th ``--xyz`` is tip i's position. Either
  no ``--quat`` (every orientation the identity) or one ``--quat`` per ``--xyz``. Give one
  ``--xyz`` per tip; to leave a tip free, use ``--target``.
- ``--target TIP:X,Y,Z[,W,X,Y,Z]`` repeated, naming the tip: a position [m] in the base frame
  and optionally a quaternion W X Y Z (any non-zero scale; default the identity). The tips
  not named are free (not in the task). Spaces may stand for the commas.

Each mistake is a usage error (exit status 2) naming the option and, for a name, the tips.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import click
import numpy as np

from dlsik.model import Robot

__all__ = ["Goal", "goals", "parse_target", "TARGET_SYNTAX"]

TARGET_SYNTAX = "TIP:X,Y,Z[,W,X,Y,Z]"
IDENTITY = (1.0, 0.0, 0.0, 0.0)
Goal = tuple[str, tuple[float, float, float], tuple[float, float, float, float]]


def parse_target(text: str, option: str = "--target") -> tuple[str, tuple[float, ...]]:
    """``"TIP:X,Y,Z[,W,X,Y,Z]"`` -> (TIP, the 3 or 7 numbers); the numbers are checked later."""
    name, sep, numbers = str(text).rpartition(":")
    if not sep or not name.strip():
        raise click.BadParameter(f"expected {TARGET_SYNTAX} (a tip name, a colon, then 3 or 7 numbers), "
                                 f"got {text!r}", param_hint=option)
    parts = numbers.replace(",", " ").split()
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise click.BadParameter(f"expected {TARGET_SYNTAX}: numbers after the colon, got {text!r}",
                                 param_hint=option) from None
    if len(values) not in (3, 7):
        raise click.BadParameter(f"expected {TARGET_SYNTAX}: 3 numbers (X Y Z [m]) or 7 (and W X Y Z), "
                                 f"got {len(values)} in {text!r}", param_hint=option)
    if not all(math.isfinite(v) for v in values):
        raise click.BadParameter(f"expected finite numbers in {text!r}", param_hint=option)
    return name.strip(), values


def _from_xyz(robot: Robot, xyz: Sequence[tuple[float, ...]], quat: Sequence[tuple[float, ...]]) -> list[Goal]:
    tips = robot.tips
    if len(tips) == 1 and len(xyz) != 1:
        raise click.BadParameter(f"expected one --xyz ({robot.name} has one tip), got {len(xyz)}", param_hint="--xyz")
    if len(xyz) != len(tips):
        raise click.BadParameter(
            f"expected one --xyz per tip, in the order of the tips ({', '.join(tips)}): {len(tips)}, got {len(xyz)}; "
            f"to leave a tip free, name the others with --target {TARGET_SYNTAX}", param_hint="--xyz")
    if quat and len(quat) != len(xyz):
        raise click.BadParameter(f"expected no --quat (identity orientations) or one per --xyz ({len(xyz)}), "
                                 f"got {len(quat)}", param_hint="--quat")
    return [(t, tuple(p), tuple(quat[i]) if quat else IDENTITY)  # type: ignore[misc]
            for i, (t, p) in enumerate(zip(tips, xyz))]


def _from_target(robot: Robot, target: Sequence[str]) -> list[Goal]:
    tips = robot.tips
    found: dict[str, Goal] = {}
    for text in target:
        name, values = parse_target(text)
        if name not in tips:
            from dlsik.cli._robot import did_you_mean

            raise click.BadParameter(f"{name!r} is not a tip of {robot.name}{did_you_mean(name, tips)}; "
                                     f"tips: {', '.join(tips)}", param_hint="--target")
        if name in found:
            raise click.BadParameter(f"tip {name!r} is given more than once; one --target per tip",
                                     param_hint="--target")
        found[name] = (name, values[:3], values[3:] if len(values) == 7 else IDENTITY)  # type: ignore[assignment]
    return [found[t] for t in tips if t in found]


def goals(robot: Robot, xyz: Sequence[tuple[float, ...]], quat: Sequence[tuple[float, ...]],
          target: Sequence[str]) -> list[Goal]:
    """Every targeted tip's (name, position, quaternion), in the order of ``robot.tips``."""
    if target and (xyz or quat):
        raise click.UsageError("give the targets as --xyz/--quat (one per tip, in tip order) or as "
                               f"--target {TARGET_SYNTAX}, not both")
    if not target and not xyz:
        if quat:
            raise click.BadParameter("--quat goes with --xyz", param_hint="--quat")
        raise click.UsageError(f"Missing option '--xyz' (or --target {TARGET_SYNTAX})")
    return _from_target(robot, target) if target else _from_xyz(robot, xyz, quat)


def as_arrays(goal: Goal) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """A goal's position as an array and its quaternion, for the checks of :mod:`dlsik.cli.ik`."""
    return np.array(goal[1], dtype=float), goal[2]
