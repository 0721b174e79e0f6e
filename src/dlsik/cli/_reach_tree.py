"""``dlsik reach`` on a kinematic tree: ``--map-tip TIP`` and ``--hold TIP[:X,Y,Z[,W,X,Y,Z]]``.

With several ``--tip`` the map is of one tip (``--map-tip``, default the first ``--tip``);
the other tips are free, or held (``--hold``, repeatable): ``--hold TIP`` keeps the tip at its
pose in the tree's start configuration (``"home"``, else the middle of the joint ranges),
``--hold TIP:X,Y,Z[,W,X,Y,Z]`` at that position [m] (and quaternion W X Y Z, default the
identity) in the base frame. ``--hold-q Q`` replaces the start configuration (one value per
joint, radians or metres). See :mod:`dlsik.reach.tree`.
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


def _hold_q(text: str, robot: Robot) -> np.ndarray:
    """``--hold-q``: one value per joint [rad or m], commas or spaces, within the joint limits."""
    parts = text.replace(",", " ").split()
    try:
        q = np.array([float(v) for v in parts])
    except ValueError:
        raise click.BadParameter(f"expected {robot.dof} numbers separated by commas or spaces, got {text!r}",
                                 param_hint="--hold-q") from None
    if q.shape != (robot.dof,) or not np.all(np.isfinite(q)):
        raise click.BadParameter(f"expected {robot.dof} finite joint values for {robot.name}, got {len(parts)}: "
                                 f"{text!r}", param_hint="--hold-q")
    if not robot.within_limits(q):
        raise click.BadParameter(f"expected a configuration within the joint limits of {robot.name}, got {text!r}",
                                 param_hint="--hold-q")
    return q


def tree_map_options(robot: Robot, map_tip: str | None, hold: Sequence[str],
                     hold_q: str | None = None) -> dict[str, Any]:
    """``compute``'s ``map_tip``, ``hold`` and ``hold_q`` from the options; usage errors (exit 2) name the option."""
    if not map_tip and not hold and hold_q is None:
        return {}
    if len(robot.tips) < 2:
        used = "--map-tip" if map_tip else "--hold" if hold else "--hold-q"
        raise click.BadParameter(f"{robot.name} has one tip; --map-tip, --hold and --hold-q go with several --tip "
                                 "(a kinematic tree)", param_hint=used)
    if hold_q is not None and not hold:
        raise click.BadParameter("the start configuration of the held tips goes with --hold TIP",
                                 param_hint="--hold-q")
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
    return {"map_tip": tip, "hold": held or None, "hold_q": None if hold_q is None else _hold_q(hold_q, robot)}
