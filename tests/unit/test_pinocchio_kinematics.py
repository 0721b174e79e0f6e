"""FK and Jacobian against Pinocchio on real URDFs (example-robot-data, rtb-data), to 1e-10.

Pinocchio's frame Jacobian in LOCAL_WORLD_ALIGNED is [linear; angular] at the frame origin in
world axes, the same as dlsik's geometric Jacobian. (computeFrameJacobian with the default
LOCAL frame does not update data.oMf, so placements come from updateFramePlacements.)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import dlsik
from kinematics_paths import erd_robots, rtb_irb140

pin = pytest.importorskip("pinocchio", reason="pin (Pinocchio) is not installed")

TOL = 1e-10
ERD = erd_robots()
CASES = [
    ("erd", "panda_description/urdf/panda.urdf", "panda_link8"),
    ("erd", "panda_description/urdf/panda.urdf", "panda_hand_tcp"),
    ("erd", "ur_description/urdf/ur5_robot.urdf", "tool0"),
    ("erd", "ur_description/urdf/ur5_robot.urdf", "ee_link"),
    ("erd", "kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),
    ("erd", "z1_description/urdf/z1.urdf", "link06"),
    ("rtb", "irb140", "tool0"),
]


def _path(where: str, rel: str) -> Path:
    if where == "rtb":
        p = rtb_irb140()
        if p is None:
            pytest.skip("rtb-data is not installed")
        return p
    if ERD is None:
        pytest.skip("example-robot-data is not installed (site-packages/cmeel.prefix/share/example-robot-data)")
    p = ERD / rel
    if not p.is_file():
        pytest.skip(f"{rel} is not in this example-robot-data")
    return p


def _pin_model(path: Path, robot: dlsik.Robot):
    model = pin.buildModelFromUrdf(str(path))
    keep = set(robot.joint_names)
    lock = [i for i in range(1, model.njoints) if model.names[i] not in keep]
    if lock:  # fingers and other branches: lock them at the neutral position
        model = pin.buildReducedModel(model, lock, pin.neutral(model))
    assert tuple(model.names[1:]) == robot.joint_names
    return model


def _pin_q(model, q: np.ndarray) -> np.ndarray:
    """Pinocchio's configuration: continuous joints as (cos q, sin q)."""
    out = []
    for joint, qi in zip(list(model.joints)[1:], q, strict=True):
        out += [np.cos(qi), np.sin(qi)] if joint.nq == 2 else [qi]
    return np.array(out)


@pytest.mark.parametrize("where, rel, tip", CASES, ids=[f"{c[1].split('/')[0]}-{c[2]}" for c in CASES])
def test_fk_and_jacobian_match_pinocchio(where: str, rel: str, tip: str) -> None:
    path = _path(where, rel)
    if not pin.buildModelFromUrdf(str(path)).existFrame(tip):
        pytest.skip(f"{tip} not in {rel}")
    robot = dlsik.Robot.from_urdf(path, tip=tip)
    model = _pin_model(path, robot)
    data = model.createData()
    fid = model.getFrameId(tip)
    Q = robot.random_configurations(20, seed=13)
    T_batch, J_batch = robot.fk_jacobian(Q)
    for b, q in enumerate(Q):
        pin.computeJointJacobians(model, data, _pin_q(model, q))
        pin.updateFramePlacements(model, data)
        J_pin = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        T_pin = data.oMf[fid].homogeneous
        T, J = robot.fk_jacobian(q)
        assert np.abs(T - T_pin).max() < TOL
        assert np.abs(J - J_pin).max() < TOL
        assert np.abs(T_batch[b] - T_pin).max() < TOL
        assert np.abs(J_batch[b] - J_pin).max() < TOL
        frames = robot.frames(q)  # each joint's child link frame = Pinocchio's joint frame
        for i in range(robot.dof):
            assert np.abs(frames[i] - data.oMi[i + 1].homogeneous).max() < TOL


def test_limits_match_pinocchio() -> None:
    path = _path("erd", "panda_description/urdf/panda.urdf")
    robot = dlsik.Robot.from_urdf(path, tip="panda_hand")
    model = _pin_model(path, robot)
    np.testing.assert_array_equal(robot.lower, model.lowerPositionLimit)
    np.testing.assert_array_equal(robot.upper, model.upperPositionLimit)
    np.testing.assert_array_equal(robot.velocity_limits, model.velocityLimit)


TOY = """<?xml version="1.0"?>
<robot name="toy">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/><link name="tip"/>
  <joint name="fix" type="fixed"><parent link="base"/><child link="a"/><origin xyz="0.1 0 0.2" rpy="0.3 -0.2 0.1"/></joint>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0.1 0.3" rpy="0 0 0.5"/>
    <axis xyz="0 0 -1"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="0.2 0 0" rpy="1.0 0 0"/>
    <axis xyz="0.6 0.8 0"/><limit lower="-0.3" upper="0.3" velocity="1" effort="1"/></joint>
  <joint name="j3" type="continuous"><parent link="c"/><child link="d"/><origin xyz="0 0 0.25" rpy="0 0.7 0"/>
    <axis xyz="1 2 3"/></joint>
  <joint name="j4" type="revolute"><parent link="d"/><child link="e"/><origin xyz="0.05 -0.1 0.1" rpy="-0.4 0.2 2.0"/>
    <axis xyz="0 -1 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="tool" type="fixed"><parent link="e"/><child link="tip"/><origin xyz="0 0 0.12" rpy="0 1.5707963267948966 0"/></joint>
</robot>
"""


def test_unaligned_negative_prismatic_and_continuous_axes_match_pinocchio(tmp_path: Path) -> None:
    path = tmp_path / "toy.urdf"
    path.write_text(TOY)
    robot = dlsik.Robot.from_urdf(path, tip="tip")
    model = _pin_model(path, robot)
    data = model.createData()
    fid = model.getFrameId("tip")
    for q in robot.random_configurations(20, seed=4):
        pin.computeJointJacobians(model, data, _pin_q(model, q))
        pin.updateFramePlacements(model, data)
        T, J = robot.fk_jacobian(q)
        assert np.abs(T - data.oMf[fid].homogeneous).max() < TOL
        assert np.abs(J - pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)).max() < TOL


@pytest.mark.parametrize("rel, tip", [("panda_description/urdf/panda.urdf", "panda_hand_tcp"),
                                      ("ur_description/urdf/ur5_robot.urdf", "tool0")], ids=["panda", "ur5"])
def test_every_link_frame_matches_pinocchio(rel: str, tip: str) -> None:
    """fk(q, frame=link) and jacobian(q, frame=link) for each link of the chain, base to tip."""
    path = _path("erd", rel)
    robot = dlsik.Robot.from_urdf(path, tip=tip)
    model = _pin_model(path, robot)
    data = model.createData()
    assert robot.frame_names[-1] == tip and len(robot.frame_names) > robot.dof
    rng = np.random.default_rng(3)
    for q in rng.uniform(-2, 2, size=(5, robot.dof)):
        pq = _pin_q(model, q)
        pin.computeJointJacobians(model, data, pq)
        pin.updateFramePlacements(model, data)
        Q = np.stack([q, q])
        for link in robot.frame_names:
            fid = model.getFrameId(link)
            assert np.abs(robot.fk(q, frame=link) - data.oMf[fid].homogeneous).max() < TOL
            J_pin = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            assert np.abs(robot.jacobian(q, frame=link) - J_pin).max() < TOL
            T_b, J_b = robot.fk_jacobian(Q, frame=link)  # the batch path gives the same
            assert np.abs(T_b[1] - data.oMf[fid].homogeneous).max() < TOL and np.abs(J_b[0] - J_pin).max() < TOL
            assert np.abs(robot.fk(Q, frame=link)[0] - data.oMf[fid].homogeneous).max() < TOL
