"""``dlsik ik ROBOT --xyz X Y Z --quat W X Y Z [--q0 ...] [--json]``: one position-IK solve.

Exit status: 0 when solved; 1 when no solution was found (the failure and its reason are
printed); 2 for bad arguments (click's usage error: unknown robot, wrong counts, non-numbers).
"""

from __future__ import annotations

import json
import math
import sys

import click
import numpy as np

from dlsik.cli import main
from dlsik.errors import DlsikError
from dlsik.ik import IKResult, solve_ik
from dlsik.model import Robot
from dlsik.model.registry import list_robots, load_robot
from dlsik.spatial import matrix_from_quat

__all__ = ["ik_command", "EXIT_NO_SOLUTION"]

EXIT_NO_SOLUTION = 1
POSITION_ONLY = (1.0, 1.0, 1.0, 0.0, 0.0, 0.0)


def _robot(name: str) -> Robot:
    if name not in list_robots():
        raise click.BadParameter(f"unknown robot {name!r}; robots: {', '.join(list_robots())}", param_hint="ROBOT")
    return load_robot(name)


def _q0(text: str | None, robot: Robot) -> np.ndarray | None:
    """Joint values separated by commas or spaces, one per joint."""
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
    return np.array(values)


def _target(xyz: tuple[float, float, float], quat: tuple[float, float, float, float]) -> np.ndarray:
    if not all(math.isfinite(v) for v in (*xyz, *quat)):
        raise click.UsageError("--xyz and --quat: expected finite numbers")
    if math.sqrt(sum(v * v for v in quat)) < 1e-12:
        raise click.BadParameter("expected a non-zero quaternion w x y z", param_hint="--quat")
    T = np.eye(4)
    T[:3, :3] = matrix_from_quat(np.array(quat))
    T[:3, 3] = xyz
    return T


def _as_dict(robot: Robot, res: IKResult, xyz: tuple[float, ...], quat: tuple[float, ...]) -> dict[str, object]:
    return {
        "robot": robot.name, "success": res.success, "reason": res.reason,
        "q": [float(v) for v in res.q], "joint_names": list(robot.joint_names),
        "position_error": res.position_error, "rotation_error": res.rotation_error,
        "iterations": res.iterations, "restarts": res.restarts, "elapsed": res.elapsed,
        "target": {"xyz": list(xyz), "quat": list(quat)},
    }


def _human(robot: Robot, res: IKResult) -> str:
    head = (f"{robot.name}: solved" if res.success else f"{robot.name}: no solution ({res.reason})")
    q = " ".join(f"{v:.6f}" for v in res.q)
    label = "q" if res.success else "best q"
    return "\n".join([
        f"{head} in {res.iterations} iterations, {res.restarts} restarts, {res.elapsed * 1e3:.3f} ms",
        f"{label} [rad/m]: {q}",
        f"position error: {res.position_error:.3e} m",
        f"rotation error: {res.rotation_error:.3e} rad",
    ])


@main.command("ik")
@click.argument("robot_name", metavar="ROBOT")
@click.option("--xyz", nargs=3, type=float, required=True, help="Target position X Y Z [m] in the base frame.")
@click.option("--quat", nargs=4, type=float, default=(1.0, 0.0, 0.0, 0.0), show_default=True,
              help="Target orientation, unit quaternion W X Y Z (normalised).")
@click.option("--q0", "q0_text", default=None, help="Start configuration, one value per joint (commas or spaces); "
              "default: the middle of the joint range.")
@click.option("--position-only", is_flag=True, help="Ignore the orientation (weights 1 1 1 0 0 0).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seed of the restarts.")
@click.option("--timeout", type=click.FloatRange(min=0.0, min_open=True), default=0.05, show_default=True,
              help="Wall-clock budget [s].")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
def ik_command(robot_name: str, xyz: tuple[float, float, float], quat: tuple[float, float, float, float],
               q0_text: str | None, position_only: bool, seed: int, timeout: float, as_json: bool) -> None:
    """Joint positions that put the tip of ROBOT at a pose.

    Exit status: 0 solved; 1 no solution found (the failure, its reason and the best q are
    printed); 2 bad arguments.
    """
    robot = _robot(robot_name)
    q0 = _q0(q0_text, robot)
    T = _target(xyz, quat)
    try:
        res = solve_ik(robot, T, q0, seed=seed, timeout=timeout, weights=POSITION_ONLY if position_only else None)
    except DlsikError as exc:  # validated above; kept so that a library message reaches the user
        raise click.UsageError(str(exc)) from exc
    click.echo(json.dumps(_as_dict(robot, res, xyz, quat), indent=2) if as_json else _human(robot, res))
    if not res.success:
        sys.exit(EXIT_NO_SOLUTION)
