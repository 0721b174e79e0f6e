"""``--obstacles FILE`` and ``--min-distance M``: obstacles for ``dlsik reach``, ``ik`` and ``view``.

The file holds named shapes in the robot's base frame, JSON or YAML (the schema:
:mod:`dlsik.geometry.files`). A file that cannot be read or does not follow the schema is a
bad argument (exit status 2) whose message names the file, the line and the field.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import click

from dlsik.errors import DlsikError

__all__ = ["collision_of", "load_obstacles", "obstacle_options"]

DEFAULT_MIN_DISTANCE = 0.01


def obstacle_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """Add ``--obstacles FILE`` and ``--min-distance M`` (as ``obstacles``, ``min_distance``)."""
    command = click.option("--min-distance", "min_distance", type=float, default=DEFAULT_MIN_DISTANCE,
                           show_default=True,
                           help="With --obstacles: the least distance [m] a solution keeps between every "
                                "pair (self-collision and each link against each obstacle).")(command)
    return click.option("--obstacles", "obstacles", type=click.Path(dir_okay=False), default=None,
                        metavar="FILE", help="Obstacles in the base frame, a JSON or YAML file of named shapes "
                        "(sphere, capsule, box, plane; see docs/collision.md): solutions must be "
                        "collision-free (self-collision included).")(command)


def load_obstacles(path: str | None) -> Any:
    """The :class:`dlsik.Scene` of ``--obstacles`` (None without one); a bad file is a bad parameter."""
    if path is None:
        return None
    from dlsik.geometry import load_scene

    try:
        return load_scene(path)
    except DlsikError as exc:
        raise click.BadParameter(str(exc), param_hint="--obstacles") from None


def collision_of(path: str | None, min_distance: float) -> Any:
    """The :class:`dlsik.Collision` of ``--obstacles`` and ``--min-distance`` (None without a file)."""
    scene = load_obstacles(path)
    if scene is None:
        return None
    from dlsik.clik.collision import Collision

    try:
        return Collision(scene, min_distance=min_distance, influence=max(0.1, 2.0 * abs(min_distance) + 0.01))
    except DlsikError as exc:
        raise click.BadParameter(str(exc), param_hint="--min-distance") from None
