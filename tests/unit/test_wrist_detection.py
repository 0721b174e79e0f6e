"""Spherical wrists found from the geometry of every model (URDF, xacro, DH, MJCF), by the one
detector of :mod:`dlsik.model.wrist` that the experiments share."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import dlsik
from dlsik.bench.data import erd_robots, rtbdata_xacro
from dlsik.errors import InputError
from dlsik.experiments import geometry as G
from dlsik.model import UrdfWarning, wrist
from dlsik.model.tree import TreeRobot

SRC = Path(__file__).resolve().parents[2] / "src"


def _rtb(*parts: str) -> Path:
    root = rtbdata_xacro()
    assert root is not None, "rtb-data is a test dependency"
    return Path(root).joinpath(*parts)


def _erd(*parts: str) -> Path:
    root = erd_robots()
    assert root is not None, "example-robot-data is a test dependency"
    return Path(root).joinpath(*parts)


KR210 = _rtb("kuka_description", "kuka_kr210", "urdf", "kr210l150.urdf")
PUMA = _rtb("unimation_puma560_description", "urdf", "puma560_robot.urdf")
IRB140_XACRO = _rtb("abb_irb140_description", "urdf", "irb140.xacro")
IRB140_URDF = _rtb("abb_irb140_description", "urdf", "irb140.urdf")  # axis 6 is 20 mm above axis 4
UR5 = _erd("ur_description", "urdf", "ur5_robot.urdf")


def _load(path: Path, tip: str, **kwargs: object) -> dlsik.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UrdfWarning)
        return dlsik.Robot.from_urdf(path, tip=tip, **kwargs)


def _centre(robot: dlsik.Robot, q: np.ndarray) -> np.ndarray:
    T = robot.fk(q)
    return T[:3, :3] @ robot.wrist_offset + T[:3, 3]


def _check_on_the_last_three_axes(robot: dlsik.Robot) -> None:
    """The centre lies on axes n-2 .. n and does not move with the last three joints."""
    q = robot.random_configurations(1, seed=4)[0]
    p = _centre(robot, q)
    z, o = wrist.joint_axes(robot, q)[-3:], wrist.axis_points(robot, q)[-3:]
    for zk, ok in zip(z, o, strict=True):
        assert np.linalg.norm(np.cross(zk, p - ok)) <= 1e-9
    q2 = q.copy()
    q2[-3:] += [0.4, -0.7, 1.1]
    assert np.linalg.norm(_centre(robot, q2) - p) <= 1e-9


@pytest.mark.parametrize(("path", "tip", "kwargs", "expected"), [
    (KR210, "tool0", {}, (-0.23, 0.0, 0.00023924)),
    (PUMA, "link7", {}, (0.0, 0.0, -0.0558)),
    (IRB140_XACRO, "tool0", {"packages": {"abb_irb140": str(IRB140_XACRO.parents[1])}}, (0.0, 0.0, -0.085)),
], ids=["kr210-urdf", "puma560-urdf", "irb140-xacro"])
def test_a_spherical_wrist_is_found_in_a_urdf(path: Path, tip: str, kwargs: dict, expected: tuple) -> None:
    robot = _load(path, tip, **kwargs)
    assert robot.wrist_offset is not None  # before: None, so point="wrist" raised
    assert np.allclose(robot.wrist_offset, expected, atol=1e-8)
    _check_on_the_last_three_axes(robot)
    q = robot.mid_configuration() + 0.1
    _, J = robot.fk_jacobian(q, point="wrist")
    assert np.array_equal(robot.jacobian(q, point="wrist"), J)
    assert np.allclose(J, robot.jacobian(q, point=robot.wrist_offset))


@pytest.mark.parametrize(("path", "tip"), [(UR5, "tool0"), (IRB140_URDF, "tool0")], ids=["ur5", "irb140-offset-20mm"])
def test_axes_that_do_not_meet_make_no_wrist(path: Path, tip: str) -> None:
    robot = _load(path, tip)
    assert robot.wrist_offset is None
    with pytest.raises(InputError, match=r"point: .* has no wrist centre \(wrist_offset is None\)"):
        robot.jacobian(robot.mid_configuration(), point="wrist")


@pytest.mark.parametrize("name", ["irb2000", "puma560", "irb140"])
def test_the_detector_agrees_with_the_built_in_dh_arms(name: str) -> None:
    robot = dlsik.load_robot(name)
    found = wrist.spherical_wrist_offset(robot.joints, robot.base, robot.tool)
    assert found is not None and np.allclose(found, robot.wrist_offset, atol=1e-12)


def test_a_dh_table_gets_its_wrist_from_the_geometry() -> None:
    puma = dlsik.load_robot("puma560")
    rows = [(0.0, np.pi / 2, 0.0, 0.0), (0.4318, 0.0, 0.0, 0.0), (0.0203, -np.pi / 2, 0.15005, 0.0),
            (0.0, np.pi / 2, 0.4318, 0.0), (0.0, -np.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.1, 0.0)]
    robot = dlsik.Robot.from_dh(rows)
    assert np.allclose(robot.wrist_offset, [0.0, 0.0, -0.1], atol=1e-12)  # d6 = 0.1 m past the centre
    assert puma.wrist_offset is not None
    _check_on_the_last_three_axes(robot)
    assert dlsik.Robot.from_dh(rows, wrist_offset=None).wrist_offset is None  # None: no wrist, as asked


def test_arms_without_three_meeting_axes_have_none() -> None:
    assert dlsik.load_robot("panda").wrist_offset is None
    rows = [(0.3, 0.0, 0.0, 0.0), (0.2, 0.0, 0.0, 0.0), (0.1, 0.0, 0.0, 0.0)]  # planar: parallel axes
    assert dlsik.Robot.from_dh(rows).wrist_offset is None
    prismatic = dlsik.Robot.from_dh([(0.0, np.pi / 2, 0.0, 0.0)] * 3, joint_types=["revolute", "prismatic", "revolute"],
                                    lower=[-1, 0, -1], upper=[1, 0.5, 1])
    assert prismatic.wrist_offset is None


def test_with_tool_keeps_the_wrist_centre_in_place() -> None:
    robot = _load(KR210, "tool0")
    tool = np.eye(4)
    tool[:3, :3] = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    tool[:3, 3] = [0.01, 0.02, 0.15]
    longer = robot.with_tool(tool)
    q = robot.random_configurations(1, seed=2)[0]
    assert longer.wrist_offset is not None  # before: dropped
    assert np.allclose(_centre(longer, q), _centre(robot, q), atol=1e-12)


def test_a_tree_has_no_wrist_centre() -> None:
    urdf = Path(__file__).resolve().parents[1] / "data" / "dual_panda.urdf"
    tree = dlsik.Robot.from_urdf(urdf, tip=("left_panda_link8", "right_panda_link8"))
    assert isinstance(tree, TreeRobot) and tree.wrist_offset is None


def test_mjcf_arms_get_the_same_detector(tmp_path: Path) -> None:
    pytest.importorskip("mujoco")
    xml = tmp_path / "arm.xml"
    xml.write_text(("""<mujoco><worldbody><body name="l1"><joint name="j1" axis="0 0 1" range="-3 3"/>
      <body name="l2" pos="0 0 0.4"><joint name="j2" axis="0 1 0" range="-3 3"/>
      <body name="l3" pos="0.3 0 0"><joint name="j3" axis="0 1 0" range="-3 3"/>
      <body name="l4" pos="0.3 0 0"><joint name="j4" axis="1 0 0" range="-3 3"/>
      <body name="l5" pos="0 0 0"><joint name="j5" axis="0 1 0" range="-3 3"/>
      <body name="l6" pos="0 0 0"><joint name="j6" axis="1 0 0" range="-3 3"/>
      <body name="tip" pos="0.1 0 0"><geom size="0.01"/></body>
      </body></body></body></body></body></body></worldbody></mujoco>""").replace("><joint", '><geom size="0.02"/><joint'))
    robot = dlsik.Robot.from_mjcf(xml, tip="tip")
    assert np.allclose(robot.wrist_offset, [-0.1, 0.0, 0.0], atol=1e-12)


def test_the_experiments_use_the_model_detector() -> None:
    assert G.axes is wrist.joint_axes and G.axis_points is wrist.axis_points
    robot = _load(KR210, "tool0")
    q = robot.random_configurations(1, seed=5)[0]
    assert np.allclose(G.wrist_centre(robot, q), _centre(robot, q), atol=1e-12)


def _robots_cli(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    return subprocess.run([sys.executable, "-m", "dlsik.cli", "robots", *args], capture_output=True, text=True,
                          env=env, timeout=900, check=False)


def test_robots_cli_prints_the_wrist_centre_of_a_urdf() -> None:
    kr210 = _robots_cli("--urdf", str(KR210), "--tip", "tool0")
    assert kr210.returncode == 0, kr210.stderr
    assert "  wrist centre: (-0.23, 0, 0.00023924) m in the tip frame" in kr210.stdout.splitlines()
    ur5 = _robots_cli("--urdf", str(UR5), "--tip", "tool0")
    assert ur5.returncode == 0, ur5.stderr
    assert "  wrist centre: none" in ur5.stdout.splitlines()
