"""Properties of the servo step over random arms, targets and limits (hypothesis, seeded)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import tasks
from dlsik.damping import SigmaBand
from dlsik.inverse import DampedInverse
from dlsik.singular import ExactSVD

TOL = 1e-9
SETTINGS = settings(max_examples=25, deadline=None, derandomize=True)


def _arm(rng: np.random.Generator, n: int) -> dlsik.Robot:
    rows = [(rng.uniform(0.0, 0.4), rng.choice([-np.pi / 2, 0.0, np.pi / 2]), rng.uniform(0.0, 0.4), 0.0)
            for _ in range(n)]
    return dlsik.Robot.from_dh(rows)


def _case(seed: int, n: int) -> tuple[dlsik.Robot, np.ndarray, dlsik.JointLimits, np.ndarray]:
    rng = np.random.default_rng(seed)
    robot = _arm(rng, n)
    q0 = rng.uniform(-1.5, 1.5, n)
    width = rng.uniform(0.05, 1.0, n)
    lower = q0 - width * rng.uniform(0.0, 1.0, n)
    upper = q0 + width * rng.uniform(0.0, 1.0, n)
    lim = dlsik.JointLimits(lower, upper, rng.uniform(0.2, 3.0, n))
    return robot, q0, lim, rng.normal(size=3) * rng.uniform(0.0, 0.5)


def _stack(n: int) -> list[tasks.Task]:
    return [tasks.SingularityAvoidance(), tasks.Posture(q_rest=np.zeros(n), gain=3.0)]


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.sampled_from([6, 7]), with_tasks=st.booleans())
def test_no_limit_is_ever_exceeded(seed: int, n: int, with_tasks: bool) -> None:
    robot, q0, lim, dp = _case(seed, n)
    T = robot.fk(q0)
    T[:3, 3] += dp
    clik = dlsik.Clik(robot, limits=lim, tasks=_stack(n) if with_tasks else ())
    q = q0.copy()
    twist = np.r_[np.random.default_rng(seed).normal(size=6)]
    for _ in range(40):
        s = clik.step(q, T, twist)
        assert np.all(np.abs(s.dq) <= lim.velocity + TOL)
        q = q + clik.dt * s.dq
        assert np.all(q >= lim.lower - TOL) and np.all(q <= lim.upper + TOL)


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.sampled_from([6, 7]))
def test_inactive_limits_outside_the_band_give_the_plain_task_velocity(seed: int, n: int) -> None:
    robot, q0, _, dp = _case(seed, n)
    T = robot.fk(q0)
    T[:3, 3] += 1e-3 * dp
    wide = dlsik.JointLimits(q0 - 10.0, q0 + 10.0, np.full(n, 1e3))
    servo = dlsik.Clik(robot, limits=wide, tasks=_stack(n)).step(q0, T, np.zeros(6))
    plain = dlsik.Clik(robot, limits=None).step(q0, T, np.zeros(6))
    sigma = np.linalg.svd(robot.jacobian(q0), compute_uv=False)[-1]
    if servo.saturated.any() or servo.task_scale < 1.0 or sigma < 0.05:
        return  # a limit is active or sigma_min is in (or near) the band: not this property's case
    J = robot.jacobian(q0)
    np.testing.assert_allclose(J @ servo.dq, J @ plain.dq, atol=1e-9)


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.sampled_from([6, 7]), eps=st.floats(0.01, 0.5))
def test_lower_levels_never_change_the_main_task_beyond_its_damping(seed: int, n: int, eps: float) -> None:
    robot, q0, _, dp = _case(seed, n)
    T = robot.fk(q0)
    T[:3, 3] += 0.01 * dp

    def inv() -> DampedInverse:
        return DampedInverse(SigmaBand(eps=eps, lam_max=0.05), ExactSVD())

    stack = _stack(n) + [tasks.Custom(np.random.default_rng(seed).normal(size=(2, n)), np.ones(2))]
    servo = dlsik.Clik(robot, inverse=inv(), limits=None, tasks=stack).step(q0, T, np.zeros(6))
    plain = dlsik.Clik(robot, inverse=inv(), limits=None).step(q0, T, np.zeros(6))
    J = robot.jacobian(q0)
    scale = max(1.0, float(np.abs(J @ plain.dq).max()))
    np.testing.assert_allclose(J @ servo.dq, J @ plain.dq, atol=1e-9 * scale)


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.sampled_from([6, 7]))
def test_acceleration_limits_and_margin_hold_whatever_the_target(seed: int, n: int) -> None:
    robot, q0, lim, dp = _case(seed, n)
    rng = np.random.default_rng(seed + 1)
    margin = 0.2 * float(np.min(lim.upper - lim.lower))
    q0 = np.clip(q0, lim.lower + margin, lim.upper - margin)
    acc = rng.uniform(5.0, 50.0, n)
    lim = dlsik.JointLimits(lim.lower, lim.upper, lim.velocity, acceleration=acc, margin=margin)
    T = robot.fk(q0)
    T[:3, 3] += dp
    clik = dlsik.Clik(robot, limits=lim, tasks=[tasks.Posture(q_rest=np.zeros(n), gain=3.0)])
    q, prev = q0.copy(), np.zeros(n)
    for _ in range(40):
        s = clik.step(q, T, np.zeros(6))
        assert np.all(np.abs(s.dq) <= lim.velocity + TOL)
        if not s.limit_conflict.any():
            assert np.all(np.abs(s.dq - prev) <= acc * clik.dt + TOL)
        prev = s.dq
        q = q + clik.dt * s.dq
        assert np.all(q >= lim.lower + margin - TOL) and np.all(q <= lim.upper - margin + TOL)


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.sampled_from([6, 7]))
def test_a_start_outside_comes_back_at_the_speed_limit(seed: int, n: int) -> None:
    robot, q0, lim, dp = _case(seed, n)
    rng = np.random.default_rng(seed + 2)
    j = int(rng.integers(n))
    q = q0.copy()
    q[j] = lim.upper[j] + rng.uniform(0.01, 0.3)
    clik = dlsik.Clik(robot, limits=lim)
    T = robot.fk(q0)
    for _ in range(int((q[j] - lim.upper[j]) / (lim.velocity[j] * clik.dt)) + 3):
        s = clik.step(q, T, np.zeros(6))
        assert np.all(np.abs(s.dq) <= lim.velocity + TOL)
        outside = q[j] > lim.upper[j] + lim.velocity[j] * clik.dt
        if outside:  # more than one sample's travel out: exactly back at the speed limit
            assert s.limit_conflict[j] and s.dq[j] == -lim.velocity[j]
        q_next = q + clik.dt * s.dq
        assert q_next[j] <= max(q[j], lim.upper[j]) + TOL  # never further out
        q = q_next
        if q[j] <= lim.upper[j]:
            break
    assert q[j] <= lim.upper[j] + TOL


@SETTINGS
@pytest.mark.filterwarnings("ignore::dlsik.errors.ReducedTaskWarning")  # n = 5: a position-only frame task
@given(seed=st.integers(0, 2**31), n=st.sampled_from([5, 6, 7, 8]), picks=st.lists(st.integers(0, 3), max_size=3))
def test_any_task_stack_stays_finite_and_within_limits(seed: int, n: int, picks: list[int]) -> None:
    robot, q0, lim, dp = _case(seed, n)
    rng = np.random.default_rng(seed + 3)
    menu = [lambda: tasks.Posture(q_rest=rng.uniform(-1, 1, n), gain=rng.uniform(0, 10)),
            lambda: tasks.JointLimitDistance(gain=rng.uniform(0, 10)),
            lambda: tasks.Custom(rng.normal(size=(int(rng.integers(1, 4)), n)), rng.normal(size=1).repeat(1)),
            lambda: tasks.Posture(weights=rng.uniform(0, 1, n) + 0.1)]
    stack = []
    for p in picks:
        t = menu[p]()
        if isinstance(t, tasks.Custom):  # a matching velocity for the drawn rows
            t = tasks.Custom(t.jacobian, rng.normal(size=np.shape(t.jacobian)[0]))
        stack.append(t)
    stack.insert(int(rng.integers(len(stack) + 1)), tasks.SingularityAvoidance(gain=rng.uniform(0, 50)))
    T = robot.fk(q0)
    T[:3, 3] += dp
    clik = dlsik.Clik(robot, limits=lim, tasks=stack)
    q = q0.copy()
    for _ in range(30):
        s = clik.step(q, T, np.zeros(6))
        assert np.all(np.isfinite(s.dq)) and np.all(np.isfinite(s.lam2_levels))
        assert np.all(np.abs(s.dq) <= lim.velocity + TOL)
        q = q + clik.dt * s.dq
        assert np.all(q >= lim.lower - TOL) and np.all(q <= lim.upper + TOL)
