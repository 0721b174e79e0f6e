"""Hard joint limits in the servo step (SNS): bounds hold, the task is scaled, not distorted."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik.tasks import Posture
from servo_arms import PANDA_Q0, shifted

TOL = 1e-9


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def _within(rec: dlsik.Recording, robot: dlsik.Robot) -> None:
    assert np.all(rec.q >= robot.lower - TOL) and np.all(rec.q <= robot.upper + TOL)
    assert np.all(np.abs(rec.dq) <= robot.velocity_limits + TOL)
    assert not rec.position_limits.exceeded and not rec.speed_limits.exceeded


def test_a_far_target_never_passes_a_limit(panda: dlsik.Robot) -> None:
    T0 = panda.fk(PANDA_Q0)
    traj = dlsik.Trajectory.line(T0, shifted(T0, np.array([0.6, -0.5, -0.6])), duration=0.3)
    rec = dlsik.track(panda, traj, PANDA_Q0, dt=1e-3)
    _within(rec, panda)
    assert rec.task_scale.min() < 1.0 and rec.saturated.any()  # the limits were active


def test_the_plain_step_passes_the_same_limits(panda: dlsik.Robot) -> None:
    T0 = panda.fk(PANDA_Q0)
    traj = dlsik.Trajectory.line(T0, shifted(T0, np.array([0.6, -0.5, -0.6])), duration=0.3)
    rec = dlsik.track(panda, traj, PANDA_Q0, dt=1e-3, limits=None)
    assert rec.speed_limits.exceeded  # the limits matter on this line


def test_scaled_task_keeps_its_direction(panda: dlsik.Robot) -> None:
    clik = dlsik.Clik(panda, gain=(100.0, 100.0))
    T = shifted(panda.fk(PANDA_Q0), np.array([0.0, 0.02, 0.0]))
    s = clik.step(PANDA_Q0, T, np.zeros(6))
    v = 100.0 * s.error
    assert 0.0 < s.task_scale < 1.0 and s.lam2 == 0.0
    np.testing.assert_allclose(panda.jacobian(PANDA_Q0) @ s.dq, s.task_scale * v, atol=1e-9)


def test_no_active_limit_gives_the_plain_step(panda: dlsik.Robot) -> None:
    T = shifted(panda.fk(PANDA_Q0), np.array([1e-4, -2e-4, 1e-4]))
    plain = dlsik.Clik(panda, limits=None).step(PANDA_Q0, T, np.zeros(6))
    servo = dlsik.Clik(panda).step(PANDA_Q0, T, np.zeros(6))
    assert servo.task_scale == 1.0 and not servo.saturated.any()
    np.testing.assert_allclose(servo.dq, plain.dq, atol=1e-9)


def test_a_start_outside_is_driven_back_at_the_speed_limit(panda: dlsik.Robot) -> None:
    q = PANDA_Q0.copy()
    q[3] = panda.upper[3] + 0.05
    clik = dlsik.Clik(panda)
    s = clik.step(q, panda.fk(PANDA_Q0), np.zeros(6))
    assert s.limit_conflict[3] and not s.limit_conflict[[0, 1, 2, 4, 5, 6]].any()
    assert s.dq[3] == pytest.approx(-panda.velocity_limits[3], abs=1e-12)


def test_acceleration_limits_bound_the_change_of_speed(panda: dlsik.Robot) -> None:
    acc = np.full(7, 5.0)
    lim = dlsik.JointLimits(panda.lower, panda.upper, panda.velocity_limits, acceleration=acc)
    T0 = panda.fk(PANDA_Q0)
    traj = dlsik.Trajectory.line(T0, shifted(T0, np.array([0.3, 0.2, -0.2])), duration=0.3, timing="trapezoidal")
    rec = dlsik.track(panda, traj, PANDA_Q0, dt=1e-3, limits=lim)
    _within(rec, panda)
    jump = np.abs(np.diff(np.vstack([np.zeros(7), rec.dq]), axis=0))
    assert not rec.limit_conflict.any()
    assert np.all(jump <= acc * 1e-3 + TOL)


def test_margin_keeps_joints_off_their_limits(panda: dlsik.Robot) -> None:
    lim = dlsik.JointLimits(panda.lower, panda.upper, panda.velocity_limits, margin=0.05)
    T0 = panda.fk(PANDA_Q0)
    traj = dlsik.Trajectory.line(T0, shifted(T0, np.array([0.6, -0.5, -0.6])), duration=0.5)
    rec = dlsik.track(panda, traj, PANDA_Q0, limits=lim, tasks=[Posture()])
    assert np.all(rec.q >= panda.lower + 0.05 - TOL) and np.all(rec.q <= panda.upper - 0.05 + TOL)


def _circle(T_c: np.ndarray, radius: float, laps: int, lap_time: float) -> dlsik.Trajectory:
    """Laps of a circle in the base x-y plane through T_c's position, T_c's orientation held."""
    theta = np.linspace(np.pi, np.pi + 2 * np.pi * laps, 24 * laps + 1)
    poses = np.repeat(T_c[None], theta.size, axis=0)
    poses[:, 0, 3] += radius * (np.cos(theta) - 1.0)
    poses[:, 1, 3] += radius * np.sin(theta)
    return dlsik.Trajectory.waypoints(poses, np.full(theta.size - 1, lap_time / 24), timing="trapezoidal")


def test_irb2000_long_circle_through_the_wrist_stays_within_limits() -> None:
    from dlsik.experiments.scenarios import build_scenario, solve_pose

    sc = build_scenario("wrist")
    robot = sc.robot
    traj = _circle(robot.fk(sc.q_crossing), 0.05, laps=6, lap_time=1.5)
    q0 = solve_pose(robot, traj.sample(np.zeros(1))[0][0], sc.q_crossing)
    free = dlsik.track(robot, traj, q0, dt=2e-3, limits=None)
    rec = dlsik.track(robot, traj, q0, dt=2e-3)
    assert free.speed_limits.exceeded  # the wrist singularity makes the plain step race
    _within(rec, robot)
    assert np.abs(rec.q[:, [3, 5]]).max() <= np.radians(200.0) + TOL  # no winding of q4, q6


def test_unbounded_joints_are_simply_unbounded() -> None:
    rows = [(0.0, np.pi / 2, 0.4, 0.0), (0.4, 0.0, 0.0, 0.0), (0.05, np.pi / 2, 0.0, 0.0),
            (0.0, -np.pi / 2, 0.4, 0.0), (0.0, np.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.1, 0.0)]
    robot = dlsik.Robot.from_dh(rows)  # no limits given: -inf..inf, infinite speed
    q = np.array([0.1, 0.5, -0.4, 0.3, 0.6, -0.2])
    T = shifted(robot.fk(q), np.array([0.01, -0.01, 0.02]))
    servo = dlsik.Clik(robot).step(q, T, np.zeros(6))
    plain = dlsik.Clik(robot, limits=None).step(q, T, np.zeros(6))
    assert np.all(np.isfinite(servo.dq)) and servo.task_scale == 1.0 and not servo.saturated.any()
    np.testing.assert_allclose(servo.dq, plain.dq, atol=1e-9)
