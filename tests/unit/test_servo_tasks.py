"""Null-space tasks with priority: the sigma_min gradient, what each task does, what it may not do."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik import tasks
from dlsik.damping import SigmaBand
from dlsik.inverse import DampedInverse
from dlsik.singular import ExactSVD
from servo_arms import PANDA_Q0, iiwa14, shifted


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def _prismatic_arm() -> dlsik.Robot:
    rows = [(0.1, np.pi / 2, 0.3, 0.0), (0.4, 0.0, 0.0, 0.3), (0.0, np.pi / 2, 0.2, 0.0),
            (0.0, -np.pi / 2, 0.35, 0.0), (0.0, np.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.1, 0.0), (0.05, 0.0, 0.0, 0.0)]
    return dlsik.Robot.from_dh(rows, joint_types=["revolute", "revolute", "prismatic", "revolute", "revolute",
                                                  "revolute", "revolute"])


def _fd_sigma_min(robot: dlsik.Robot, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    def smin(x: np.ndarray) -> float:
        return float(np.linalg.svd(robot.jacobian(x), compute_uv=False)[-1])

    return np.array([(smin(q + h * e) - smin(q - h * e)) / (2 * h) for e in np.eye(robot.dof)])


@pytest.mark.parametrize("name", ["panda", "irb2000", "ur5", "prismatic", "iiwa14"])
def test_sigma_min_gradient_matches_finite_differences(name: str) -> None:
    robot = {"prismatic": _prismatic_arm, "iiwa14": iiwa14}.get(name, lambda: dlsik.load_robot(name))()
    if robot is None:
        pytest.skip("rtb-data is not installed")
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(-1.2, 1.2, robot.dof)
        np.testing.assert_allclose(tasks.sigma_min_gradient(robot, q), _fd_sigma_min(robot, q), atol=1e-7)


def test_lower_levels_never_change_the_main_task_velocity(panda: dlsik.Robot) -> None:
    """With the same exact damping, J dq is the plain step's, in or out of the band, whatever the tasks."""
    inv = lambda: DampedInverse(SigmaBand(0.2, 0.05), ExactSVD())  # noqa: E731 - a wide band: damping is on
    stack = [tasks.Custom(lambda q: panda.jacobian(q)[:2] + 0.3, np.array([0.5, -0.2])),
             tasks.SingularityAvoidance(), tasks.Posture(q_rest=np.zeros(7))]
    T = shifted(panda.fk(PANDA_Q0), np.array([0.003, -0.002, 0.001]))
    plain = dlsik.Clik(panda, inverse=inv(), limits=None).step(PANDA_Q0, T, np.zeros(6))
    servo = dlsik.Clik(panda, inverse=inv(), limits=None, tasks=stack).step(PANDA_Q0, T, np.zeros(6))
    assert plain.lam2 > 0.0 and servo.lam2_levels[0] == pytest.approx(plain.lam2, rel=1e-12)
    J = panda.jacobian(PANDA_Q0)
    assert np.linalg.norm(servo.dq - plain.dq) > 1e-3  # the lower levels did move the arm
    np.testing.assert_allclose(J @ servo.dq, J @ plain.dq, atol=1e-9)


def test_posture_pulls_towards_rest_while_the_tip_holds(panda: dlsik.Robot) -> None:
    rest = PANDA_Q0 + np.array([0.3, 0.0, -0.3, 0.0, 0.2, 0.0, 0.0])
    T = panda.fk(PANDA_Q0)
    traj = dlsik.Trajectory.line(T, T, duration=1.0)
    rec = dlsik.track(panda, traj, PANDA_Q0, tasks=[tasks.Posture(q_rest=rest, gain=5.0)])
    start, end = np.linalg.norm(rec.q[0] - rest), np.linalg.norm(rec.q[-1] - rest)
    assert end < 0.8 * start
    assert rec.position_error_norm.max() < 1e-6 and rec.rotation_error.max() < 1e-5


def test_joint_limit_distance_moves_joints_to_mid_range(panda: dlsik.Robot) -> None:
    q0 = PANDA_Q0.copy()
    q0[0] = 2.5  # near the upper limit 2.8973
    T = panda.fk(q0)
    rec = dlsik.track(panda, dlsik.Trajectory.line(T, T, duration=1.0), q0, tasks=[tasks.JointLimitDistance(gain=20.0)])
    mid = 0.5 * (panda.lower + panda.upper)
    half = 0.5 * (panda.upper - panda.lower)
    H = lambda q: 0.5 * np.sum(((q - mid) / half) ** 2)  # noqa: E731
    assert H(rec.q[-1]) < H(rec.q[0]) - 1e-3
    assert rec.position_error_norm.max() < 1e-5  # null-space motion at first order; CLIK removes the rest


def test_custom_task_holds_an_elbow_point(panda: dlsik.Robot) -> None:
    upper_arm = dlsik.Robot(panda.joints[:4], base=panda.base)  # the chain up to the elbow (joint 4)

    def elbow_jacobian(q: np.ndarray) -> np.ndarray:
        return np.hstack([upper_arm.jacobian(q[:4])[:3], np.zeros((3, 3))])

    elbow = lambda q: upper_arm.fk(q[:4])[:3, 3]  # noqa: E731
    hold = tasks.Custom(elbow_jacobian, np.zeros(3))
    T = panda.fk(PANDA_Q0)
    traj = dlsik.Trajectory.line(T, shifted(T, np.array([0.0, 0.03, 0.0])), duration=0.5)
    pull = tasks.Posture(q_rest=np.zeros(7), gain=5.0)
    free = dlsik.track(panda, traj, PANDA_Q0, tasks=[pull])
    held = dlsik.track(panda, traj, PANDA_Q0, tasks=[hold, pull])
    drift = lambda rec: np.linalg.norm(elbow(rec.q[-1]) - elbow(rec.q[0]))  # noqa: E731
    assert drift(held) < 0.5 * drift(free)
    assert held.position_error_norm.max() < 1e-4


def test_algorithmic_singularity_is_damped(panda: dlsik.Robot) -> None:
    """A level almost in conflict with the main task gets damped: its speeds stay bounded."""
    J = panda.jacobian(PANDA_Q0)
    conflict = tasks.Custom(J[:1] + 1e-6, np.array([1.0]), damping=SigmaBand(eps=0.04, lam_max=0.04))
    clik = dlsik.Clik(panda, limits=None, tasks=[conflict])
    s = clik.step(PANDA_Q0, panda.fk(PANDA_Q0), np.zeros(6))
    assert s.lam2_levels[1] == pytest.approx(0.04**2, rel=1e-6) and s.sigma_levels[1] < 1e-4
    assert np.linalg.norm(s.dq) <= 1.0 / (2 * 0.04) + 1e-9


def test_recording_carries_scale_saturation_and_damping(panda: dlsik.Robot, tmp_path) -> None:  # noqa: ANN001
    T0 = panda.fk(PANDA_Q0)
    traj = dlsik.Trajectory.line(T0, shifted(T0, np.array([0.4, -0.3, -0.3])), duration=0.2)
    rec = dlsik.track(panda, traj, PANDA_Q0, tasks=[tasks.Posture()])
    N = len(rec)
    assert rec.task_scale.shape == (N,) and rec.saturated.shape == (N, 7) and rec.lam2_levels.shape == (N, 2)
    assert rec.level_scale.shape == (N, 2) and rec.limit_conflict.shape == (N, 7)
    assert rec.task_scale.min() < 1.0 and rec.saturated.any()
    back = dlsik.Recording.load(rec.save(tmp_path / "servo"))
    np.testing.assert_array_equal(back.saturated, rec.saturated)
    np.testing.assert_array_equal(back.lam2_levels, rec.lam2_levels)


def _fd(f, q: np.ndarray, h: float = 1e-6) -> np.ndarray:  # noqa: ANN001
    return np.array([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(q.size)])


@pytest.mark.parametrize("name", ["panda", "irb2000", "prismatic"])
def test_the_servo_steps_own_gradients_match_finite_differences(name: str) -> None:
    robot = _prismatic_arm() if name == "prismatic" else dlsik.load_robot(name)
    p = min(6, robot.dof)
    smin = lambda x: float(np.linalg.svd(robot.jacobian(x), compute_uv=False)[p - 1])  # noqa: E731
    w = lambda x: float(np.prod(np.linalg.svd(robot.jacobian(x), compute_uv=False)[:p]))  # noqa: E731
    rng = np.random.default_rng(5)
    for _ in range(3):
        q = rng.uniform(-1.2, 1.2, robot.dof)
        np.testing.assert_allclose(tasks.measure_gradient(robot, q), _fd(smin, q), atol=1e-7)
        np.testing.assert_allclose(tasks.measure_gradient(robot, q, "manipulability"), _fd(w, q), atol=1e-7)


def test_weighted_inverse_in_the_servo_step(panda: dlsik.Robot) -> None:
    """Task and joint weights work as in the plain step where no limit is active; a frozen joint stays."""
    def inv() -> DampedInverse:
        return DampedInverse(SigmaBand(0.04, 0.04), ExactSVD(), weights=[1, 1, 1, 0.5, 0.5, 0.5],
                             joint_weights=[1, 2, 1, 1, 0, 1, 1])

    T = shifted(panda.fk(PANDA_Q0), np.array([1e-4, -2e-4, 1e-4]))
    plain = dlsik.Clik(panda, inverse=inv(), limits=None).step(PANDA_Q0, T, np.zeros(6))
    servo = dlsik.Clik(panda, inverse=inv()).step(PANDA_Q0, T, np.zeros(6))
    assert servo.task_scale == 1.0 and servo.dq[4] == 0.0
    np.testing.assert_allclose(servo.dq, plain.dq, atol=1e-9)


def test_position_only_weights_leave_the_orientation_to_lower_levels(panda: dlsik.Robot) -> None:
    T = panda.fk(PANDA_Q0)
    rest = PANDA_Q0 + 0.2
    traj = dlsik.Trajectory.line(T, T, duration=0.5)
    pull = [tasks.Posture(q_rest=rest, gain=5.0)]
    pose = dlsik.track(panda, traj, PANDA_Q0, tasks=pull)
    position = dlsik.track(panda, traj, PANDA_Q0, inverse=DampedInverse(weights=[1, 1, 1, 0, 0, 0]), tasks=pull)
    assert position.position_error_norm.max() < 1e-5  # the position holds
    assert position.rotation_error.max() > 1e-3  # the orientation is free ...
    # ... and the posture uses the 4-dimensional null space instead of the 1-dimensional one
    assert np.linalg.norm(position.q[-1] - rest) < np.linalg.norm(pose.q[-1] - rest) - 0.05
    assert not position.speed_limits.exceeded and not position.position_limits.exceeded


def test_custom_task_gain_scales_its_velocity(panda: dlsik.Robot) -> None:
    J = np.zeros((1, 7))
    J[0, 6] = 1.0  # the last joint alone, free of the frame task only through the null space
    T = panda.fk(PANDA_Q0)
    one = dlsik.Clik(panda, limits=None, tasks=[tasks.Custom(J, np.array([0.1]))]).step(PANDA_Q0, T, np.zeros(6))
    two = dlsik.Clik(panda, limits=None, tasks=[tasks.Custom(J, np.array([0.1]), gain=2.0)]).step(PANDA_Q0, T,
                                                                                                np.zeros(6))
    assert np.linalg.norm(one.dq) > 1e-3
    np.testing.assert_allclose(two.dq, 2.0 * one.dq, atol=1e-12)
