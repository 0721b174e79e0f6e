"""Properties of the servo step on a kinematic tree (the dual-arm test URDF: 16 joints, two tips
sharing the torso) over random starts, targets and priorities (hypothesis, seeded): no limit is
exceeded with several tips, as with one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import tasks

TOL = 1e-9
DT = 1e-3
SETTINGS = settings(max_examples=20, deadline=None, derandomize=True)
DUAL = Path(__file__).resolve().parents[1] / "data" / "dual_panda.urdf"
TIPS = ("left_panda_hand_tcp", "right_panda_hand_tcp")
PRIORITIES = (None, [[TIPS[0]], [TIPS[1]]], [[TIPS[1]], [TIPS[0]]], [[TIPS[0]]])


@pytest.fixture(scope="module")
def dual() -> dlsik.Robot:
    return dlsik.Robot.from_urdf(DUAL, tip=TIPS)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), which=st.integers(0, len(PRIORITIES) - 1), posture=st.booleans(),
       reach=st.floats(0.0, 0.8))
def test_no_joint_passes_a_limit_with_several_tips(dual: dlsik.Robot, seed: int, which: int, posture: bool,
                                                   reach: float) -> None:
    rng = np.random.default_rng(seed)
    lower, upper, vmax = dual.lower, dual.upper, dual.velocity_limits
    q0 = lower + (upper - lower) * rng.uniform(0.0, 1.0, dual.dof)  # anywhere inside, on a limit too
    T = dual.fk(q0)
    priority = PRIORITIES[which]
    tipped = TIPS if priority is None else tuple(t for g in priority for t in g)
    goal = {t: T[TIPS.index(t)].copy() for t in tipped}
    for t in tipped:  # targets up to 0.8 m away: often out of reach, the limits bind
        goal[t][:3, 3] += rng.normal(size=3) * reach
    twist = {t: rng.normal(size=6) * 0.1 for t in tipped}
    stack = [tasks.Posture(q_rest=np.zeros(dual.dof), gain=5.0)] if posture else []
    clik = dlsik.Clik(dual, gain=50.0, priority=priority, tasks=stack)
    q = q0.copy()
    for _ in range(40):
        s = clik.step(q, goal, twist)
        assert np.all(np.isfinite(s.dq))
        assert np.all(np.abs(s.dq) <= vmax + TOL)
        q = q + DT * s.dq
        assert np.all(q >= lower - TOL) and np.all(q <= upper + TOL)
