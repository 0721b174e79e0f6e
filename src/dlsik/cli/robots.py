"""``dlsik robots``: the built-in robot models, their limits and how singular their named poses are."""

from __future__ import annotations

import json
import math
from typing import Any

import click
import numpy as np

from dlsik.cli import main

__all__ = ["robots_command", "describe"]


def _sigma(J: np.ndarray) -> float:
    """Smallest singular value of J (6, n): the 6th for a redundant arm."""
    return float(np.linalg.svd(J, compute_uv=False)[-1])


def _finite_or_none(x: float) -> float | None:
    return x if math.isfinite(x) else None


def describe(name: str) -> dict[str, Any]:
    """A JSON-able summary of built-in robot ``name``: joints, limits (None where unbounded or
    unknown), named configurations with the tip position and sigma_min."""
    import dlsik

    robot = dlsik.load_robot(name)
    joints = []
    for j in robot.joints:
        angular = j.type != "prismatic"
        joints.append({
            "name": j.name, "type": j.type, "lower": _finite_or_none(j.lower), "upper": _finite_or_none(j.upper),
            "velocity_limit": _finite_or_none(j.velocity_limit), "unit": "rad" if angular else "m",
        })
    configurations = {}
    for key, q in robot.configurations.items():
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


def _deg(x: float | None, angular: bool) -> str:
    if x is None:
        return "-"
    return f"{math.degrees(x):.1f}" if angular else f"{x:.3f}"


def _text(info: dict[str, Any]) -> list[str]:
    lines = [f"{info['name']}: {info['dof']} joints; source: {info['source']}"]
    lines.append(f"  {'joint':22s} {'type':10s} {'lower':>8s} {'upper':>8s} {'speed':>8s}   (deg, deg/s; m, m/s; - none)")
    for j in info["joints"]:
        angular = j["unit"] == "rad"
        lines.append(
            f"  {j['name']:22s} {j['type']:10s} {_deg(j['lower'], angular):>8s} {_deg(j['upper'], angular):>8s} "
            f"{_deg(j['velocity_limit'], angular):>8s}"
        )
    wrist = info["wrist_offset"]
    lines.append("  wrist centre: " + ("none" if wrist is None else "(" + ", ".join(f"{v:g}" for v in wrist) + ") m in the tip frame"))
    lines.append(f"  {'configuration':24s} {'sigma_min':>10s} {'(wrist)':>10s}  {'tip position [m]':26s} q [deg]")
    for key, c in info["configurations"].items():
        wrist_sigma = f"{c['sigma_min_wrist']:10.3g}" if "sigma_min_wrist" in c else f"{'-':>10s}"
        tip = "(" + ", ".join(f"{v + 0.0:7.4f}" for v in c["tip_position"]) + ")"
        qdeg = " ".join(f"{math.degrees(v):7.2f}" for v in c["q"])
        lines.append(f"  {key:24s} {c['sigma_min']:10.3g} {wrist_sigma}  {tip:26s} {qdeg}")
    return lines


@main.command("robots")
@click.argument("names", nargs=-1)
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
def robots_command(names: tuple[str, ...], as_json: bool) -> None:
    """List the built-in robots: joints, limits, speed limits and, at each named
    configuration, the smallest singular value of the Jacobian (tip and wrist centre).

    NAMES restricts the list (default: all of them).
    """
    import dlsik
    from dlsik.errors import UnknownNameError

    selected = list(names) or dlsik.list_robots()
    try:
        infos = [describe(n) for n in selected]
    except UnknownNameError as exc:
        raise click.BadParameter(str(exc), param_hint="NAMES") from exc
    if as_json:
        click.echo(json.dumps(infos, indent=2, allow_nan=False))
        return
    click.echo(f"built-in robots: {', '.join(dlsik.list_robots())}")
    click.echo("sigma_min: smallest singular value of the 6 x n geometric Jacobian [linear; angular] (m and rad mixed)")
    for info in infos:
        click.echo("")
        for line in _text(info):
            click.echo(line)
