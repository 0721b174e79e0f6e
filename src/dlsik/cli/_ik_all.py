"""``dlsik ik ... --all``: every distinct solution of the target (:func:`dlsik.solve_ik_all`).

Printed nearest to ``--q0`` (or the middle of the joint range) first, one block per solution;
``--json`` prints a list of the objects ``dlsik ik --json`` prints for one solution. Exit
status 0 when there is at least one solution, 1 when there is none.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from typing import Any

import click
import numpy as np

from dlsik.cli._units import joint_unit, to_display
from dlsik.ik.all import solve_ik_all
from dlsik.model import Robot

__all__ = ["print_all"]


def print_all(robot: Robot, T: np.ndarray, q0: np.ndarray | None, *, seed: int, weights: Any, deg: bool,
              as_json: bool, as_dict: Callable[[Any], dict[str, object]], exit_none: int,
              collision: Any = None) -> None:
    """Solve for every solution (collision-free ones with ``collision``), print them (or their
    JSON list) and exit 1 when there is none."""
    found = solve_ik_all(robot, T, q0=q0, seed=seed, weights=weights, collision=collision)
    if as_json:
        click.echo(json.dumps([as_dict(res) for res in found], indent=2, allow_nan=False))
    elif not found:
        click.echo(f"{robot.name}: no solution found")
    else:
        click.echo(f"{robot.name}: {len(found)} solution{'s' if len(found) > 1 else ''}, nearest to "
                   f"{'--q0' if q0 is not None else 'the middle of the joint range'} first")
        for k, res in enumerate(found, 1):
            q = " ".join(f"{v:.6f}" for v in to_display(res.q, robot, deg))
            click.echo(f"{k}: q [{joint_unit(True, deg)}/m]: {q}")
            click.echo(f"   position error {res.position_error:.3e} m, rotation error {res.rotation_error:.3e} rad")
    if not found:
        sys.exit(exit_none)
