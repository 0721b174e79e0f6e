"""Every built-in robot's Jacobian (tip and wrist point) against central finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from kinematics_paths import fd_jacobian, skewed_robot

import dlsik

ROBOTS = dlsik.list_robots()
TOL = 1e-7  # central differences with h = 1e-6: truncation ~1e-12, round-off ~1e-10


def _configurations(robot: dlsik.Robot) -> np.ndarray:
    rng = np.random.default_rng(7)
    random = robot.random_configurations(6, seed=3)
    named = np.array(list(robot.configurations.values()))
    near = named + rng.normal(scale=1e-6, size=named.shape)  # near-singular on purpose
    return np.vstack([random, named, near])


@pytest.mark.parametrize("name", ROBOTS)
def test_tip_jacobian_matches_finite_differences(name: str) -> None:
    robot = dlsik.load_robot(name)
    for q in _configurations(robot):
        J = robot.jacobian(q)
        assert np.abs(J - fd_jacobian(robot, q, np.zeros(3))).max() < TOL


@pytest.mark.parametrize("name", [n for n in ROBOTS if dlsik.load_robot(n).wrist_offset is not None])
def test_wrist_jacobian_matches_finite_differences(name: str) -> None:
    robot = dlsik.load_robot(name)
    for q in _configurations(robot):
        J = robot.jacobian(q, point="wrist")
        assert np.abs(J - fd_jacobian(robot, q, robot.wrist_offset)).max() < TOL


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_at_an_offset_point_matches_finite_differences(name: str) -> None:
    robot = dlsik.load_robot(name)
    offset = np.array([0.03, -0.02, 0.1])
    q = robot.random_configurations(1, seed=11)[0]
    assert np.abs(robot.jacobian(q, point=offset) - fd_jacobian(robot, q, offset)).max() < TOL


@pytest.mark.parametrize("name", ROBOTS)
def test_batch_equals_loop(name: str) -> None:
    robot = dlsik.load_robot(name)
    Q = robot.random_configurations(17, seed=5)
    T, J = robot.fk_jacobian(Q)
    assert T.shape == (17, 4, 4) and J.shape == (17, 6, robot.dof)
    for b in range(17):
        Tb, Jb = robot.fk_jacobian(Q[b])
        np.testing.assert_array_equal(T[b], Tb)
        np.testing.assert_array_equal(J[b], Jb)
        np.testing.assert_array_equal(robot.fk(Q)[b], robot.fk(Q[b]))
    Jw = robot.jacobian(Q, point="wrist") if robot.wrist_offset is not None else None
    if Jw is not None:
        np.testing.assert_array_equal(Jw[3], robot.jacobian(Q[3], point="wrist"))


@pytest.mark.parametrize("name", ROBOTS)
def test_fk_matches_composed_joint_transforms(name: str) -> None:
    """T = base J_0(q_0) ... J_{n-1}(q_{n-1}) tool, composed here in plain numpy."""
    robot = dlsik.load_robot(name)
    q = robot.random_configurations(1, seed=2)[0]
    T = robot.base.copy()
    for j, qi in zip(robot.joints, q, strict=True):
        M = np.eye(4)
        angle = qi + j.offset
        if j.type == "prismatic":
            M[:3, 3] = j.axis * angle
        else:
            K = np.array([[0, -j.axis[2], j.axis[1]], [j.axis[2], 0, -j.axis[0]], [-j.axis[1], j.axis[0], 0]])
            M[:3, :3] = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
        T = T @ j.origin @ M
    T = T @ robot.tool
    np.testing.assert_allclose(robot.fk(q), T, atol=1e-13)
    np.testing.assert_allclose(robot.frames(q)[-1], T, atol=1e-13)


def test_results_do_not_alias_between_calls() -> None:
    robot = dlsik.load_robot("ur5")
    q1, q2 = robot.random_configurations(2, seed=1)
    T1, J1 = robot.fk_jacobian(q1)
    T1c, J1c = T1.copy(), J1.copy()
    robot.fk_jacobian(q2)
    robot.jacobian(q2)
    robot.fk(q2)
    np.testing.assert_array_equal(T1, T1c)
    np.testing.assert_array_equal(J1, J1c)


def test_prismatic_continuous_and_skewed_axes_match_finite_differences() -> None:
    robot = skewed_robot()
    for q in robot.random_configurations(5, seed=8):
        assert np.abs(robot.jacobian(q) - fd_jacobian(robot, q, np.zeros(3))).max() < TOL
        assert np.abs(robot.jacobian(q, point="wrist") - fd_jacobian(robot, q, robot.wrist_offset)).max() < TOL
    Q = robot.random_configurations(4, seed=9)
    np.testing.assert_array_equal(robot.jacobian(Q)[2], robot.jacobian(Q[2]))


def test_prismatic_dh_row_matches_finite_differences() -> None:
    robot = dlsik.Robot.from_dh(
        [(0.1, np.pi / 2, 0.2, 0.0), (0.0, -np.pi / 2, 0.3, 0.2), (0.25, 0.0, 0.0, 0.1)],
        "standard", joint_types=["revolute", "prismatic", "revolute"],
    )
    q = np.array([0.3, 0.15, -0.4])
    assert np.abs(robot.jacobian(q) - fd_jacobian(robot, q, np.zeros(3))).max() < TOL
    assert np.allclose(robot.jacobian(q)[3:, 1], 0.0)
