"""Fuzz the servo step: random arms (DH rows of random geometry, revolute and prismatic joints)
with finite, zero-width, half-open and unbounded limits, with and without speed and
acceleration limits and a margin, and lower levels of any shape (Custom tasks of m = 1 .. 3n
rows, postures, joint-limit distance, singularity avoidance). Every step either raises from the
DlsikError tree or gives a finite command that passes no limit by more than 1e-9: positions
(for joints that start inside), speeds, accelerations (unless the step reports the conflict),
and a zero-width joint that starts at its position never moves.

Deterministic in CI (``derandomize=True``, few examples; marked ``boundscheck``: also run with
numba's bounds checking on, tests/unit/test_boundscheck.py). ``DLSIK_FUZZ=long`` (``make
fuzz``) runs many more examples with fresh random seeds.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import DlsikError, tasks
from dlsik.damping import Constant, SigmaBand, VelocityBound

pytestmark = pytest.mark.boundscheck

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(
    max_examples=2000 if LONG else 12,
    derandomize=not LONG,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
CYCLES = 60 if LONG else 25
TOL = 1e-9
DT = 1e-3
LIMIT_KINDS = ("finite", "zero-width", "unbounded", "below", "above")


def _arm(rng: np.random.Generator, n: int) -> dlsik.Robot:
    rows = [(rng.uniform(-0.5, 0.5), rng.uniform(-np.pi, np.pi), rng.uniform(-0.5, 0.5),
             rng.uniform(-np.pi, np.pi)) for _ in range(n)]
    types = ["prismatic" if rng.uniform() < 0.15 else "revolute" for _ in range(n)]
    return dlsik.Robot.from_dh(rows, joint_types=types)


def _limits(rng: np.random.Generator, kinds: list[str], q0: np.ndarray) -> dlsik.JointLimits:
    n = q0.size
    lower, upper = np.full(n, -np.inf), np.full(n, np.inf)
    for j, kind in enumerate(kinds):
        w = rng.uniform(0.02, 2.0)
        if kind == "finite":
            lower[j], upper[j] = q0[j] - w * rng.uniform(), q0[j] + w * rng.uniform()
        elif kind == "zero-width":
            lower[j] = upper[j] = q0[j] if rng.uniform() < 0.8 else q0[j] + rng.uniform(-0.3, 0.3)
        elif kind == "below":
            lower[j] = q0[j] - w
        elif kind == "above":
            upper[j] = q0[j] + w
    velocity = np.where(rng.uniform(size=n) < 0.2, np.inf, rng.uniform(0.05, 3.0, n))
    acceleration = None
    if rng.uniform() < 0.5:
        bounded = np.isfinite(velocity) & (rng.uniform(size=n) < 0.8)
        acceleration = np.where(bounded, rng.uniform(1.0, 50.0, n), np.inf)
    span = upper - lower
    room = span[np.isfinite(span) & (span > 0.0)]
    margin = 0.0 if room.size == 0 or rng.uniform() < 0.6 else 0.4 * float(room.min()) * rng.uniform()
    return dlsik.JointLimits(lower, upper, velocity, acceleration, margin)


def _damping(rng: np.random.Generator) -> Any:
    return [SigmaBand(0.04, 0.04), Constant(rng.uniform(0.0, 0.3)), VelocityBound(rng.uniform(0.1, 5.0))][
        int(rng.integers(3))]


def _custom(rng: np.random.Generator, n: int, m: int, robot: dlsik.Robot) -> tasks.Custom:
    scale = 10.0 ** rng.uniform(-3, 3)
    if rng.uniform() < 0.3:  # a function of q: rows of the tip Jacobian, plus noise
        noise = rng.normal(size=(m, n))
        rows = rng.integers(0, 6, m)
        return tasks.Custom(lambda q: robot.jacobian(q)[rows] + 0.1 * noise, scale * rng.normal(size=m),
                            damping=_damping(rng))
    J = rng.normal(size=(m, n)) * scale
    if m > 1 and rng.uniform() < 0.3:
        J[-1] = J[0]  # a rank-deficient level
    return tasks.Custom(J, rng.normal(size=m) * 10.0 ** rng.uniform(-3, 2), damping=_damping(rng),
                        gain=rng.uniform(0, 3))


def _stack(rng: np.random.Generator, n: int, robot: dlsik.Robot, picks: list[int]) -> list[tasks.Task]:
    stack: list[tasks.Task] = []
    for p in picks:
        if p == 0:
            stack.append(_custom(rng, n, int(rng.integers(1, 3 * n + 1)), robot))
        elif p == 1:
            stack.append(tasks.Posture(q_rest=rng.uniform(-1, 1, n) if rng.uniform() < 0.5 else None,
                                       gain=rng.uniform(0, 10), weights=rng.uniform(0.0, 1.0, n) + 1e-3))
        elif p == 2:
            stack.append(tasks.JointLimitDistance(gain=rng.uniform(0, 10), damping=_damping(rng)))
        elif not any(isinstance(t, tasks.SingularityAvoidance) for t in stack):
            measure = "manipulability" if rng.uniform() < 0.3 else "sigma_min"
            stack.append(tasks.SingularityAvoidance(gain=rng.uniform(0, 20), measure=measure))
    return stack


def _make(fn: Any) -> Any:
    try:
        return fn()
    except DlsikError:
        return None


@FUZZ
@pytest.mark.filterwarnings("ignore::dlsik.errors.ReducedTaskWarning")  # arms of n < 6: position-only frame task
@given(n=st.integers(1, 9), kinds=st.data(), picks=st.lists(st.integers(0, 3), max_size=3),
       seed=st.integers(0, 2**32 - 1))
def test_servo_step_is_finite_and_within_limits_or_raises(n: int, kinds: st.DataObject, picks: list[int],
                                                           seed: int) -> None:
    rng = np.random.default_rng(seed)
    limit_kinds = kinds.draw(st.lists(st.sampled_from(LIMIT_KINDS), min_size=n, max_size=n))
    robot = _arm(rng, n)
    q0 = rng.uniform(-1.5, 1.5, n)
    lim = _limits(rng, limit_kinds, q0)
    clik = _make(lambda: dlsik.Clik(robot, dt=DT, limits=lim, tasks=_stack(rng, n, robot, picks)))
    if clik is None:  # e.g. JointLimitDistance on an arm without finite ranges
        return
    inside = (q0 >= lim.lower) & (q0 <= lim.upper)
    held = (lim.lower == lim.upper) & (q0 == lim.lower)
    acc = np.full(n, np.inf) if lim.acceleration is None else lim.acceleration
    T = robot.fk(q0)
    T[:3, 3] += rng.normal(size=3) * rng.uniform(0.0, 0.5)
    twist = rng.normal(size=6) * 10.0 ** rng.uniform(-3, 1)
    q, prev = q0.copy(), np.zeros(n)
    for _ in range(CYCLES):
        s = _make(lambda: clik.step(q, T, twist))
        if s is None:
            continue
        dq = s.dq
        assert dq.shape == (n,) and np.all(np.isfinite(dq)), dq
        assert np.all(np.abs(dq) <= lim.velocity + TOL)
        jump = np.abs(dq - prev) > acc * DT + TOL
        assert not np.any(jump & ~s.limit_conflict.astype(bool)), (dq, prev)
        assert np.all(dq[held] == 0.0)
        q = q + DT * dq
        assert np.all(q[inside] >= lim.lower[inside] - TOL) and np.all(q[inside] <= lim.upper[inside] + TOL)
        prev = dq
