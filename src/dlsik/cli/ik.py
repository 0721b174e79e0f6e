"""``dlsik ik ROBOT | --urdf PATH --tip LINK --xyz X Y Z [--quat W X Y Z] [--q0 ...] [--deg] [--json] [--all]``.

One position-IK solve. With several ``--tip`` (a kinematic tree) there is a target per tip:
``--xyz`` (and ``--quat``) repeated in the order of the tips, or ``--target
TIP:X,Y,Z[,W,X,Y,Z]`` naming each targeted tip (the others are free); see
:mod:`dlsik.cli._targets`. Every tip's errors are printed. Exit status: 0 when solved; 1 when no solution was found (the failure,
its reason and the best q are printed); 2 for bad arguments (unknown robot, wrong counts,
non-numbers, a target out of range, a malformed URDF); see ``dlsik --help`` for the rest.
"""

from __future__ import annotations

import json
import math
import sys
from typing import Any

import click
import numpy as np

from dlsik.cli import EXIT_FAILED, main
from dlsik.cli._obstacles import collision_of, obstacle_options
from dlsik.cli._robot import resolve_robot, robot_options
from dlsik.cli._targets import TARGET_SYNTAX, Goal, goals
from dlsik.cli._units import deg_option, from_display, joint_unit, to_display
from dlsik.cli._weights import is_position_only, task_weights, weights_option
from dlsik.ik import IKResult, solve_ik
from dlsik.model import Robot
from dlsik.spatial import matrix_from_quat

__all__ = ["ik_command", "EXIT_NO_SOLUTION", "MAX_COORDINATE", "unit_quaternion"]

EXIT_NO_SOLUTION = EXIT_FAILED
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


def unit_quaternion(quat: tuple[float, float, float, float], hint: str = "--quat") -> np.ndarray:
    """``quat`` (w, x, y, z) scaled to unit norm without overflow or underflow.

    Dividing by the largest magnitude first keeps the squares in range, so (1e155, 1e155, 0, 0)
    is 90 deg about x, not the identity. Raises click's usage error for zero or non-finite input.
    """
    q = np.array(quat, dtype=float)
    if not np.all(np.isfinite(q)):
        raise click.BadParameter(f"expected 4 finite numbers w x y z, got {' '.join(map(repr, quat))}",
                                 param_hint=hint)
    scale = float(np.max(np.abs(q)))
    if scale == 0.0:
        raise click.BadParameter("expected a non-zero quaternion w x y z, got 0 0 0 0", param_hint=hint)
    q = q / scale
    return q / float(np.linalg.norm(q))


def _position(xyz: tuple[float, float, float], hint: str = "--xyz") -> np.ndarray:
    p = np.array(xyz, dtype=float)
    if not np.all(np.isfinite(p)):
        raise click.BadParameter(f"expected finite numbers X Y Z [m], got {' '.join(map(repr, xyz))}",
                                 param_hint=hint)
    if float(np.max(np.abs(p))) > MAX_COORDINATE:
        raise click.BadParameter(f"expected coordinates within +-{MAX_COORDINATE:g} m, got "
                                 f"{' '.join(f'{v:g}' for v in xyz)}", param_hint=hint)
    return p


def _target(p: np.ndarray, quat: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = matrix_from_quat(quat)
    T[:3, 3] = p
    return T


def _as_dict(robot: Robot, res: IKResult, p: np.ndarray, quat: np.ndarray, position_only: bool = False
             ) -> dict[str, object]:
    """The result in radians and metres (whatever --deg says), JSON-able and finite; a
    position-only solve leaves out the rotation error and the target quaternion (not asked for)."""
    out: dict[str, object] = {
        "robot": robot.name, "success": res.success, "reason": res.reason,
        "q": [float(v) for v in res.q], "joint_names": list(robot.joint_names),
        "task": "position" if position_only else "pose",
        "position_error": res.position_error, "rotation_error": res.rotation_error,
        "iterations": res.iterations, "restarts": res.restarts, "elapsed": res.elapsed,
        "target": {"xyz": [float(v) for v in p], "quat": [float(v) for v in quat]},
        "units": {"q": "rad (m for prismatic joints)", "position_error": "m", "rotation_error": "rad",
                  "elapsed": "s", "min_distance": "m"},
        **({} if res.min_distance is None or not math.isfinite(res.min_distance)
           else {"min_distance": float(res.min_distance)}),
    }
    if position_only:
        for part in (out, out["target"], out["units"]):
            part.pop("rotation_error", None)  # type: ignore[attr-defined]
        del out["target"]["quat"]  # type: ignore[attr-defined]
    return out


def _human(robot: Robot, res: IKResult, deg: bool, position_only: bool = False) -> str:
    head = (f"{robot.name}: solved" if res.success else f"{robot.name}: no solution ({res.reason})")
    q = " ".join(f"{v:.6f}" for v in to_display(res.q, robot, deg))
    label = "q" if res.success else "best q"
    return "\n".join([
        f"{head} in {res.iterations} iterations, {res.restarts} restarts, {res.elapsed * 1e3:.3f} ms",
        f"{label} [{joint_unit(True, deg)}/m]: {q}",
        f"position error: {res.position_error:.3e} m",
        "orientation: free (position-only target)" if position_only else
        f"rotation error: {res.rotation_error:.3e} rad",
    ] + ([] if res.min_distance is None else [f"min distance: {res.min_distance * 1e3:.3f} mm"]))


def _tree_dict(robot: Robot, res: Any, checked: list[tuple[str, np.ndarray, np.ndarray]]) -> dict[str, object]:
    """A tree's result (several tips) in radians and metres: the largest errors, then each tip's."""
    out = _as_dict(robot, res, checked[0][1], checked[0][2])
    del out["target"]
    errors = dict(zip(res.tips, zip(res.tip_position_error, res.tip_rotation_error)))
    out["tips"] = {name: {"target": {"xyz": [float(v) for v in p], "quat": [float(v) for v in quat]},
                          "position_error": float(errors[name][0]), "rotation_error": float(errors[name][1])}
                   for name, p, quat in checked}
    out["free_tips"] = [t for t in robot.tips if t not in out["tips"]]
    return out


def _tree_human(robot: Robot, res: Any, deg: bool) -> str:
    lines = _human(robot, res, deg).splitlines()
    lines[2] = f"largest position error: {res.position_error:.3e} m"
    lines[3] = f"largest rotation error: {res.rotation_error:.3e} rad"
    for name, pe, re in zip(res.tips, res.tip_position_error, res.tip_rotation_error):
        lines.append(f"tip {name}: position error {pe:.3e} m, rotation error {re:.3e} rad")
    free = [t for t in robot.tips if t not in res.tips]
    if free:
        lines.append(f"free tips (no target): {', '.join(free)}")
    return "\n".join(lines)


def _checked(goal: list[Goal], option: str) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Each goal's position (finite, in range) and unit quaternion, errors naming ``option``."""
    return [(name, _position(xyz, option), unit_quaternion(quat, "--quat" if option == "--xyz" else option))
            for name, xyz, quat in goal]


@main.command("ik")
@robot_options
@click.option("--xyz", nargs=3, type=float, multiple=True,
              help=f"Target position X Y Z [m] in the base frame, each within +-{MAX_COORDINATE:g} m; with several "
                   "--tip, one --xyz per tip in the order of the tips.")
@click.option("--quat", nargs=4, type=float, multiple=True,
              help="Target orientation, quaternion W X Y Z (normalised; any non-zero scale); default 1 0 0 0. "
                   "With several --xyz: none, or one per --xyz.")
@click.option("--target", "target", multiple=True, metavar=TARGET_SYNTAX,
              help="A tip's target by name instead of --xyz/--quat: position X,Y,Z [m] and optionally the "
                   "quaternion W,X,Y,Z (default identity); repeat per tip; the tips not named are free.")
@click.option("--q0", "q0_text", default=None, help="Start configuration, one value per joint (commas or spaces) "
              "[rad or m; deg with --deg]; default: the middle of the joint range.")
@click.option("--position-only", is_flag=True, help="Ignore the orientation (weights 1 1 1 0 0 0), of every tip; the default "
              "for an arm of fewer than 6 joints.")
@weights_option
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seed of the restarts.")
@click.option("--timeout", type=click.FloatRange(min=0.0, min_open=True), default=0.05, show_default=True,
              help="Wall-clock budget [s].")
@deg_option("--q0 and the printed q in degrees (revolute joints); --json stays in radians.")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON (radians and metres).")
@click.option("--all", "all_solutions", is_flag=True, help="Print every distinct solution, nearest to --q0 first "
              "(--json: a list); the search is not timed (--timeout does not apply).")
@obstacle_options
def ik_command(robot_name: str | None, urdf: str | None, base: str | None, tip: tuple[str, ...],
               xyz: tuple[tuple[float, float, float], ...], quat: tuple[tuple[float, float, float, float], ...],
               target: tuple[str, ...], q0_text: str | None, position_only: bool, weights: tuple[float, ...] | None,
               seed: int, timeout: float, deg: bool, as_json: bool, all_solutions: bool = False,
               obstacles: str | None = None, min_distance: float = 0.01) -> None:
    """Joint positions that put the tip of ROBOT (or of a URDF chain) at a pose.

    With several --tip (a kinematic tree), one target per tip: --xyz (and --quat) repeated
    in the order of the tips, or --target TIP:X,Y,Z[,W,X,Y,Z] per targeted tip (the others
    are free); success needs every targeted tip at its target.

    Exit status: 0 solved; 1 no solution found (the failure, its reason and the best q are
    printed); 2 bad arguments. With --all, every distinct solution (elbow, shoulder, wrist
    branches), nearest to --q0 first; exit 1 when there is none. With --obstacles FILE a
    solution must also be collision-free (every pair at least --min-distance apart,
    self-collision included).
    """
    robot = resolve_robot(robot_name, urdf, base, tip)
    collision = collision_of(obstacles, min_distance)
    goal = goals(robot, xyz, quat, target)
    checked = _checked(goal, "--target" if target else "--xyz")
    q0 = _q0(q0_text, robot, deg)
    we = task_weights(weights, position_only, robot)
    if all_solutions and len(robot.tips) > 1:
        raise click.UsageError("--all takes one chain (one --tip), got the tips " + ", ".join(robot.tips))
    if len(robot.tips) == 1:
        _, p, unit_quat = checked[0]
        if all_solutions:
            from dlsik.cli._ik_all import print_all

            return print_all(robot, _target(p, unit_quat), q0, seed=seed, weights=we, collision=collision,
                             deg=deg, as_json=as_json,
                             as_dict=lambda r: _as_dict(robot, r, p, unit_quat, is_position_only(we)),
                             exit_none=EXIT_NO_SOLUTION)
        res = solve_ik(robot, _target(p, unit_quat), q0, seed=seed, timeout=timeout, weights=we,
                       collision=collision)
        text = (json.dumps(_as_dict(robot, res, p, unit_quat, is_position_only(we)), indent=2, allow_nan=False)
                if as_json else _human(robot, res, deg, is_position_only(we)))
    else:
        res = solve_ik(robot, {name: _target(p, uq) for name, p, uq in checked}, q0, seed=seed, timeout=timeout,
                       weights=we, collision=collision)
        text = (json.dumps(_tree_dict(robot, res, checked), indent=2, allow_nan=False) if as_json
                else _tree_human(robot, res, deg))
    click.echo(text)
    if not res.success:
        sys.exit(EXIT_NO_SOLUTION)
