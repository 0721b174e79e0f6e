"""xacro files: expansion, $(find) resolution, and the same model as the URDF file and text."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from kinematics_paths import rtb_irb140

import dlsik
from dlsik.errors import UrdfError

pytest.importorskip("xacro", reason="the xacro package is not installed")
from dlsik.model.xacro import expand_xacro

MACRO = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="toy">
  <xacro:arg name="reach" default="0.4"/>
  <xacro:property name="L" value="$(arg reach)"/>
  <xacro:macro name="link_joint" params="i parent">
    <link name="l${i}"/>
    <joint name="j${i}" type="revolute">
      <parent link="${parent}"/><child link="l${i}"/>
      <origin xyz="${L} 0 0.1" rpy="0 ${pi/2} 0"/><axis xyz="0 0 1"/>
      <limit lower="-2" upper="2" velocity="1" effort="1"/>
    </joint>
  </xacro:macro>
  <link name="base"/>
  <xacro:link_joint i="1" parent="base"/>
  <xacro:link_joint i="2" parent="l1"/>
  <xacro:include filename="$(find toy_tools)/tool.xacro"/>
</robot>
"""
TOOL = """<?xml version="1.0"?><robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <link name="tool0"/><joint name="t" type="fixed"><parent link="l2"/><child link="tool0"/>
  <origin xyz="0 0 0.05"/></joint></robot>"""


@pytest.fixture()
def toy(tmp_path: Path) -> Path:
    pkg = tmp_path / "toy_tools"
    pkg.mkdir()
    (pkg / "tool.xacro").write_text(TOOL)
    (tmp_path / "toy_description" / "urdf").mkdir(parents=True)
    path = tmp_path / "toy_description" / "urdf" / "toy.urdf.xacro"
    path.write_text(MACRO)
    return path


def _same_model(a: dlsik.Robot, b: dlsik.Robot) -> None:
    assert a.joint_names == b.joint_names and a.frame_names == b.frame_names and a.name == b.name
    for name in ("lower", "upper", "velocity_limits", "tool", "base"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(a.chain[0], b.chain[0])


def test_file_string_and_xacro_give_the_same_model(toy: Path, tmp_path: Path) -> None:
    packages = {"toy_tools": tmp_path / "toy_tools"}
    text = expand_xacro(toy, packages=packages)
    urdf = tmp_path / "toy.urdf"
    urdf.write_text(text)
    from_xacro = dlsik.Robot.from_xacro(toy, tip="tool0", packages=packages)
    _same_model(from_xacro, dlsik.Robot.from_urdf(urdf, tip="tool0"))
    _same_model(from_xacro, dlsik.Robot.from_urdf_string(text, tip="tool0"))
    assert from_xacro.frame_names == ("base", "l1", "l2", "tool0")
    np.testing.assert_allclose(from_xacro.joints[0].origin[:3, 3], [0.4, 0, 0.1])


def test_from_urdf_expands_a_xacro_path_and_finds_sibling_packages(toy: Path) -> None:
    """$(find toy_tools) resolves to the folder of that name above the file, with no index."""
    robot = dlsik.Robot.from_urdf(toy, tip="tool0")
    assert robot.dof == 2 and robot.source == str(toy)


def test_xacro_arguments(toy: Path) -> None:
    robot = dlsik.Robot.from_xacro(toy, tip="tool0", mappings={"reach": "0.7"})
    np.testing.assert_allclose(robot.joints[1].origin[:3, 3], [0.7, 0, 0.1])


def test_unknown_package_says_how_to_pass_it(tmp_path: Path) -> None:
    path = tmp_path / "x.xacro"
    path.write_text(MACRO)
    with pytest.raises(UrdfError, match=r"xacro: cannot find ROS package 'toy_tools' of \$\(find toy_tools\) in .*x\.xacro; "
                                        r"pass packages=\{'toy_tools': '/path/to/toy_tools'\}"):
        dlsik.Robot.from_urdf(path, tip="tool0")


def test_xacro_errors_are_urdf_errors(tmp_path: Path) -> None:
    path = tmp_path / "bad.xacro"
    path.write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="b"><xacro:nope/></robot>')
    with pytest.raises(UrdfError, match=r"xacro: cannot expand .*bad\.xacro: "):
        dlsik.Robot.from_xacro(path, tip="a")
    with pytest.raises(UrdfError, match=r"path: URDF file not found: .*missing\.xacro"):
        dlsik.Robot.from_xacro(tmp_path / "missing.xacro", tip="a")


@pytest.mark.skipif(rtb_irb140() is None, reason="rtb-data is not installed")
def test_rtb_data_irb140_xacro_loads() -> None:
    """The issue's example: rtb-data's irb140.xacro, whose tool0 comes from an included macro."""
    urdf = rtb_irb140()
    robot = dlsik.Robot.from_urdf(urdf.with_name("irb140.xacro"), tip="tool0",  # type: ignore[union-attr]
                                  packages={"abb_irb140": urdf.parent.parent})  # type: ignore[union-attr]
    assert robot.joint_names == tuple(f"joint_{i}" for i in range(1, 7))
    assert robot.frame_names[-1] == "tool0"
