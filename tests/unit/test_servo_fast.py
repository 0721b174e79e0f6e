"""The chain servo step's per-cycle path (the native built-in of ``dlsik.clik._native_step``,
the result's error and solve made on first read) against the Python path (the validating
branch, taken for arguments of another layout, and the step's entry point), and the Posture
level's sparse rows against the same rows as a dense Custom level."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik import tasks
from dlsik.errors import InputError, NonFiniteError, ShapeError
from servo_arms import PANDA_Q0

DT = 1e-3


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def _strided(a: np.ndarray) -> np.ndarray:
    """The same values in a non-contiguous array: the per-cycle path hands it to the validating one."""
    out = np.zeros((*a.shape[:-1], 2 * a.shape[-1]))
    out[..., ::2] = a
    return out[..., ::2]


def _goal(robot: dlsik.Robot, q0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    T = robot.fk(q0)
    T[:3, 3] += (0.25, -0.2, -0.15)  # far: joints saturate, the damping and the posture act
    return T, np.array([0.05, -0.04, -0.03, 0.0, 0.1, 0.0])


@pytest.mark.parametrize("stack", [(), (tasks.Posture(),), (tasks.JointLimitDistance(), tasks.Posture()),
                                   (tasks.SingularityAvoidance(), tasks.Posture(q_rest=np.zeros(7)))])
def test_the_per_cycle_path_equals_the_validating_path(panda: dlsik.Robot, stack: tuple) -> None:
    T, twist = _goal(panda, PANDA_Q0)
    fast = dlsik.Clik(panda, gain=100.0, tasks=stack)
    slow = dlsik.Clik(panda, gain=100.0, tasks=stack)
    slow._native = None  # the Python path: its validating branch (strided arguments), the step's entry point
    q = PANDA_Q0.copy()
    saturated = 0
    for _ in range(60):
        a = fast.step(q, T, twist)
        b = slow.step(_strided(q), _strided(T), _strided(twist))
        assert callable(fast._native) and slow._native is None  # the two paths were taken
        np.testing.assert_allclose(a.raw, b.raw, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(a.dq, b.dq, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(a.error, b.error, rtol=1e-12, atol=1e-12)
        assert a.lam2 == pytest.approx(b.lam2, rel=1e-12, abs=1e-15)
        assert a.sigma_min_est == pytest.approx(b.sigma_min_est, rel=1e-12)
        np.testing.assert_allclose(a.solve.dq, a.dq, rtol=0, atol=0)
        saturated += int(a.saturated.any())
        q = q + DT * a.dq
    assert saturated > 5


def test_the_per_cycle_path_refuses_bad_input_as_the_validating_path(panda: dlsik.Robot) -> None:
    clik = dlsik.Clik(panda, tasks=[tasks.Posture()])
    T, twist = _goal(panda, PANDA_Q0)
    bad_q = PANDA_Q0.copy()
    bad_q[2] = np.nan
    with pytest.raises(NonFiniteError, match=r"q: expected finite joint positions"):
        clik.step(bad_q, T, twist)
    with pytest.raises(ShapeError, match=r"q"):
        clik.step(PANDA_Q0[:6].copy(), T, twist)
    with pytest.raises(ShapeError, match=r"pose_des"):
        clik.step(PANDA_Q0, T[:3].copy(), twist)
    with pytest.raises(InputError, match=r"pose_des: expected a homogeneous transform"):
        clik.step(PANDA_Q0, 2.0 * T, twist)
    bad_twist = twist.copy()
    bad_twist[0] = np.inf
    with pytest.raises(NonFiniteError, match=r"twist_des: expected finite values"):
        clik.step(PANDA_Q0, T, bad_twist)
    ok = clik.step(PANDA_Q0, T, twist)  # the state is unharmed, the step as a fresh controller's
    ref = dlsik.Clik(panda, tasks=[tasks.Posture()]).step(PANDA_Q0, T, twist)
    np.testing.assert_array_equal(ok.raw, ref.raw)


def test_read_only_and_integer_arguments_step_the_same(panda: dlsik.Robot) -> None:
    T, twist = _goal(panda, PANDA_Q0)
    ref = dlsik.Clik(panda, tasks=[tasks.Posture()]).step(PANDA_Q0, T, twist)
    clik = dlsik.Clik(panda, tasks=[tasks.Posture()])
    frozen = [a.copy() for a in (PANDA_Q0, T, twist)]
    for a in frozen:
        a.flags.writeable = False
    s = clik.step(*frozen)
    np.testing.assert_array_equal(s.raw, ref.raw)
    ints = dlsik.Clik(panda, tasks=[tasks.Posture()]).step(PANDA_Q0, T, twist.astype(np.int32))
    floats = dlsik.Clik(panda, tasks=[tasks.Posture()]).step(PANDA_Q0, T, twist.astype(np.int32).astype(float))
    np.testing.assert_array_equal(ints.raw, floats.raw)


def test_the_result_does_not_change_with_the_next_step(panda: dlsik.Robot) -> None:
    T, twist = _goal(panda, PANDA_Q0)
    clik = dlsik.Clik(panda, tasks=[tasks.Posture()])
    a = clik.step(PANDA_Q0, T, twist)
    raw = a.raw.copy()
    clik.step(PANDA_Q0 + 0.01, T, twist)
    np.testing.assert_array_equal(a.raw, raw)
    np.testing.assert_array_equal(a.error, raw[7:13])  # made on first read, after the next step


def test_a_posture_level_steps_as_the_custom_level_of_its_rows(panda: dlsik.Robot) -> None:
    """A Posture level's rows (one non-zero entry each: formed sparse) give the step of the same
    dense rows as a Custom level, saturated joints included."""
    T, twist = _goal(panda, PANDA_Q0)
    w = np.array([1.0, 0.5, 2.0, 1.0, 0.0, 1.5, 1.0])
    rest = np.zeros(7)
    q = PANDA_Q0.copy()
    saturated = 0
    for _ in range(3):
        a = dlsik.Clik(panda, gain=100.0, tasks=[tasks.Posture(q_rest=rest, gain=5.0, weights=w)]).step(q, T, twist)
        on = w > 0.0  # the posture's rows: its weighted joints
        custom = tasks.Custom(np.diag(w)[on], (w * (rest - q))[on], gain=5.0)
        b = dlsik.Clik(panda, gain=100.0, tasks=[custom]).step(q, T, twist)
        np.testing.assert_allclose(a.dq, b.dq, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.lam2_levels, b.lam2_levels, rtol=1e-12, atol=1e-15)
        assert a.level_scale[1] == pytest.approx(b.level_scale[1], abs=1e-12)
        saturated += int(a.saturated.any())
        q = q + 0.02 * a.dq
    assert saturated > 0
