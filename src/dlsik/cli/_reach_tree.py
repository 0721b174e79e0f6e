"""``dlsik reach`` on a kinematic tree: ``--map-tip TIP`` and ``--hold TIP[:X,Y,Z[,W,X,Y,Z]]``.

With several ``--tip`` the map is of one tip (``--map-tip``, default the first ``--tip``);
the other tips are free, or held (``--hold``, repeatable): ``--hold TIP`` keeps the tip at its
pose in the tree's start configuration (``"home"``, else the middle of the joint ranges),
``--hold TIP:X,Y,Z[,W,X,Y,Z]`` at that position [m] (and quaternion W X Y Z, default the
identity) in the base frame. See :mod:`dlsik.reach.tree`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import click
import numpy as np

from dlsik.cli._robot import did_you_mean
from dlsik.cli._targets import parse_target
from dlsik.model import Robot

__all__ = ["HOLD_SYNTAX", "tree_map_options"]

HOLD_SYNTAX = "TIP[:X,Y,Z[,W,X,Y,Z]]"


def _tip(name: str, robot: Robot, option: str) -> str:
    if name not in robot.tips:
        raise click.BadParameter(f"{name!r} is not a tip of {robot.name}{did_you_mean(name, robot.tips)}; "
                                 f"tips: {', '.join(robot.tips)}", param_hint=option)
    return name


def _pose(values: tuple[float, ...], text: str) -> np.ndarray:
    from dlsik.cli.ik import MAX_COORDINATE, _target, unit_quaternion

    p = np.array(values[:3])
    if float(np.max(np.abs(p))) > MAX_COORDINATE:
        raise click.BadParameter(f"expected coordinates within +-{MAX_COORDINATE:g} m, got {text!r}",
                                 param_hint="--hold")
    quat = unit_quaternion(values[3:] if len(values) == 7 else (1.0, 0.0, 0.0, 0.0), "--hold")  # type: ignore[arg-type]
    return _target(p, quat)


def tree_map_options(robot: Robot, map_tip: str | None, hold: Sequence[str]) -> dict[str, Any]:
    """``compute``'s ``map_tip`` and ``hold`` from the options; usage errors (exit 2) name the option."""
    if not map_tip and not hold:
        return {}
    if len(robot.tips) < 2:
        used = "--map-tip" if map_tip else "--hold"
        raise click.BadParameter(f"{robot.name} has one tip; --map-tip and --hold go with several --tip "
                                 "(a kinematic tree)", param_hint=used)
    tip = _tip(map_tip, robot, "--map-tip") if map_tip else robot.tips[0]
    held: dict[str, Any] = {}
    for text in hold:
        if ":" in text:
            name, values = parse_target(text, "--hold")
        else:
            name, values = text.strip(), ()
        name = _tip(name, robot, "--hold")
        if name == tip:
            raise click.BadParameter(f"{name!r} is the mapped tip (--map-tip {tip}); hold the others: "
                                     f"{', '.join(t for t in robot.tips if t != tip)}", param_hint="--hold")
        if name in held:
            raise click.BadParameter(f"tip {name!r} is given more than once", param_hint="--hold")
        held[name] = _pose(values, text) if values else None
    return {"map_tip": tip, "hold": held or None}
