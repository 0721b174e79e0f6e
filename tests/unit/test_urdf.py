"""URDF chain extraction: conventions, real-file quirks, and every error message."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import dlsik
from dlsik.errors import UrdfError
from dlsik.model.urdf import chain_from_urdf, chain_from_urdf_string, transform_from_xyz_rpy
from dlsik.spatial import rot_x, rot_y, rot_z
from kinematics_paths import erd_robots, rtb_irb140

LINKS = "".join(f'<link name="{n}"/>' for n in ("base_link", "l1", "l2", "l3", "tool0", "finger", "side"))


def _urdf(joints: str, links: str = LINKS) -> str:
    return f'<?xml version="1.0"?><robot name="toy">{links}{joints}</robot>'


def _joint(name: str, kind: str, parent: str, child: str, extra: str = "") -> str:
    return f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>'


TOY = _urdf(
    _joint("fix0", "fixed", "base_link", "l1", '<origin xyz="0 0 0.1" rpy="0 0 0.5"/>')
    + _joint("j1", "revolute", "l1", "l2",
             '<origin xyz="0.2 0 0.3" rpy="0.1 0.2 0.3"/><axis xyz="0 1 0"/>'
             '<limit lower="-1" upper="2" velocity="3" effort="1"/>'
             '<safety_controller k_velocity="1" soft_lower_limit="-0.9" soft_upper_limit="1.9"/>')
    + _joint("j2", "continuous", "l2", "l3", '<origin xyz="0 0.1 0"/><limit velocity="4" effort="1"/>')
    + _joint("fix1", "fixed", "l3", "tool0", '<origin xyz="0 0 0.05" rpy="0 1.5707963267948966 0"/>')
    + _joint("grip", "prismatic", "l3", "finger", '<axis xyz="0 0 1"/><limit lower="0" upper="0.04" velocity="0.1" effort="1"/>')
    + _joint("grip2", "prismatic", "l3", "side",
             '<axis xyz="0 0 1"/><limit lower="0" upper="0.04" velocity="0.1" effort="1"/><mimic joint="grip"/>')
    + '<gazebo reference="l1"><material>Gazebo/Orange</material></gazebo>'
    + '<transmission name="t1"><type>transmission_interface/SimpleTransmission</type>'
    '<joint name="j1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>'
    '<actuator name="m1"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>'
)


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "robot.urdf"
    p.write_text(text)
    return p


def test_rpy_is_fixed_axis_roll_pitch_yaw() -> None:
    T = transform_from_xyz_rpy((1, 2, 3), (0.1, 0.2, 0.3))
    np.testing.assert_allclose(T[:3, :3], rot_z(0.3) @ rot_y(0.2) @ rot_x(0.1), atol=1e-15)
    np.testing.assert_array_equal(T[:3, 3], [1, 2, 3])


def test_toy_chain_folds_fixed_joints_and_ignores_branches(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    chain = chain_from_urdf(_write(tmp_path, TOY), tip="tool0")
    assert capfd.readouterr().err == ""  # the parser's warnings about gazebo tags are silenced
    assert chain.name == "toy"
    assert [j.name for j in chain.joints] == ["j1", "j2"]
    assert chain.links == ("base_link", "l1", "l2", "l3", "tool0")
    j1, j2 = chain.joints
    expected = transform_from_xyz_rpy((0, 0, 0.1), (0, 0, 0.5)) @ transform_from_xyz_rpy((0.2, 0, 0.3), (0.1, 0.2, 0.3))
    np.testing.assert_allclose(j1.origin, expected, atol=1e-15)
    np.testing.assert_array_equal(j1.axis, [0, 1, 0])
    assert (j1.lower, j1.upper, j1.velocity_limit) == (-1.0, 2.0, 3.0)
    np.testing.assert_array_equal(j2.axis, [1, 0, 0])  # URDF's default axis
    assert (j2.type, j2.lower, j2.upper, j2.velocity_limit) == ("continuous", -math.inf, math.inf, 4.0)
    np.testing.assert_allclose(chain.tool, transform_from_xyz_rpy((0, 0, 0.05), (0, math.pi / 2, 0)), atol=1e-15)
    np.testing.assert_array_equal(chain.base, np.eye(4))


def test_robot_from_urdf_matches_hand_composition(tmp_path: Path) -> None:
    robot = dlsik.Robot.from_urdf(_write(tmp_path, TOY), tip="tool0")
    assert robot.joint_names == ("j1", "j2") and robot.name == "toy"
    np.testing.assert_array_equal(robot.continuous, [False, True])
    q = np.array([0.4, -1.1])
    T = (transform_from_xyz_rpy((0, 0, 0.1), (0, 0, 0.5)) @ transform_from_xyz_rpy((0.2, 0, 0.3), (0.1, 0.2, 0.3))
         @ _rot4(rot_y(0.4)) @ transform_from_xyz_rpy((0, 0.1, 0), None) @ _rot4(rot_x(-1.1))
         @ transform_from_xyz_rpy((0, 0, 0.05), (0, math.pi / 2, 0)))
    np.testing.assert_allclose(robot.fk(q), T, atol=1e-14)


def _rot4(R: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    return T


def test_base_link_inside_the_tree(tmp_path: Path) -> None:
    chain = chain_from_urdf(_write(tmp_path, TOY), tip="tool0", base="l2")
    assert [j.name for j in chain.joints] == ["j2"]
    np.testing.assert_allclose(chain.joints[0].origin, transform_from_xyz_rpy((0, 0.1, 0), None))


def test_chain_from_string() -> None:
    assert [j.name for j in chain_from_urdf_string(TOY, tip="finger").joints] == ["j1", "j2", "grip"]


# ---------------------------------------------------------------- errors


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(UrdfError, match=r"path: URDF file not found: .*nope\.urdf"):
        chain_from_urdf(tmp_path / "nope.urdf", tip="tool0")


def test_path_of_wrong_type() -> None:
    with pytest.raises(UrdfError, match=r"path: expected a file path \(str or Path\), got int"):
        chain_from_urdf(3, tip="tool0")  # type: ignore[arg-type]


def test_malformed_xml(tmp_path: Path) -> None:
    with pytest.raises(UrdfError, match=r"urdf: malformed XML in .*robot\.urdf"):
        chain_from_urdf(_write(tmp_path, "<robot name='x'><link name='a'></robot>"), tip="a")


def test_unknown_joint_type(tmp_path: Path) -> None:
    with pytest.raises(UrdfError, match=r"urdf: joint 'j' \(line 1\) in .*robot\.urdf: unknown type 'banana'; expected one of: revolute"):
        chain_from_urdf(_write(tmp_path, _urdf(_joint("j", "banana", "base_link", "l1"))), tip="l1")


def test_unknown_tip_lists_the_links(tmp_path: Path) -> None:
    with pytest.raises(UrdfError, match=r"tip: unknown link 'tool1' in .*; links: base_link, l1, l2, l3, tool0, finger, side"):
        chain_from_urdf(_write(tmp_path, TOY), tip="tool1")


def test_unknown_base_lists_the_links(tmp_path: Path) -> None:
    with pytest.raises(UrdfError, match=r"base: unknown link 'world' in .*; links: base_link, l1"):
        chain_from_urdf(_write(tmp_path, TOY), tip="tool0", base="world")


def test_tip_not_below_base(tmp_path: Path) -> None:
    with pytest.raises(UrdfError, match=r"tip: link 'finger' is not below base 'tool0'"):
        chain_from_urdf(_write(tmp_path, TOY), tip="finger", base="tool0")


def test_no_actuated_joint(tmp_path: Path) -> None:
    with pytest.raises(UrdfError, match=r"urdf: no actuated joint between base 'l3' and tip 'tool0'"):
        chain_from_urdf(_write(tmp_path, TOY), tip="tool0", base="l3")


@pytest.mark.parametrize("kind", ["floating", "planar"])
def test_floating_or_planar_joint_in_chain(tmp_path: Path, kind: str) -> None:
    text = _urdf(_joint("free", kind, "base_link", "l1") + _joint("j", "revolute", "l1", "l2", '<limit velocity="1" effort="1"/>'))
    with pytest.raises(UrdfError, match=rf"urdf: joint 'free' between 'base_link' and 'l2' in .* is {kind}"):
        chain_from_urdf(_write(tmp_path, text), tip="l2", base="base_link")


def test_mimic_joint_in_chain(tmp_path: Path) -> None:
    with pytest.raises(UrdfError, match=r"joint 'grip2' .* mimics 'grip'; mimic joints inside the chain are not supported"):
        chain_from_urdf(_write(tmp_path, TOY), tip="side")


def test_two_roots(tmp_path: Path) -> None:
    text = _urdf(_joint("j", "revolute", "base_link", "l1", '<limit velocity="1" effort="1"/>'))
    with pytest.raises(UrdfError, match=r"urdf: expected exactly one root link in .*, got \['base_link', 'l2'"):
        chain_from_urdf(_write(tmp_path, text), tip="l1")


def test_bad_joint_limits(tmp_path: Path) -> None:
    text = _urdf(_joint("j", "revolute", "base_link", "l1", '<limit lower="1" upper="-1" velocity="1" effort="1"/>'))
    with pytest.raises(UrdfError, match=r"urdf: joint 'j' \(line 1\) in .*: limit expected lower <= upper, got lower=1, upper=-1"):
        chain_from_urdf(_write(tmp_path, text), tip="l1", base="base_link")


# ---------------------------------------------------------------- real files as shipped

ERD = erd_robots()
REAL = [
    ("panda_description/urdf/panda.urdf", "panda_hand", 7),
    ("ur_description/urdf/ur5_robot.urdf", "tool0", 6),
    ("ur_description/urdf/ur5_gripper.urdf", "tool0", 6),
    ("kinova_description/robots/kinova.urdf", None, None),
    ("z1_description/urdf/z1.urdf", None, None),
    ("xarm_description/urdf/xarm7.urdf", None, None),
    ("tiago_description/robots/tiago.urdf", None, None),
    ("pr2_description/urdf/pr2.urdf", None, None),
]


@pytest.mark.skipif(ERD is None, reason="example-robot-data is not installed")
@pytest.mark.parametrize("relpath, tip, dof", REAL, ids=[r[0].split("/")[0] for r in REAL])
def test_real_urdfs_load(relpath: str, tip: str | None, dof: int | None, capfd: pytest.CaptureFixture[str]) -> None:
    path = ERD / relpath  # type: ignore[operator]
    if not path.is_file():
        pytest.skip(f"{relpath} not in this example-robot-data")
    if tip is None:  # the deepest link
        from dlsik.model._urdf_xml import read_tree

        tree = read_tree(path, str(path))
        depth = {}
        for link in tree.links:
            d, cur = 0, link
            while cur in tree.parent_of:
                cur = tree.parent_link(cur)
                d += 1
            depth[link] = d
        tip = max(depth, key=depth.get)
        capfd.readouterr()
    try:
        robot = dlsik.Robot.from_urdf(path, tip=tip)
    except UrdfError as exc:  # a floating or planar base inside the chain is a legitimate refusal
        assert "floating" in str(exc) or "planar" in str(exc) or "mimic" in str(exc)
        return
    assert capfd.readouterr().err == ""
    if dof is not None:
        assert robot.dof == dof
    T = robot.fk(robot.mid_configuration())
    assert np.isfinite(T).all()


@pytest.mark.skipif(rtb_irb140() is None, reason="rtb-data is not installed")
def test_rtb_irb140_loads() -> None:
    robot = dlsik.Robot.from_urdf(rtb_irb140(), tip="tool0")  # type: ignore[arg-type]
    assert robot.joint_names == tuple(f"joint_{i}" for i in range(1, 7))
    np.testing.assert_allclose(robot.velocity_limits, [2.618, 2.618, 2.618, 6.2832, 6.2832, 7.854])
