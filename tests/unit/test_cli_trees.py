"""The CLI on kinematic trees: ``--tip`` repeated builds a tree; ``dlsik ik`` takes a target per tip
(``--xyz``/``--quat`` in tip order, or ``--target TIP:X,Y,Z[,W,X,Y,Z]``) and prints every tip's
errors; ``dlsik robots`` describes the tree; bad input is exit status 2 naming the option."""

from __future__ import annotations

import json

import click
import numpy as np
import pytest
from click.testing import CliRunner
from tree_cases import DUAL, DUAL_TIPS

import dlsik
from dlsik.cli import main
from dlsik.cli._robot import resolve_robot
from dlsik.cli._targets import parse_target
from dlsik.spatial import quat_from_matrix, rotation_angle

LEFT, RIGHT = DUAL_TIPS
TREE = ["--urdf", str(DUAL), "--tip", LEFT, "--tip", RIGHT]


@pytest.fixture(scope="module")
def tree() -> dlsik.Robot:
    return dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS)


@pytest.fixture(scope="module")
def poses(tree: dlsik.Robot) -> np.ndarray:
    return tree.fk(tree.random_configurations(1, seed=3)[0])


def _run(*args: str) -> click.testing.Result:
    return CliRunner().invoke(main, list(args), prog_name="dlsik")


def _numbers(T: np.ndarray) -> list[str]:
    return [repr(float(v)) for v in (*T[:3, 3], *quat_from_matrix(T))]


def test_repeated_tip_builds_the_tree_in_the_order_given() -> None:
    robot = resolve_robot(None, str(DUAL), None, (RIGHT, LEFT))
    assert robot.tips == (RIGHT, LEFT)
    assert resolve_robot(None, str(DUAL), None, (LEFT,)).tips == (LEFT,)  # one --tip: the chain, as before


def test_ik_with_xyz_and_quat_per_tip_solves_both_hands(tree: dlsik.Robot, poses: np.ndarray) -> None:
    args = [*TREE]
    for T in poses:
        n = _numbers(T)
        args += ["--xyz", *n[:3], "--quat", *n[3:]]
    result = _run("ik", *args, "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert list(data["tips"]) == [LEFT, RIGHT] and data["free_tips"] == []
    T = tree.fk(np.array(data["q"]))
    for t in range(2):
        assert np.linalg.norm(T[t, :3, 3] - poses[t, :3, 3]) <= 1e-5 and rotation_angle(T[t], poses[t]) <= 1e-4
        assert data["tips"][DUAL_TIPS[t]]["position_error"] <= 1e-5


def test_ik_target_by_name_leaves_the_other_tip_free(tree: dlsik.Robot, poses: np.ndarray) -> None:
    result = _run("ik", *TREE, "--target", f"{RIGHT}:" + ",".join(_numbers(poses[1])))
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert any(line.startswith(f"tip {RIGHT}: position error ") for line in lines)
    assert not any(line.startswith(f"tip {LEFT}:") for line in lines)
    assert f"free tips (no target): {LEFT}" in lines


def test_ik_prints_every_tip_s_errors(poses: np.ndarray) -> None:
    args = [*TREE, "--position-only"]
    for T in poses:
        args += ["--xyz", *_numbers(T)[:3]]
    result = _run("ik", *args)
    assert result.exit_code == 0, result.output
    for tip in DUAL_TIPS:
        assert f"tip {tip}: position error " in result.output


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--xyz", "0.5", "0.5", "0.8"],
         ("--xyz: expected one --xyz per tip, in the order of the tips (left_panda_hand_tcp, right_panda_hand_tcp): "
          "2, got 1")),
        (["--xyz", "0.5", "0.5", "0.8", "--xyz", "0.5", "-0.5", "0.8", "--quat", "1", "0", "0", "0"],
         "--quat: expected no --quat (identity orientations) or one per --xyz (2), got 1"),
        (["--target", "elbow:0.5,0.5,0.8"],
         "--target: 'elbow' is not a tip of dual_panda; tips: left_panda_hand_tcp, right_panda_hand_tcp"),
        (["--target", f"{LEFT}:0.5,0.5,0.8", "--target", f"{LEFT}:0.5,0.5,0.7"],
         f"--target: tip '{LEFT}' is given more than once"),
        (["--target", f"{LEFT}:0.5,0.5"], "--target: expected TIP:X,Y,Z[,W,X,Y,Z]: 3 numbers"),
        (["--target", f"{LEFT}:0.5,x,0.8"], "--target: expected TIP:X,Y,Z[,W,X,Y,Z]: numbers after the colon"),
        (["--target", "0.5,0.5,0.8"], "--target: expected TIP:X,Y,Z[,W,X,Y,Z] (a tip name, a colon"),
        (["--target", f"{LEFT}:0.5,inf,0.8"], "--target: expected finite numbers"),
        (["--target", f"{LEFT}:5000,0,0"], "--target: expected coordinates within +-1000 m"),
        (["--target", f"{LEFT}:0.5,0.5,0.8,0,0,0,0"], "--target: expected a non-zero quaternion"),
        (["--target", f"{LEFT}:0.5,0.5,0.8", "--xyz", "1", "2", "3"], "not both"),
        ([], "Missing option '--xyz' (or --target TIP:X,Y,Z[,W,X,Y,Z])"),
    ],
)
def test_bad_tree_targets_exit_2_naming_the_option(extra: list[str], message: str) -> None:
    result = _run("ik", *TREE, *extra)
    assert result.exit_code == 2, result.output
    assert message in result.output


def test_a_tip_given_twice_exits_2_naming_tip() -> None:
    result = _run("ik", "--urdf", str(DUAL), "--tip", LEFT, "--tip", LEFT, "--xyz", "0.5", "0.5", "0.8")
    assert result.exit_code == 2
    assert f"--tip: each tip must be given once, got '{LEFT}' more than once" in result.output


def test_a_chain_takes_one_xyz() -> None:
    result = _run("ik", "ur5", "--xyz", "0.4", "0", "0.3", "--xyz", "0.3", "0", "0.3")
    assert result.exit_code == 2 and "--xyz: expected one --xyz (ur5 has one tip), got 2" in result.output


def test_robots_describes_the_tree(tree: dlsik.Robot) -> None:
    result = _run("robots", *TREE, "--json")
    assert result.exit_code == 0, result.output
    info = json.loads(result.output)[0]
    assert [t["name"] for t in info["tips"]] == list(DUAL_TIPS)
    left = info["tips"][0]["joints"]
    assert left[:2] == ["torso_yaw", "torso_pitch"] and len(left) == 9 and all("right" not in j for j in left[2:])
    mid = info["configurations"]["mid"]
    T, J = tree.fk_jacobian(tree.mid_configuration())
    np.testing.assert_allclose(mid["tips"][RIGHT]["position"], T[1, :3, 3], atol=1e-12)
    assert mid["sigma_min"] == pytest.approx(np.linalg.svd(J, compute_uv=False)[-1])
    text = _run("robots", *TREE).output
    assert f"{LEFT}: 9 joints: torso_yaw torso_pitch left_panda_joint1" in text


@pytest.mark.parametrize("command", [["bench", "--quick"], ["reproduce", "--out"]])
def test_commands_of_one_chain_refuse_several_tips(command: list[str], tmp_path) -> None:
    out = [str(tmp_path / "out")] if command[-1] == "--out" else []
    result = _run(*command, *out, *TREE)
    assert result.exit_code == 2, result.output
    assert "--tip: " in result.output and "takes one chain, one --tip; got 2" in result.output


def test_parse_target_reads_names_with_colons() -> None:
    assert parse_target("ns:hand:1,2,3") == ("ns:hand", (1.0, 2.0, 3.0))
    assert parse_target("hand: 1 2 3 1 0 0 0") == ("hand", (1.0, 2.0, 3.0, 1.0, 0.0, 0.0, 0.0))
