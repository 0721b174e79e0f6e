"""Every CLI command that takes a robot also takes ``--urdf PATH --base LINK --tip LINK``.

The UR5 URDF of example-robot-data (a test dependency) stands for a robot nobody here wrote.
"""

from __future__ import annotations

import json

import numpy as np
from click.testing import CliRunner

import dlsik
from dlsik.bench.data import erd_robots
from dlsik.cli import main
from dlsik.spatial import quat_from_matrix, rotation_angle


def _ur5_urdf() -> str:
    root = erd_robots()
    assert root is not None, "example-robot-data is a test dependency"
    return str(root / "ur_description" / "urdf" / "ur5_robot.urdf")


def _run(*args: str):
    return CliRunner().invoke(main, list(args), prog_name="dlsik")


def test_ik_with_urdf_solves_for_the_urdf_chain() -> None:
    robot = dlsik.Robot.from_urdf(_ur5_urdf(), tip="tool0", base="base_link")
    T = robot.fk(np.array([0.3, -1.0, 1.2, -0.4, 1.1, 0.2]))
    pose = ["--xyz", *(repr(float(v)) for v in T[:3, 3]), "--quat", *(repr(float(v)) for v in quat_from_matrix(T))]
    result = _run("ik", "--urdf", _ur5_urdf(), "--base", "base_link", "--tip", "tool0", *pose, "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["success"] and data["joint_names"] == list(robot.joint_names)
    T_found = robot.fk(np.array(data["q"]))
    assert np.linalg.norm(T_found[:3, 3] - T[:3, 3]) <= 1e-5 and rotation_angle(T_found, T) <= 1e-4


def test_robots_with_urdf_describes_the_chain_in_radians() -> None:
    result = _run("robots", "--urdf", _ur5_urdf(), "--tip", "tool0", "--json")
    assert result.exit_code == 0, result.output
    (info,) = json.loads(result.stdout)
    assert info["dof"] == 6 and info["joints"][0]["name"] == "shoulder_pan_joint"
    assert info["joints"][2]["upper"] == 3.14159265359  # elbow_joint: the URDF's value, in radians
    assert list(info["configurations"]) == ["mid"]
    text = _run("robots", "--urdf", _ur5_urdf(), "--tip", "tool0").stdout
    assert "  elbow_joint            revolute     -3.142    3.142    3.150" in text


def test_urdf_with_an_unknown_tip_is_one_line_naming_the_link() -> None:
    result = _run("ik", "--urdf", _ur5_urdf(), "--tip", "tool9", "--xyz", "0.4", "0", "0.3")
    assert result.exit_code == 2
    assert len(result.stderr.splitlines()) == 1 and "tool9" in result.stderr


def test_bench_with_urdf_runs_the_protocol_on_that_chain() -> None:
    result = _run("bench", "--urdf", _ur5_urdf(), "--tip", "tool0", "--configs", "10", "--batch", "0")
    assert result.exit_code == 0, result.output
    assert "... ur5_robot (6 joints, 10 targets)" in result.stdout
    assert "| ur5_robot | 6 | dlsik | " in result.stdout  # a measured row for the URDF's chain
    assert "| panda |" not in result.stdout  # and not the standard arms


def test_bench_tip_without_urdf_is_a_usage_error() -> None:
    result = _run("bench", "--tip", "tool0")
    assert result.exit_code == 2
    assert result.stderr.strip() == "Error: --base, --tip and --position-only go with --urdf PATH; try 'dlsik bench --help'"


def test_robots_takes_names_or_a_urdf_not_both() -> None:
    result = _run("robots", "ur5", "--urdf", _ur5_urdf(), "--tip", "tool0")
    assert result.exit_code == 2
    assert result.stderr.strip() == "Error: give either NAMES (ur5) or --urdf PATH, not both; try 'dlsik robots --help'"
