"""``dlsik robots [NAMES] | --urdf PATH --tip LINK [--tip LINK ...] [--deg] [--json]``: robot models,
their limits and how singular their named poses are.

With several ``--tip`` the URDF's kinematic tree is described: its tips, the joints on the
path to each (shared joints listed under every tip they move), and at each configuration
every tip's position and sigma_min (of its own 6 x n Jacobian) beside the stacked one's.

Radians and metres by default (as everywhere in dlsik); ``--deg`` prints revolute limits,
speed limits and configurations in degrees. ``--json`` is always in radians and metres.
"""

from __future__ import annotations

import json
import math
from typing import Any

import click
import numpy as np

from dlsik.cli import main
from dlsik.cli._robot import resolve_robot, tip_option, xacro_options
from dlsik.cli._units import deg_option, joint_unit, scalar
from dlsik.model import Robot

__all__ = ["robots_command", "describe", "describe_robot", "path_joints"]


def _sigma(J: np.ndarray) -> float:
    """Smallest singular value of J (6, n): the 6th for a redundant arm."""
    return float(np.linalg.svd(J, compute_uv=False)[-1])


def _finite_or_none(x: float) -> float | None:
    return x if math.isfinite(x) else None


def describe(name: str) -> dict[str, Any]:
    """:func:`describe_robot` of the built-in robot ``name``."""
    import dlsik

    return describe_robot(dlsik.load_robot(name))


def path_joints(robot: Robot, frame: str) -> list[str]:
    """The names of the joints on the path from the base to ``frame`` of a tree, base first."""
    tree, n = robot.tree, robot.dof  # type: ignore[attr-defined]
    j = int(tree[n + robot.body_index(frame), 3, 1])  # type: ignore[attr-defined]
    path = []
    while j >= 0:
        path.append(robot.joint_names[j])
        j = robot.parents[j]  # type: ignore[attr-defined]
    return path[::-1]


def _tree_configuration(robot: Robot, q: np.ndarray) -> dict[str, Any]:
    """A tree's entry at q: every tip's position and sigma_min, and the stacked Jacobian's sigma_min."""
    T, J = robot.fk_jacobian(q)
    tips = {name: {"position": (T[t, :3, 3] + 0.0).tolist(), "sigma_min": _sigma(J[6 * t:6 * t + 6])}
            for t, name in enumerate(robot.tips)}
    return {"q": q.tolist(), "tips": tips, "sigma_min": _sigma(J)}


def describe_robot(robot: Robot) -> dict[str, Any]:
    """A JSON-able summary of ``robot`` in radians and metres: joints, limits (None where
    unbounded or unknown), named configurations with the tip position and sigma_min (for a
    model without named configurations: its mid-range configuration, ``"mid"``).

    A tree (several tips) adds ``"tips"``: ``[{"name", "joints"}]``, the joints on each
    tip's path; its configurations hold ``"tips"``: name -> ``{"position", "sigma_min"}``
    (each tip's 6 x n Jacobian) and ``"sigma_min"`` of the stacked (6k, n) Jacobian.
    """
    from dlsik.model.tree import TreeRobot

    if isinstance(robot, TreeRobot):
        return _describe_tree(robot)
    joints = []
    for j in robot.joints:
        angular = j.type != "prismatic"
        joints.append({
            "name": j.name, "type": j.type, "lower": _finite_or_none(j.lower), "upper": _finite_or_none(j.upper),
            "velocity_limit": _finite_or_none(j.velocity_limit), "unit": "rad" if angular else "m",
        })
    configurations = {}
    named = dict(robot.configurations) or {"mid": robot.mid_configuration()}
    for key, q in named.items():
        T, J = robot.fk_jacobian(q)
        tip = (T[:3, 3] + 0.0).tolist()  # + 0.0 turns -0.0 into 0.0
        entry: dict[str, Any] = {"q": q.tolist(), "tip_position": tip, "sigma_min": _sigma(J)}
        if robot.wrist_offset is not None:
            entry["sigma_min_wrist"] = _sigma(robot.jacobian(q, point="wrist"))
        configurations[key] = entry
    return {
        "name": robot.name, "dof": robot.dof, "source": robot.source, "joints": joints,
        "wrist_offset": None if robot.wrist_offset is None else robot.wrist_offset.tolist(),
        "configurations": configurations,
    }


def _describe_tree(robot: Robot) -> dict[str, Any]:
    named = dict(robot.configurations) or {"mid": robot.mid_configuration()}
    return {
        "name": robot.name, "dof": robot.dof, "source": robot.source, "joints": _joints(robot),
        "tips": [{"name": t, "joints": path_joints(robot, t)} for t in robot.tips],
        "configurations": {key: _tree_configuration(robot, q) for key, q in named.items()},
    }


def _joints(robot: Robot) -> list[dict[str, Any]]:
    joints = []
    for j in robot.joints:
        angular = j.type != "prismatic"
        joints.append({
            "name": j.name, "type": j.type, "lower": _finite_or_none(j.lower), "upper": _finite_or_none(j.upper),
            "velocity_limit": _finite_or_none(j.velocity_limit), "unit": "rad" if angular else "m",
        })
    return joints


def _tree_text(info: dict[str, Any], deg: bool) -> list[str]:
    """The configurations and tips of a tree's summary, as lines."""
    angle = joint_unit(True, deg)
    lines = [f"  tips: {len(info['tips'])} (the joints on each one's path; shared joints under each tip they move)"]
    for tip in info["tips"]:
        lines.append(f"    {tip['name']}: {len(tip['joints'])} joints: {' '.join(tip['joints'])}")
    angular_joints = [j["unit"] == "rad" for j in info["joints"]]
    lines.append(f"  {'configuration':24s} {'sigma_min':>10s}  (stacked; then per tip: sigma_min, position [m]); q [{angle}]")
    for key, c in info["configurations"].items():
        q = " ".join(f"{math.degrees(v):7.2f}" if (deg and a) else f"{v:7.4f}" for v, a in zip(c["q"], angular_joints))
        lines.append(f"  {key:24s} {c['sigma_min']:10.3g}  q: {q}")
        for name, t in c["tips"].items():
            pos = "(" + ", ".join(f"{v + 0.0:7.4f}" for v in t["position"]) + ")"
            lines.append(f"    {name:22s} {t['sigma_min']:10.3g}  {pos}")
    return lines


def _text(info: dict[str, Any], deg: bool) -> list[str]:
    angle = joint_unit(True, deg)
    lines = [f"{info['name']}: {info['dof']} joints; source: {info['source']}"]
    lines.append(f"  {'joint':22s} {'type':10s} {'lower':>8s} {'upper':>8s} {'speed':>8s}   "
                 f"({angle}, {angle}/s; m, m/s; - none)")
    for j in info["joints"]:
        angular = j["unit"] == "rad"
        lines.append(
            f"  {j['name']:22s} {j['type']:10s} {scalar(j['lower'], angular, deg):>8s} "
            f"{scalar(j['upper'], angular, deg):>8s} {scalar(j['velocity_limit'], angular, deg):>8s}"
        )
    if "tips" in info:
        return lines + _tree_text(info, deg)
    wrist = info["wrist_offset"]
    lines.append("  wrist centre: " + ("none" if wrist is None else "(" + ", ".join(f"{v:g}" for v in wrist) + ") m in the tip frame"))
    lines.append(f"  {'configuration':24s} {'sigma_min':>10s} {'(wrist)':>10s}  {'tip position [m]':26s} q [{angle}]")
    angular_joints = [j["unit"] == "rad" for j in info["joints"]]
    for key, c in info["configurations"].items():
        wrist_sigma = f"{c['sigma_min_wrist']:10.3g}" if "sigma_min_wrist" in c else f"{'-':>10s}"
        tip = "(" + ", ".join(f"{v + 0.0:7.4f}" for v in c["tip_position"]) + ")"
        q = " ".join(f"{math.degrees(v):7.2f}" if (deg and a) else f"{v:7.4f}" for v, a in zip(c["q"], angular_joints))
        lines.append(f"  {key:24s} {c['sigma_min']:10.3g} {wrist_sigma}  {tip:26s} {q}")
    return lines


@main.command("robots")
@click.argument("names", nargs=-1)
@click.option("--urdf", type=click.Path(dir_okay=False), default=None, metavar="PATH",
              help="Describe the chain of a URDF file instead of built-in robots (needs --tip).")
@click.option("--base", default=None, metavar="LINK", help="With --urdf: the base link (default: the URDF's root).")
@tip_option()
@xacro_options
@deg_option("Print revolute limits, speed limits and configurations in degrees (default radians).")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON (radians and metres).")
def robots_command(names: tuple[str, ...], urdf: str | None, base: str | None, tip: tuple[str, ...], deg: bool,
                   as_json: bool) -> None:
    """List robots: joints, limits, speed limits and, at each named configuration, the
    smallest singular value of the Jacobian (tip and wrist centre).

    NAMES restricts the built-in list (default: all of them); --urdf PATH --tip LINK describes
    a URDF chain instead, and several --tip its kinematic tree (the tips and the joints on
    each one's path). Radians unless --deg.
    """
    import dlsik
    from dlsik.errors import UnknownNameError

    if urdf is not None:
        if names:
            raise click.UsageError(f"give either NAMES ({' '.join(names)}) or --urdf PATH, not both")
        infos = [describe_robot(resolve_robot(None, urdf, base, tip))]
    else:
        if base is not None or tip:
            raise click.UsageError("--base and --tip go with --urdf PATH")
        selected = list(names) or dlsik.list_robots()
        try:
            infos = [describe(n) for n in selected]
        except UnknownNameError as exc:
            raise click.BadParameter(str(exc), param_hint="NAMES") from exc
    if as_json:
        click.echo(json.dumps(infos, indent=2, allow_nan=False))
        return
    if urdf is None:
        click.echo(f"built-in robots: {', '.join(dlsik.list_robots())}")
    click.echo("sigma_min: smallest singular value of the 6 x n geometric Jacobian [linear; angular] (m and rad mixed)")
    for info in infos:
        click.echo("")
        for line in _text(info, deg):
            click.echo(line)
