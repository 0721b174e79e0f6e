"""Constraint rows lo <= C dq <= hi beyond the joint bounds in the servo step's SNS (clik/_rows.py):
held exactly when critical, the main task kept along its own direction, nothing changed when no
row is critical."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik.clik.servo import Servo
from dlsik.errors import InputError, ShapeError

PANDA_Q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])


def _clik(rows: int, tasks: tuple = ()) -> dlsik.Clik:
    robot = dlsik.load_robot("panda")
    clik = dlsik.Clik(robot, tasks=tasks)
    clik._servo = Servo(robot, clik.inverse, clik.limits, clik.tasks, clik.dt, rows=rows)
    return clik


def _target(clik: dlsik.Clik, dp: np.ndarray) -> np.ndarray:
    T = clik.robot.fk(PANDA_Q0)
    T[:3, 3] += dp
    return T


def test_rows_that_are_never_critical_change_nothing() -> None:
    plain, rowed = _clik(0), _clik(3)
    C = np.random.default_rng(0).normal(size=(3, 7))
    rowed._servo.set_rows(C, np.full(3, -1e6), np.full(3, 1e6))
    T = _target(plain, np.array([0.01, -0.02, 0.01]))
    twist = np.array([0.05, 0.0, -0.02, 0.0, 0.1, 0.0])
    a = plain.step(PANDA_Q0, T, twist).dq
    b = rowed.step(PANDA_Q0, T, twist).dq
    assert np.array_equal(a, b)
    assert not rowed._servo.row_flags().any()


def test_a_critical_row_is_held_and_the_main_task_kept_in_the_null_space() -> None:
    clik = _clik(1)
    T = _target(clik, np.zeros(3))
    twist = np.array([0.05, 0.0, -0.02, 0.0, 0.0, 0.0])
    free = clik.step(PANDA_Q0, T, twist).dq
    c = np.random.default_rng(1).normal(size=7)
    lo = c @ free + 0.05  # the unconstrained step passes this bound
    clik.reset()
    clik._servo.set_rows(c[None, :], np.array([lo]), np.array([np.inf]))
    step = clik.step(PANDA_Q0, T, twist)
    assert c @ step.dq >= lo - 1e-12
    assert clik._servo.row_flags().tolist() == [1.0]
    J = clik.robot.jacobian(PANDA_Q0)
    # one row, one redundant joint: the task is met in full (no damping at this sigma_min)
    np.testing.assert_allclose(J @ step.dq, twist, atol=1e-9)


def test_two_rows_and_joint_bounds_hold_together_and_the_task_is_only_scaled() -> None:
    clik = _clik(2)
    T = _target(clik, np.zeros(3))
    twist = np.array([0.4, 0.3, -0.2, 0.0, 0.3, 0.0])
    free = clik.step(PANDA_Q0, T, twist).dq
    rng = np.random.default_rng(2)
    C = rng.normal(size=(2, 7))
    clik.reset()
    clik._servo.set_rows(C, C @ free + 0.2, np.full(2, np.inf))
    step = clik.step(PANDA_Q0, T, twist)
    assert np.all(C @ step.dq >= C @ free + 0.2 - 1e-12)
    lim = clik.limits
    assert np.all(np.abs(step.dq) <= lim.velocity + 1e-12)
    J = clik.robot.jacobian(PANDA_Q0)
    got = J @ step.dq
    s = float(got @ twist / (twist @ twist))
    assert 0.0 <= s <= 1.0 + 1e-12
    np.testing.assert_allclose(got, s * twist, atol=1e-9)  # scaled along its own direction, not turned


def test_rows_bound_the_lower_levels_too() -> None:
    clik = _clik(1, tasks=(dlsik.tasks.Posture(q_rest=PANDA_Q0 + 0.5, gain=50.0),))
    T = _target(clik, np.zeros(3))
    twist = np.zeros(6)
    free = clik.step(PANDA_Q0, T, twist).dq
    c = free / np.linalg.norm(free)
    clik.reset()
    clik._servo.set_rows(c[None, :], np.array([-np.inf]), np.array([0.5 * (c @ free)]))
    step = clik.step(PANDA_Q0, T, twist)
    assert c @ step.dq <= 0.5 * (c @ free) + 1e-12


def test_more_rows_than_the_capacity_are_refused() -> None:
    clik = _clik(1)
    with pytest.raises(ShapeError, match="at most 1 constraint rows, got 2"):
        clik._servo.set_rows(np.zeros((2, 7)), np.zeros(2), np.zeros(2))


def test_rows_with_a_weighted_inverse_are_refused() -> None:
    robot = dlsik.load_robot("panda")
    inv = dlsik.DampedInverse(weights=[1, 1, 1, 0.5, 0.5, 0.5])
    with pytest.raises(InputError, match="unweighted DampedInverse"):
        Servo(robot, inv, dlsik.JointLimits.from_robot(robot), (), 1e-3, rows=2)


def test_one_held_row_projection_has_the_bits_of_the_general_one() -> None:
    """project_rows' shortcut for one held row (_project_one) against the eigen-decomposition path
    (_project_many) on random rows, masks and particular solutions: the same A, dq_S and rank."""
    from dlsik.clik import _rows
    from dlsik.clik._layout import RowBlocks

    rng = np.random.default_rng(7)
    n, m0, R = 7, 6, 4
    for trial in range(200):
        def blocks() -> RowBlocks:
            a = max(R, n)
            return RowBlocks(C, np.zeros(R), np.zeros(R), np.zeros((a, n)), np.zeros((a, a)), np.zeros((a, a)),
                             np.zeros((a, a)), np.zeros((m0, a)), np.zeros((a, n)), np.zeros(a), np.zeros(a),
                             np.zeros(a), dval.copy(), act.copy(), np.zeros(n))
        C = rng.normal(size=(R, n)) * 10.0 ** rng.uniform(-3, 3)
        if trial % 5 == 0:
            C[:, rng.integers(n)] = 0.0
        if trial % 17 == 0:
            C[:] = 0.0  # a row of rank 0 on the free joints
        free = (rng.random(n) > 0.2).astype(float)
        act = np.full(R, -1.0)
        act[0] = rng.integers(R)
        dval = rng.normal(size=max(R, n))
        J = rng.normal(size=(m0, n))
        dqn = rng.normal(size=n) * (1.0 - free)
        out = []
        for one in (True, False):
            rb = blocks()
            A = J * free
            dqs = np.zeros(n)
            if one:
                rank = _rows._project_one(J, free, dqn, rb, n, A, dqs)
            else:
                rank = _rows._project_many(J, free, dqn, rb, 1, n, A, dqs)
            out.append((rank, A, dqs))
        assert out[0][0] == out[1][0]
        assert np.array_equal(out[0][1], out[1][1]) and np.array_equal(out[0][2], out[1][2]), trial
