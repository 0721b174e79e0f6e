"""``dlsik ik ROBOT | --urdf PATH --tip LINK --xyz X Y Z [--quat W X Y Z] [--q0 ...] [--deg] [--json]``.

One position-IK solve. Exit status: 0 when solved; 1 when no solution was found (the failure,
its reason and the best q are printed); 2 for bad arguments (unknown robot, wrong counts,
non-numbers, a target out of range, a malformed URDF); see ``dlsik --help`` for the rest.
"""

from __future__ import annotations

import json
import math
import sys

import click
import numpy as np

from dlsik.cli import EXIT_FAILED, main
from dlsik.cli._obstacles import collision_of, obstacle_options
from dlsik.cli._robot import resolve_robot, robot_options
from dlsik.cli._units import deg_option, from_display, joint_unit, to_display
from dlsik.ik import IKResult, solve_ik
from dlsik.model import Robot
from dlsik.spatial import matrix_from_quat

__all__ = ["ik_command", "EXIT_NO_SOLUTION", "MAX_COORDINATE", "unit_quaternion"]

EXIT_NO_SOLUTION = EXIT_FAILED
POSITION_ONLY = (1.0, 1.0, 1.0, 0.0, 0.0, 0.0)
# [m] no arm reaches a kilometre: beyond this a target is a typing error, and squares of
# coordinates near 1e154 and above overflow to inf inside any solver
MAX_COORDINATE = 1e3


def _q0(text: str | None, robot: Robot, deg: bool) -> np.ndarray | None:
    """Joint values separated by commas or spaces, one per joint (degrees with ``deg``)."""
    if text is None:
        return None
    parts = text.replace(",", " ").split()
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise click.BadParameter(f"expected {robot.dof} numbers separated by commas or spaces, got {text!r}",
                                 param_hint="--q0") from None
    if len(values) != robot.dof or not all(math.isfinite(v) for v in values):
        raise click.BadParameter(f"expected {robot.dof} finite joint values for {robot.name}, got {len(values)}: "
                                 f"{text!r}", param_hint="--q0")
    return from_display(np.array(values), robot, deg)


def unit_quaternion(quat: tuple[float, float, float, float]) -> np.ndarray:
    """``quat`` (w, x, y, z) scaled to unit norm without overflow or underflow.

    Dividing by the largest magnitude first keeps the squares in range, so (1e155, 1e155, 0, 0)
    is 90 deg about x, not the identity. Raises click's usage error for zero or non-finite input.
    """
    q = np.array(quat, dtype=float)
    if not np.all(np.isfinite(q)):
        raise click.BadParameter(f"expected 4 finite numbers w x y z, got {' '.join(map(repr, quat))}",
                                 param_hint="--quat")
    scale = float(np.max(np.abs(q)))
    if scale == 0.0:
        raise click.BadParameter("expected a non-zero quaternion w x y z, got 0 0 0 0", param_hint="--quat")
    q = q / scale
    return q / float(np.linalg.norm(q))


def _position(xyz: tuple[float, float, float]) -> np.ndarray:
    p = np.array(xyz, dtype=float)
    if not np.all(np.isfinite(p)):
        raise click.BadParameter(f"expected finite numbers X Y Z [m], got {' '.join(map(repr, xyz))}",
                                 param_hint="--xyz")
    if float(np.max(np.abs(p))) > MAX_COORDINATE:
        raise click.BadParameter(f"expected coordinates within +-{MAX_COORDINATE:g} m, got "
                                 f"{' '.join(f'{v:g}' for v in xyz)}", param_hint="--xyz")
    return p


def _target(p: np.ndarray, quat: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = matrix_from_quat(quat)
    T[:3, 3] = p
    return T


def _as_dict(robot: Robot, res: IKResult, p: np.ndarray, quat: np.ndarray) -> dict[str, object]:
    """The result in radians and metres (whatever --deg says), JSON-able and finite."""
    return {
        "robot": robot.name, "success": res.success, "reason": res.reason,
        "q": [float(v) for v in res.q], "joint_names": list(robot.joint_names),
        "position_error": res.position_error, "rotation_error": res.rotation_error,
        "iterations": res.iterations, "restarts": res.restarts, "elapsed": res.elapsed,
        "target": {"xyz": [float(v) for v in p], "quat": [float(v) for v in quat]},
        "units": {"q": "rad (m for prismatic joints)", "position_error": "m", "rotation_error": "rad",
                  "elapsed": "s", "min_distance": "m"},
        **({} if res.min_distance is None or not math.isfinite(res.min_distance)
           else {"min_distance": float(res.min_distance)}),
    }


def _human(robot: Robot, res: IKResult, deg: bool) -> str:
    head = (f"{robot.name}: solved" if res.success else f"{robot.name}: no solution ({res.reason})")
    q = " ".join(f"{v:.6f}" for v in to_display(res.q, robot, deg))
    label = "q" if res.success else "best q"
    return "\n".join([
        f"{head} in {res.iterations} iterations, {res.restarts} restarts, {res.elapsed * 1e3:.3f} ms",
        f"{label} [{joint_unit(True, deg)}/m]: {q}",
        f"position error: {res.position_error:.3e} m",
        f"rotation error: {res.rotation_error:.3e} rad",
    ] + ([] if res.min_distance is None else [f"min distance: {res.min_distance * 1e3:.3f} mm"]))


@main.command("ik")
@robot_options
@click.option("--xyz", nargs=3, type=float, required=True,
              help=f"Target position X Y Z [m] in the base frame, each within +-{MAX_COORDINATE:g} m.")
@click.option("--quat", nargs=4, type=float, default=(1.0, 0.0, 0.0, 0.0), show_default=True,
              help="Target orientation, quaternion W X Y Z (normalised; any non-zero scale).")
@click.option("--q0", "q0_text", default=None, help="Start configuration, one value per joint (commas or spaces) "
              "[rad or m; deg with --deg]; default: the middle of the joint range.")
@click.option("--position-only", is_flag=True, help="Ignore the orientation (weights 1 1 1 0 0 0).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seed of the restarts.")
@click.option("--timeout", type=click.FloatRange(min=0.0, min_open=True), default=0.05, show_default=True,
              help="Wall-clock budget [s].")
@deg_option("--q0 and the printed q in degrees (revolute joints); --json stays in radians.")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON (radians and metres).")
@obstacle_options
def ik_command(robot_name: str | None, urdf: str | None, base: str | None, tip: str | None,
               xyz: tuple[float, float, float], quat: tuple[float, float, float, float], q0_text: str | None,
               position_only: bool, seed: int, timeout: float, deg: bool, as_json: bool,
               obstacles: str | None = None, min_distance: float = 0.01) -> None:
    """Joint positions that put the tip of ROBOT (or of a URDF chain) at a pose.

    Exit status: 0 solved; 1 no solution found (the failure, its reason and the best q are
    printed); 2 bad arguments. With --obstacles FILE a solution must also be collision-free
    (every pair at least --min-distance apart, self-collision included).
    """
    robot = resolve_robot(robot_name, urdf, base, tip)
    collision = collision_of(obstacles, min_distance)
    q0 = _q0(q0_text, robot, deg)
    p, unit_quat = _position(xyz), unit_quaternion(quat)
    res = solve_ik(robot, _target(p, unit_quat), q0, seed=seed, timeout=timeout,
                   weights=POSITION_ONLY if position_only else None, collision=collision)
    if as_json:
        click.echo(json.dumps(_as_dict(robot, res, p, unit_quat), indent=2, allow_nan=False))
    else:
        click.echo(_human(robot, res, deg))
    if not res.success:
        sys.exit(EXIT_NO_SOLUTION)
