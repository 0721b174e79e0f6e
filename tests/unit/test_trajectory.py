"""Trajectories: end points, the twist as the pose's time derivative, timing laws, errors."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik import InputError, ShapeError, UnknownNameError
from dlsik.spatial import exp_so3, log_so3, transform
from dlsik.trajectory import Trajectory, timing_law

T0 = transform(exp_so3([0.1, 0.2, 0.3]), [1.0, 0.0, 1.0])
T1 = transform(exp_so3([-0.5, 0.4, 1.0]), [0.5, 0.3, 1.4])
T2 = transform(exp_so3([0.3, -0.2, 0.1]), [0.8, -0.2, 1.2])


def _numeric_twist(traj: Trajectory, t: float, h: float = 1e-6) -> np.ndarray:
    """[dp/dt; w] with S(w) = dR/dt R^T, by central differences."""
    Tp, Tm, T = traj.pose(t + h), traj.pose(t - h), traj.pose(t)
    v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
    W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T[:3, :3].T
    return np.concatenate([v, [W[2, 1], W[0, 2], W[1, 0]]])


@pytest.mark.parametrize("timing", ["quintic", "trapezoidal"])
def test_line_end_points_and_straight_position(timing: str) -> None:
    traj = Trajectory.line(T0, T1, 2.0, timing)
    np.testing.assert_allclose(traj.pose(0.0), T0, atol=1e-14)
    np.testing.assert_allclose(traj.pose(2.0), T1, atol=1e-14)
    p = traj.sample(np.linspace(0, 2, 21))[0][:, :3, 3]
    d = T1[:3, 3] - T0[:3, 3]
    off_line = np.cross(p - T0[:3, 3], d / np.linalg.norm(d))
    assert np.abs(off_line).max() < 1e-14


@pytest.mark.parametrize("timing", ["quintic", "trapezoidal"])
@pytest.mark.parametrize("t", [0.13, 0.77, 1.0, 1.61])
def test_line_twist_is_the_derivative_of_the_pose(timing: str, t: float) -> None:
    traj = Trajectory.line(T0, T1, 2.0, timing)
    np.testing.assert_allclose(traj.twist(t), _numeric_twist(traj, t), atol=1e-7)


def test_line_orientation_is_the_geodesic() -> None:
    traj = Trajectory.line(T0, T1, 2.0)
    w = log_so3(T1[:3, :3] @ T0[:3, :3].T)
    for t in (0.3, 1.2):
        wt = log_so3(traj.pose(t)[:3, :3] @ T0[:3, :3].T)
        np.testing.assert_allclose(np.cross(wt, w), 0.0, atol=1e-12)  # same axis


def test_twist_zero_at_rest_and_outside_the_duration() -> None:
    traj = Trajectory.line(T0, T1, 2.0)
    for t in (0.0, 2.0, -1.0, 3.0):
        np.testing.assert_allclose(traj.twist(t), 0.0, atol=1e-14)
    np.testing.assert_allclose(traj.pose(5.0), T1, atol=1e-14)
    np.testing.assert_allclose(traj.pose(-5.0), T0, atol=1e-14)


def test_timing_laws() -> None:
    tau = np.linspace(0, 1, 1001)
    for timing in ("quintic", "trapezoidal"):
        s, ds = timing_law(tau, timing)
        assert s[0] == 0.0 and abs(s[-1] - 1.0) < 1e-15
        assert np.all(np.diff(s) >= 0)
        np.testing.assert_allclose(np.gradient(s, tau)[5:-5], ds[5:-5], atol=2e-3)
        np.testing.assert_allclose(ds, ds[::-1], atol=1e-12)
    s, ds = timing_law(tau, "quintic")
    assert abs(ds.max() - 1.875) < 1e-6
    s, ds = timing_law(tau, "trapezoidal", accel_fraction=0.2)
    assert abs(ds.max() - 1.25) < 1e-12


def test_waypoints_pass_through_and_stop_at_each() -> None:
    traj = Trajectory.waypoints(np.stack([T0, T1, T2, T2]), [1.0, 1.5, 0.5])
    assert traj.duration == 3.0 and traj.kind == "waypoints"
    for t, T in ((0.0, T0), (1.0, T1), (2.5, T2), (3.0, T2)):
        np.testing.assert_allclose(traj.pose(t), T, atol=1e-13)
        np.testing.assert_allclose(traj.twist(t), 0.0, atol=1e-13)
    np.testing.assert_allclose(traj.twist(2.8), 0.0, atol=1e-14)  # the hold
    for t in (0.4, 1.9):
        np.testing.assert_allclose(traj.twist(t), _numeric_twist(traj, t), atol=1e-7)


def test_times_grid() -> None:
    traj = Trajectory.line(T0, T1, 2.0)
    t = traj.times(1e-3)
    assert t.shape == (2001,) and t[0] == 0.0 and abs(t[-1] - 2.0) < 1e-12


@pytest.fixture(scope="module")
def robot() -> dlsik.Robot:
    return dlsik.load_robot("irb2000")


def test_joint_path_from_way_points(robot: dlsik.Robot) -> None:
    W = np.array([[0.0, 0.2, 0.1, 0.0, 0.5, 0.0], [0.3, -0.1, 0.2, 0.4, 0.2, -0.3], [0.1, 0.0, 0.0, 0.2, 0.6, 0.1]])
    traj = Trajectory.joint_path(robot, W, 2.0)
    np.testing.assert_allclose(traj.pose(0.0), robot.fk(W[0]), atol=1e-14)
    np.testing.assert_allclose(traj.pose(1.0), robot.fk(W[1]), atol=1e-14)
    np.testing.assert_allclose(traj.pose(2.0), robot.fk(W[2]), atol=1e-14)
    for t in (0.3, 1.4):
        np.testing.assert_allclose(traj.twist(t), _numeric_twist(traj, t), atol=1e-7)


def test_joint_path_from_a_function(robot: dlsik.Robot) -> None:
    def q_of_t(t: float) -> np.ndarray:
        return np.array([0.3 * np.sin(t), 0.2, 0.1 * t, 0.0, 0.5 + 0.1 * t, 0.0])

    traj = Trajectory.joint_path(robot, q_of_t, 2.0)
    np.testing.assert_allclose(traj.pose(0.7), robot.fk(q_of_t(0.7)), atol=1e-14)
    np.testing.assert_allclose(traj.twist(0.7), _numeric_twist(traj, 0.7), atol=1e-6)
    exact = Trajectory.joint_path(robot, q_of_t, 2.0,
                                  qd_of_t=lambda t: np.array([0.3 * np.cos(t), 0, 0.1, 0, 0.1, 0]))
    np.testing.assert_allclose(exact.twist(0.7), traj.twist(0.7), atol=1e-6)


def test_errors(robot: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"duration: expected a number > 0.0, got -1.0"):
        Trajectory.joint_path(robot, np.zeros((2, 6)), -1.0)
    with pytest.raises(InputError, match=r"durations: expected every segment duration > 0 s, got \[0.0\]"):
        Trajectory.line(T0, T1, 0.0)
    with pytest.raises(UnknownNameError, match=r"unknown timing 'cubic'; expected one of: quintic, trapezoidal"):
        Trajectory.line(T0, T1, 1.0, "cubic")  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"T_goal: expected a homogeneous transform"):
        Trajectory.line(T0, 2 * T1, 1.0)
    with pytest.raises(InputError, match=r"poses: expected at least 2 way-point poses, got 1"):
        Trajectory.waypoints(T0[None], [])
    with pytest.raises(ShapeError, match=r"durations: expected shape \(2,\), got \(1,\)"):
        Trajectory.waypoints(np.stack([T0, T1, T2]), [1.0])
    with pytest.raises(InputError, match=r"accel_fraction: expected a number <= 0.5, got 0.7"):
        Trajectory.line(T0, T1, 1.0, "trapezoidal", accel_fraction=0.7)
    with pytest.raises(InputError, match=r"robot: expected a dlsik.Robot, got str"):
        Trajectory.joint_path("irb2000", np.zeros((2, 6)), 1.0)  # type: ignore[arg-type]
    with pytest.raises(ShapeError, match=r"path: expected shape \(\*, 6\), got \(2, 5\)"):
        Trajectory.joint_path(robot, np.zeros((2, 5)), 1.0)
    with pytest.raises(InputError, match=r"path: expected at least 2 joint way-points, got 1"):
        Trajectory.joint_path(robot, np.zeros((1, 6)), 1.0)
    with pytest.raises(InputError, match=r"dt: expected a number > 0.0, got 0.0"):
        Trajectory.line(T0, T1, 1.0).times(0.0)
    with pytest.raises(ShapeError, match=r"times: expected shape \(\*,\), got \(2, 2\)"):
        Trajectory.line(T0, T1, 1.0).sample(np.zeros((2, 2)))
