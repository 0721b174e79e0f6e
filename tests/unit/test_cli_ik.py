"""``dlsik ik``: output (human and JSON), exit codes, and usage errors for bad arguments."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

import dlsik
from dlsik.cli import main
from dlsik.cli.ik import EXIT_NO_SOLUTION
from dlsik.spatial import quat_from_matrix, rotation_angle


def _pose_args(robot: dlsik.Robot, q: np.ndarray) -> list[str]:
    T = robot.fk(q)
    return ["--xyz", *(repr(float(v)) for v in T[:3, 3]), "--quat", *(repr(float(v)) for v in quat_from_matrix(T))]


def _invoke(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(main, ["ik", *args])
    return result.exit_code, result.output


def test_solves_and_prints_the_answer() -> None:
    robot = dlsik.load_robot("ur5")
    code, out = _invoke("ur5", *_pose_args(robot, np.full(6, 0.4)))
    assert code == 0, out
    assert out.startswith("ur5: solved in ")
    assert "position error: " in out and "rotation error: " in out
    line = next(s for s in out.splitlines() if s.startswith("q [rad/m]:"))
    q = np.array([float(v) for v in line.split(":")[1].split()])
    assert q.shape == (6,)


def test_json_output_is_checked_by_fk() -> None:
    robot = dlsik.load_robot("panda")
    args = _pose_args(robot, robot.random_configurations(1, seed=1)[0])
    code, out = _invoke("panda", *args, "--json", "--seed", "3")
    assert code == 0, out
    data = json.loads(out)
    assert data["success"] is True and data["reason"] == "converged" and data["robot"] == "panda"
    assert data["joint_names"] == list(robot.joint_names)
    T = robot.fk(np.array(data["q"]))
    target = np.eye(4)
    target[:3, :3] = dlsik.spatial.matrix_from_quat(data["target"]["quat"])
    target[:3, 3] = data["target"]["xyz"]
    assert np.linalg.norm(T[:3, 3] - target[:3, 3]) <= 1e-5
    assert rotation_angle(T, target) <= 1e-4
    assert json.loads(_invoke("panda", *args, "--json", "--seed", "3")[1])["q"] == data["q"]  # seeded


def test_start_configuration_and_position_only() -> None:
    robot = dlsik.load_robot("irb2000")
    q = np.array([0.2, 0.3, 0.1, 0.4, 0.5, 0.1])
    args = _pose_args(robot, q)
    code, out = _invoke("irb2000", *args, "--q0", ",".join(str(v) for v in q), "--json")
    assert code == 0 and json.loads(out)["iterations"] == 1
    code, out = _invoke("irb2000", args[0], args[1], args[2], args[3], "--position-only", "--json")
    data = json.loads(out)
    assert code == 0 and data["task"] == "position"
    assert "rotation_error" not in data and "quat" not in data["target"]  # not asked for: left out


def test_unreachable_target_prints_the_failure_and_exits_1() -> None:
    code, out = _invoke("ur5", "--xyz", "5", "0", "0")
    assert code == EXIT_NO_SOLUTION == 1
    assert "ur5: no solution (unreachable)" in out and "best q" in out
    code, out = _invoke("ur5", "--xyz", "5", "0", "0", "--json")
    assert code == 1 and json.loads(out)["reason"] == "unreachable"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["ur6", "--xyz", "0.4", "0", "0.3"], "unknown robot 'ur6'; robots: irb2000, puma560, irb140, ur5, panda"),
        (["ur5"], "Missing option '--xyz'"),
        (["ur5", "--xyz", "0.4", "0"], "Option '--xyz' requires 3 arguments"),
        (["ur5", "--xyz", "0.4", "a", "0.3"], "'a' is not a valid float"),
        (["ur5", "--xyz", "0.4", "0", "0.3", "--quat", "1", "0", "0"], "Option '--quat' requires 4 arguments"),
        (["ur5", "--xyz", "0.4", "0", "0.3", "--quat", "0", "0", "0", "0"], "expected a non-zero quaternion"),
        (["ur5", "--xyz", "0.4", "nan", "0.3"], "expected finite numbers"),
        (["ur5", "--xyz", "0.4", "0", "0.3", "--q0", "1 2"], "expected 6 finite joint values for ur5, got 2"),
        (["ur5", "--xyz", "0.4", "0", "0.3", "--q0", "1,x,2"], "expected 6 numbers separated by commas or spaces"),
        (["ur5", "--xyz", "0.4", "0", "0.3", "--timeout", "0"], "Invalid value for '--timeout'"),
        (["ur5", "--xyz", "0.4", "0", "0.3", "--seed", "-1"], "Invalid value for '--seed'"),
    ],
)
def test_bad_arguments_are_usage_errors(args: list[str], message: str) -> None:
    code, out = _invoke(*args)
    assert code == 2
    assert message in out


def test_huge_coordinates_are_rejected_not_printed_as_infinity() -> None:
    code, out = _invoke("ur5", "--xyz", "1e308", "1e308", "0", "--json")
    assert code == 2
    assert "Invalid value for --xyz: expected coordinates within +-1000 m, got 1e+308 1e+308 0" in out
    assert "Infinity" not in out


@pytest.mark.parametrize("scale", ["1e155", "1e-200"])
def test_extreme_quaternion_is_normalised_without_overflow_or_underflow(scale: str) -> None:
    code, out = _invoke("irb2000", "--xyz", "1.0", "0", "1.615", "--quat", scale, scale, "0", "0", "--json")
    assert code == 0, out
    quat = json.loads(out)["target"]["quat"]
    np.testing.assert_allclose(quat, [2**-0.5, 2**-0.5, 0.0, 0.0], rtol=0, atol=1e-15)  # 90 deg about x


def _reject_constant(name: str) -> None:
    raise AssertionError(f"not JSON: {name}")


def test_json_of_a_failure_is_strict() -> None:
    code, out = _invoke("ur5", "--xyz", "5", "0", "0", "--json")
    assert code == 1
    data = json.loads(out, parse_constant=_reject_constant)  # no NaN, Infinity or -Infinity
    assert data["success"] is False and np.isfinite(data["position_error"])


def test_deg_reads_q0_and_prints_q_in_degrees() -> None:
    robot = dlsik.load_robot("irb2000")
    q = np.array([0.2, 0.3, 0.1, 0.4, 0.5, 0.1])
    args = _pose_args(robot, q)
    code, out = _invoke("irb2000", *args, "--q0", " ".join(str(v) for v in np.degrees(q)), "--deg")
    assert code == 0, out
    line = next(s for s in out.splitlines() if s.startswith("q [deg/m]:"))
    np.testing.assert_allclose([float(v) for v in line.split(":")[1].split()], np.degrees(q), atol=1e-5)
    code, out = _invoke("irb2000", *args, "--q0", " ".join(str(v) for v in np.degrees(q)), "--deg", "--json")
    assert code == 0 and json.loads(out)["iterations"] == 1  # the start was read in degrees: already there
    np.testing.assert_allclose(json.loads(out)["q"], q, atol=1e-7)  # JSON stays in radians
