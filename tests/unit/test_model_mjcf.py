"""MJCF models through MuJoCo: the chain against MuJoCo's own kinematics (mj_kinematics, mj_jacBody)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import dlsik
from dlsik.errors import ModelInputError

mujoco = pytest.importorskip("mujoco", reason="mujoco (the dlsik[mjcf] extra) is not installed")

# every MuJoCo feature the loader maps: body pos/quat/euler, a joint off the body origin, a
# non-unit axis, a joint ref (qpos0), two joints in one body, a slide, an unlimited hinge,
# a body without joints, a site as tip, degrees in ranges, and a branch off the chain
ARM = """
<mujoco model="arm">
  <compiler angle="degree"/>
  <worldbody>
    <body name="base" pos="0.1 0.2 0.3" euler="0 0 30">
      <body name="link1" pos="0 0 0.2" quat="0.9 0.1 0.2 0.3">
        <joint name="j1" type="hinge" axis="0 0 2" range="-170 170" pos="0.01 0 0"/>
        <geom size="0.05"/>
        <body name="link2" pos="0.3 0 0" euler="90 0 0">
          <joint name="j2" type="hinge" axis="0 1 0" range="-90 90" ref="20"/>
          <joint name="j3" type="hinge" axis="1 1 0" pos="0 0.05 0.02" range="-45 45"/>
          <geom size="0.05"/>
          <body name="spacer" pos="0 0 0.1" quat="0.7 0 0.7 0">
            <body name="link3" pos="0.2 0 0">
              <joint name="slide" type="slide" axis="0 0 1" range="0 0.1"/>
              <geom size="0.05"/>
              <body name="link4" pos="0 0.1 0">
                <joint name="wrist" type="hinge" axis="0 0 1" pos="0.02 0 0"/>
                <geom size="0.05"/>
                <site name="tcp" pos="0 0 0.07" euler="0 90 0"/>
              </body>
            </body>
          </body>
          <body name="finger" pos="0 0.1 0"><joint name="f" type="slide" range="0 0.02"/><geom size="0.01"/></body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def arm_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("mjcf") / "arm.xml"
    path.write_text(ARM)
    return path


def _mujoco_pose_and_jacobian(model, data, q: np.ndarray, names: tuple[str, ...], body: str):
    for name, qi in zip(names, q, strict=True):
        data.qpos[model.joint(name).qposadr[0]] = qi
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    b = model.body(body).id
    T = np.eye(4)
    T[:3, :3] = data.xmat[b].reshape(3, 3)
    T[:3, 3] = data.xpos[b]
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jacBody(model, data, jacp, jacr, b)
    cols = [model.joint(n).dofadr[0] for n in names]
    return T, np.vstack([jacp, jacr])[:, cols]


@pytest.mark.parametrize("tip", ["link2", "link4"])
def test_fk_and_jacobian_match_mujoco(arm_path: Path, tip: str) -> None:
    robot = dlsik.Robot.from_mjcf(arm_path, tip=tip)
    model = mujoco.MjModel.from_xml_path(str(arm_path))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(5)
    for q in robot.random_configurations(20, seed=int(rng.integers(100))):
        T, J = robot.fk_jacobian(q)
        T_mj, J_mj = _mujoco_pose_and_jacobian(model, data, q, robot.joint_names, tip)
        np.testing.assert_allclose(T, T_mj, atol=1e-10)
        np.testing.assert_allclose(J, J_mj, atol=1e-10)
        for frame in robot.frame_names:  # every body of the chain is a frame
            T_f, _ = _mujoco_pose_and_jacobian(model, data, q, robot.joint_names, frame)
            np.testing.assert_allclose(robot.fk(q, frame=frame), T_f, atol=1e-10)


def test_the_model_reads_names_limits_and_types(arm_path: Path) -> None:
    robot = dlsik.Robot.from_mjcf(arm_path, tip="tcp")
    assert robot.name == "arm" and robot.joint_names == ("j1", "j2", "j3", "slide", "wrist")
    assert robot.joint_types == ("revolute", "revolute", "revolute", "prismatic", "continuous")
    np.testing.assert_allclose(robot.upper[:4], [np.radians(170), np.radians(90), np.radians(45), 0.1])
    assert robot.frame_names == ("world", "base", "link1", "link2", "spacer", "link3", "link4", "tcp")


def test_site_tip_and_body_base(arm_path: Path) -> None:
    robot = dlsik.Robot.from_mjcf(arm_path, tip="tcp", base="link1")
    model = mujoco.MjModel.from_xml_path(str(arm_path))
    data = mujoco.MjData(model)
    q = np.array([0.3, -0.2, 0.1, 0.05, 1.0])
    names = ("j2", "j3", "slide", "wrist")
    assert robot.joint_names == names
    T_base, _ = _mujoco_pose_and_jacobian(model, data, np.r_[0.7, q[:4]], ("j1", *names), "link1")
    site = model.site("tcp").id
    T_site = np.eye(4)
    T_site[:3, :3], T_site[:3, 3] = data.site_xmat[site].reshape(3, 3), data.site_xpos[site]
    np.testing.assert_allclose(robot.fk(q[:4]), np.linalg.solve(T_base, T_site), atol=1e-10)


def test_errors_name_the_file_and_element(arm_path: Path, tmp_path: Path) -> None:
    with pytest.raises(ModelInputError, match=r"tip: unknown body or site 'hand' in .*arm\.xml; bodies: world, base, "):
        dlsik.Robot.from_mjcf(arm_path, tip="hand")
    with pytest.raises(ModelInputError, match=r"tip: body 'finger' is not below base 'link3'"):
        dlsik.Robot.from_mjcf(arm_path, tip="finger", base="link3")
    with pytest.raises(ModelInputError, match=r"path: MJCF file not found: .*nope\.xml"):
        dlsik.Robot.from_mjcf(tmp_path / "nope.xml", tip="a")
    bad = tmp_path / "bad.xml"
    bad.write_text('<mujoco><worldbody><body name="a"><joint type="ball"/><geom size="1"/></body></worldbody></mujoco>')
    with pytest.raises(ModelInputError, match=r"mjcf: joint 'joint0' of body 'a' in .*bad\.xml is a ball joint"):
        dlsik.Robot.from_mjcf(bad, tip="a")
    bad.write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(ModelInputError, match=r"mjcf: MuJoCo cannot compile .*bad\.xml: "):
        dlsik.Robot.from_mjcf(bad, tip="a")
