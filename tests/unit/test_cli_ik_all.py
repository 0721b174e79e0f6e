"""``dlsik ik ... --all``: every solution printed (human and a JSON list), exit codes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from click.testing import CliRunner

import dlsik
from dlsik.cli import main
from dlsik.spatial import quat_from_matrix, rotation_angle

Q = np.array([0.3, 0.5, -1.0, 0.7, 0.9, -0.4])


def _pose_args(robot: dlsik.Robot, q: np.ndarray) -> list[str]:
    T = robot.fk(q)
    return ["--xyz", *(repr(float(v)) for v in T[:3, 3]), "--quat", *(repr(float(v)) for v in quat_from_matrix(T))]


def _invoke(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(main, ["ik", *args])
    return result.exit_code, result.output


def _on_target(robot: dlsik.Robot, q: np.ndarray, T: np.ndarray) -> bool:
    F = robot.fk(q)
    return bool(np.linalg.norm(F[:3, 3] - T[:3, 3]) <= 1e-5 and rotation_angle(F, T) <= 1e-4)


def test_all_prints_every_solution() -> None:
    robot = dlsik.load_robot("puma560")
    T = robot.fk(Q)
    code, out = _invoke("puma560", *_pose_args(robot, Q), "--all")
    assert code == 0, out
    expected = len(dlsik.solve_ik_all(robot, T))
    assert out.startswith(f"puma560: {expected} solutions, nearest to the middle of the joint range first")
    rows = [line for line in out.splitlines() if ": q [rad/m]:" in line]
    assert len(rows) == expected >= 2
    for row in rows:
        q = np.array([float(v) for v in row.split(":")[2].split()])
        assert _on_target(robot, q, T)


def test_all_json_is_a_list_nearest_to_q0_first() -> None:
    robot = dlsik.load_robot("ur5")
    T = robot.fk(Q)
    code, out = _invoke("ur5", *_pose_args(robot, Q), "--all", "--json", "--q0", ",".join(repr(float(v)) for v in Q))
    assert code == 0, out
    data = json.loads(out)
    assert isinstance(data, list) and len(data) == len(dlsik.solve_ik_all(robot, T, q0=Q))
    assert all(d["success"] and d["robot"] == "ur5" and _on_target(robot, np.array(d["q"]), T) for d in data)
    np.testing.assert_allclose(data[0]["q"], Q, atol=1e-6)


def test_all_in_degrees() -> None:
    robot = dlsik.load_robot("irb2000")
    q = np.array([0.2, 0.3, 0.1, 0.4, 0.5, 0.1])
    code, out = _invoke("irb2000", *_pose_args(robot, q), "--all", "--deg", "--q0", " ".join(map(str, np.degrees(q))))
    assert code == 0, out
    first = next(line for line in out.splitlines() if line.startswith("1: q [deg/m]:"))
    np.testing.assert_allclose([float(v) for v in first.split(":")[2].split()], np.degrees(q), atol=1e-5)


def test_all_without_a_solution_exits_1() -> None:
    code, out = _invoke("ur5", "--xyz", "5", "0", "0", "--all")
    assert code == 1 and "ur5: no solution found" in out
    code, out = _invoke("ur5", "--xyz", "5", "0", "0", "--all", "--json")
    assert code == 1 and json.loads(out) == []


def test_all_exit_codes_in_a_subprocess() -> None:
    env = dict(os.environ, PYTHONPATH=str(Path(dlsik.__file__).resolve().parents[1]))
    robot = dlsik.load_robot("irb2000")
    run = [sys.executable, "-m", "dlsik.cli", "ik", "irb2000", "--all", "--json"]
    done = subprocess.run([*run, *_pose_args(robot, np.full(6, 0.3))], capture_output=True, text=True, env=env, check=False)
    assert done.returncode == 0, done.stderr
    assert len(json.loads(done.stdout)) >= 2
    done = subprocess.run([*run, "--xyz", "9", "0", "0"], capture_output=True, text=True, env=env, check=False)
    assert done.returncode == 1 and json.loads(done.stdout) == []
