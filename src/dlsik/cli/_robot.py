"""The robot arguments every command shares: ``ROBOT`` (a built-in name) or ``--urdf PATH --base LINK --tip LINK``.

Use :func:`robot_options` on a command whose first argument is the robot, then
:func:`resolve_robot` inside it::

    @main.command("view")
    @robot_options
    def view_command(robot_name, urdf, base, tip, ...):
        robot = resolve_robot(robot_name, urdf, base, tip)
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import click

from dlsik.errors import DlsikError
from dlsik.model import Robot
from dlsik.model.registry import list_robots, load_robot

__all__ = ["robot_options", "resolve_robot"]


def robot_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """Add ``[ROBOT]``, ``--urdf PATH``, ``--base LINK`` and ``--tip LINK`` to a click command."""
    command = click.option("--tip", default=None, metavar="LINK",
                           help="With --urdf: the tip link of the chain.")(command)
    command = click.option("--base", default=None, metavar="LINK",
                           help="With --urdf: the base link of the chain (default: the URDF's root).")(command)
    command = click.option("--urdf", type=click.Path(dir_okay=False), default=None, metavar="PATH",
                           help="A URDF file instead of a built-in ROBOT (needs --tip).")(command)
    return click.argument("robot_name", metavar="[ROBOT]", required=False)(command)


def resolve_robot(robot_name: str | None, urdf: str | None, base: str | None, tip: str | None) -> Robot:
    """The robot a command names: a built-in ``robot_name`` or ``urdf`` with ``tip`` (and ``base``).

    Raises click's usage errors (exit status 2) with one line saying what is wrong.
    """
    if urdf is None:
        if base is not None or tip is not None:
            raise click.UsageError("--base and --tip go with --urdf PATH")
        if robot_name is None:
            raise click.UsageError(f"expected a ROBOT or --urdf PATH --tip LINK; robots: {', '.join(list_robots())}")
        if robot_name not in list_robots():
            raise click.BadParameter(f"unknown robot {robot_name!r}; robots: {', '.join(list_robots())}",
                                     param_hint="ROBOT")
        return load_robot(robot_name)
    if robot_name is not None:
        raise click.UsageError(f"give either ROBOT ({robot_name!r}) or --urdf PATH, not both")
    if tip is None:
        raise click.UsageError("--urdf needs --tip LINK (the tip link of the chain)")
    try:
        return Robot.from_urdf(urdf, tip=tip, base=base)
    except DlsikError as exc:
        raise click.BadParameter(str(exc), param_hint="--urdf") from exc
    except OSError as exc:
        raise click.BadParameter(f"cannot read {urdf!r}: {exc.strerror or exc}", param_hint="--urdf") from exc
