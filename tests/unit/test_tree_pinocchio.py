"""FK and Jacobians of every link of real trees against Pinocchio, to 1e-12, and against finite
differences: the shipped dual-arm URDF and example-robot-data's Baxter, TALOS upper body and
Allegro hand (docs/trees.md).

Pinocchio's joint order is its own (the file's depth-first order); columns are compared by
joint name. Joints off the tree's paths (fingers, legs, the head) are locked at zero.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import dlsik
from kinematics_paths import fd_jacobian
from tree_cases import ERD_TREES, load_tree

pin = pytest.importorskip("pinocchio", reason="pin (Pinocchio) is not installed")

TOL = 1e-12
CASES = ["dual"] + [c[0] for c in ERD_TREES]


def _pin_model(path, robot):
    model = pin.buildModelFromUrdf(str(path))
    keep = set(robot.joint_names)
    lock = [i for i in range(1, model.njoints) if model.names[i] not in keep]
    if lock:
        model = pin.buildReducedModel(model, lock, pin.neutral(model))
    assert set(model.names[1:]) == keep
    return model


def _pin_q(model, robot, q):
    out = np.zeros(model.nq)
    for i in range(1, model.njoints):
        j = model.joints[i]
        qi = q[robot.joint_names.index(model.names[i])]
        if j.nq == 2:
            out[j.idx_q:j.idx_q + 2] = np.cos(qi), np.sin(qi)
        else:
            out[j.idx_q] = qi
    return out


def _columns(model, robot):
    """cols[c]: Pinocchio's velocity index of dlsik's joint c."""
    return [model.joints[model.getJointId(name)].idx_v for name in robot.joint_names]


@pytest.mark.parametrize("case", CASES)
def test_every_frame_of_the_tree_matches_pinocchio(case: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dlsik.model.UrdfWarning)
        path, robot = load_tree(case)
    model = _pin_model(path, robot)
    data = model.createData()
    cols = _columns(model, robot)
    frames = [f for f in robot.frame_names if model.existFrame(f)]
    assert set(robot.tips) <= set(frames) and len(frames) > len(robot.tips)
    Q = robot.random_configurations(5, seed=3)
    T_tips, J_tips = robot.fk_jacobian(Q)
    for b, q in enumerate(Q):
        pin.computeJointJacobians(model, data, _pin_q(model, robot, q))
        pin.updateFramePlacements(model, data)
        for name in frames:
            fid = model.getFrameId(name)
            J_pin = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:, cols]
            T, J = robot.fk_jacobian(q, frame=name)
            assert np.abs(T - data.oMf[fid].homogeneous).max() < TOL, name
            assert np.abs(J - J_pin).max() < TOL, name
            assert np.abs(robot.fk(q, frame=name) - T).max() == 0.0
        for t, name in enumerate(robot.tips):
            fid = model.getFrameId(name)
            J_pin = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:, cols]
            assert np.abs(T_tips[b, t] - data.oMf[fid].homogeneous).max() < TOL
            assert np.abs(J_tips[b, 6 * t:6 * t + 6] - J_pin).max() < TOL


@pytest.mark.parametrize("case", ["dual", "talos-upper"])
def test_stacked_jacobian_matches_finite_differences(case: str) -> None:
    _, robot = load_tree(case)
    offset = np.zeros(3)
    for q in robot.random_configurations(3, seed=5):
        J = robot.jacobian(q)
        for t, name in enumerate(robot.tips):
            tip = _OneFrame(robot, name)
            np.testing.assert_allclose(J[6 * t:6 * t + 6], fd_jacobian(tip, q, offset), atol=1e-7)


class _OneFrame:
    """``fk`` of one frame of a tree, for :func:`fd_jacobian`."""

    def __init__(self, robot, frame: str) -> None:
        self.robot, self.frame = robot, frame

    def fk(self, q):
        return self.robot.fk(q, frame=self.frame)
