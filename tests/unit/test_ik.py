"""solve_ik: every answer checked by FK, limits, wrapping, reasons, seeds and budgets."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import dlsik
from dlsik import Joint, Robot, solve_ik
from dlsik.ik import _kernels as K
from dlsik.spatial import rotation_angle

POS_TOL, ROT_TOL = 1e-5, 1e-4
POSITION_ONLY = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])


def five_dof() -> Robot:
    """A 5-joint arm (the PUMA 560 without its last joint): position-only goals."""
    puma = dlsik.load_robot("puma560")
    j = puma.joints[:5]
    return Robot(j, base=puma.base, name="puma5")


def continuous_arm() -> Robot:
    """Three continuous joints (no limits): answers must be wrapped to (-pi, pi]."""
    def origin(x: float) -> np.ndarray:
        T = np.eye(4)
        T[0, 3] = x
        return T

    joints = [
        Joint("a", "continuous", axis=np.array([0.0, 0.0, 1.0])),
        Joint("b", "continuous", origin=origin(0.4), axis=np.array([0.0, 1.0, 0.0])),
        Joint("c", "continuous", origin=origin(0.3), axis=np.array([0.0, 1.0, 0.0])),
    ]
    return Robot(joints, tool=origin(0.2), name="continuous3")


def errors(robot: Robot, q: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    T = robot.fk(q)
    return float(np.linalg.norm(T[:3, 3] - target[:3, 3])), rotation_angle(T, target)


def assert_answer_is_honest(robot: Robot, res: dlsik.IKResult, target: np.ndarray, weights: np.ndarray | None = None) -> None:
    """The flag, the errors and the limits of a result agree with the FK of its q."""
    assert res.q.shape == (robot.dof,)
    assert np.all(np.isfinite(res.q))
    assert robot.within_limits(res.q)
    pe, re = errors(robot, res.q, target)
    if weights is None:
        assert res.position_error == pytest.approx(pe, abs=1e-12)
        assert res.rotation_error == pytest.approx(re, abs=1e-9)
    else:
        assert res.position_error == pytest.approx(pe, abs=1e-12)
    if res.success:
        assert res.reason == "converged"
        assert pe <= POS_TOL
        if weights is None:
            assert re <= ROT_TOL
    else:
        assert res.reason != "converged"


@pytest.mark.parametrize("name", ["ur5", "panda", "irb2000", "irb140", "puma560"])
def test_reachable_targets_are_solved_and_checked_by_fk(name: str) -> None:
    robot = dlsik.load_robot(name)
    Q = robot.random_configurations(25, seed=3)
    for target in robot.fk(Q):
        res = solve_ik(robot, target, timeout=None)
        assert res.success, (name, res)
        assert_answer_is_honest(robot, res, target)


def test_position_only_goals_on_a_five_joint_arm() -> None:
    robot = five_dof()
    Q = robot.random_configurations(25, seed=4)
    for target in robot.fk(Q):
        target = target.copy()
        target[:3, :3] = np.eye(3)  # an orientation the arm cannot have: ignored by the weights
        res = solve_ik(robot, target, weights=POSITION_ONLY, timeout=None)
        assert res.success
        assert res.rotation_error == 0.0  # no rotation axis is weighted
        assert_answer_is_honest(robot, res, target, POSITION_ONLY)


def test_full_pose_goals_reachable_by_a_five_joint_arm() -> None:
    robot = five_dof()
    full = np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])  # asked for: the default on 5 joints is the position
    for target in robot.fk(robot.random_configurations(10, seed=5)):
        res = solve_ik(robot, target, timeout=None, weights=full)
        assert res.success
        assert_answer_is_honest(robot, res, target)


def test_success_is_never_claimed_on_a_tight_budget() -> None:
    robot = dlsik.load_robot("panda")
    for target in robot.fk(robot.random_configurations(30, seed=6)):
        res = solve_ik(robot, target, max_iterations=3, timeout=None)
        assert res.iterations <= 3
        assert_answer_is_honest(robot, res, target)
        if not res.success:
            assert res.reason == "max_iterations"


def test_tolerances_are_respected() -> None:
    robot = dlsik.load_robot("ur5")
    target = robot.fk(robot.random_configurations(1, seed=7)[0])
    loose = solve_ik(robot, target, pos_tol=1e-2, rot_tol=1e-1, timeout=None)
    tight = solve_ik(robot, target, pos_tol=1e-10, rot_tol=1e-10, timeout=None)
    assert loose.success and loose.iterations <= tight.iterations
    assert tight.success and tight.position_error <= 1e-10 and tight.rotation_error <= 1e-10


def test_start_at_the_answer_takes_one_iteration() -> None:
    robot = dlsik.load_robot("irb2000")
    q = np.array([0.2, 0.3, 0.1, 0.4, 0.5, 0.1])
    res = solve_ik(robot, robot.fk(q), q)
    assert res.success and res.iterations == 1 and res.restarts == 0
    np.testing.assert_array_equal(res.q, q)


def test_q0_outside_the_limits_is_clamped() -> None:
    robot = dlsik.load_robot("irb2000")
    q0 = robot.upper + 1.0
    res = solve_ik(robot, robot.fk(robot.upper), q0)
    assert res.success and robot.within_limits(res.q)


def test_continuous_joints_are_wrapped() -> None:
    robot = continuous_arm()
    q_true = np.array([3.0, -2.9, 3.1])
    target = robot.fk(q_true)
    for seed in range(5):
        res = solve_ik(robot, target, q0=q_true + 2 * math.pi * np.array([3, -2, 5]), seed=seed,
                       weights=POSITION_ONLY, timeout=None)
        assert res.success
        assert np.all(res.q > -math.pi) and np.all(res.q <= math.pi)


def test_unreachable_target_beyond_reach_fails_at_once() -> None:
    robot = dlsik.load_robot("ur5")
    target = np.eye(4)
    target[:3, 3] = (5.0, 0.0, 0.0)
    res = solve_ik(robot, target)
    assert not res.success and res.reason == "unreachable" and res.iterations == 0
    assert_answer_is_honest(robot, res, target)


def test_unreachable_target_within_reach_fails_by_timeout() -> None:
    robot = dlsik.load_robot("panda")
    target = robot.fk(robot.mid_configuration())
    target[:3, 3] = (0.0, 0.0, -0.5)  # below the base, inside the reach ball
    solve_ik(robot, target, timeout=1e-3)  # compile outside the measurement
    res = solve_ik(robot, target, timeout=0.02, restarts=10**9, max_iterations=10**9)
    assert not res.success and res.reason == "timeout"
    assert res.elapsed < 0.2  # generous: 10x the timeout
    assert_answer_is_honest(robot, res, target)


def test_restart_budget_ends_a_failing_solve() -> None:
    robot = dlsik.load_robot("panda")
    target = robot.fk(robot.mid_configuration())
    target[:3, 3] = (0.0, 0.0, -0.5)
    res = solve_ik(robot, target, restarts=5, timeout=None)
    assert not res.success and res.reason == "max_restarts" and res.restarts == 5


def test_a_seed_reproduces_the_answer() -> None:
    robot = dlsik.load_robot("panda")
    targets = robot.fk(robot.random_configurations(10, seed=8))
    for target in targets:
        a = solve_ik(robot, target, seed=11, timeout=None)
        b = solve_ik(robot, target, seed=11, timeout=None)
        np.testing.assert_array_equal(a.q, b.q)
        assert (a.iterations, a.restarts) == (b.iterations, b.restarts)


def test_restart_configurations_depend_on_seed_and_attempt_only() -> None:
    robot = dlsik.load_robot("ur5")
    lo, hi = robot.lower, robot.upper
    draws = {}
    for seed in (0, 1):
        for attempt in (1, 2):
            q = np.empty(robot.dof)
            K.start_configuration(seed, attempt, lo, hi, q)
            assert np.all((q >= lo) & (q <= hi))
            again = np.empty(robot.dof)
            K.start_configuration(seed, attempt, lo, hi, again)
            np.testing.assert_array_equal(q, again)
            draws[seed, attempt] = q
    assert len({tuple(v) for v in draws.values()}) == 4


def test_result_is_frozen() -> None:
    robot = dlsik.load_robot("ur5")
    res = solve_ik(robot, robot.fk(robot.random_configurations(1, seed=9)[0]))
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.success = False  # type: ignore[misc]
    assert isinstance(res.elapsed, float) and res.elapsed > 0.0


def test_read_only_inputs_are_accepted() -> None:
    robot = dlsik.load_robot("ur5")
    target = robot.fk(robot.random_configurations(1, seed=10)[0])
    weights = np.array([1.0, 1.0, 1.0, 0.5, 0.5, 0.5])
    q0 = robot.mid_configuration()
    expected = solve_ik(robot, target, q0, weights=weights, timeout=None)
    for a in (target, weights, q0):
        a.setflags(write=False)
    res = solve_ik(robot, target, q0, weights=weights, timeout=None)
    np.testing.assert_array_equal(res.q, expected.q)
    batch = dlsik.solve_ik_batch(robot, target[None].copy(), weights=weights)
    np.testing.assert_array_equal(batch.q[0], expected.q)


def test_many_short_lived_robots_do_not_share_cached_parameters() -> None:
    # robots dropped after use free their ids for reuse; a stale cache entry keyed by id
    # would carry another robot's reach and report a reachable target "unreachable"
    for k in range(80):
        scale = 1.0 + 0.5 * (k % 7)
        rows = [(0.0, -math.pi / 2, 0.5 * scale, 0.0), (0.6 * scale, 0.0, 0.0, 0.0), (0.5 * scale, 0.0, 0.0, 0.0)]
        robot = dlsik.Robot.from_dh(rows, lower=[-3, -3, -3], upper=[3, 3, 3])
        target = robot.fk(np.array([0.3, -0.4, 0.8]))
        res = dlsik.solve_ik(robot, target, weights=(1, 1, 1, 0, 0, 0), timeout=None, seed=k)
        assert res.success, (k, res.reason)
        del robot, res
