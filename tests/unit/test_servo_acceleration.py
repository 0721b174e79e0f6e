"""Acceleration limits with lower levels: the main task stays feasible over many cycles.

On a slow feasible circle (10 cm across in 4 s, the main task alone needs a fifth of the
Panda's acceleration limits) every built-in task used to take the acceleration budget of later
cycles: its null-space motion grew until the main task's fresh solve lay outside the next
cycle's acceleration box, and the tip stopped following (errors of 7 to 10 cm)."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik import JointLimits, tasks
from servo_arms import PANDA_Q0

DT = 1e-3
DURATION = 4.0
RADIUS = 0.05
ACC = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])  # the Panda's datasheet [rad/s^2]
TOL = 1e-9


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def _phase(t: float) -> tuple[float, float]:
    """Angle [rad] and its rate [rad/s] on the circle: one turn, quintic in time, at rest at both ends."""
    x = min(max(t / DURATION, 0.0), 1.0)
    return (2 * np.pi * (10 * x**3 - 15 * x**4 + 6 * x**5),
            2 * np.pi * (30 * x**2 - 60 * x**3 + 30 * x**4) / DURATION)


def _circle(robot: dlsik.Robot, clik: dlsik.Clik, q0: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """q (K + 1, n) and dq (K, n) of a run round the circle (and 0.5 s of hold), and the worst
    position error [m]."""
    T0 = robot.fk(q0)
    centre = T0[:3, 3] - np.array([RADIUS, 0.0, 0.0])
    qs, dqs, worst = [q0.copy()], [], 0.0
    for k in range(int(round((DURATION + 0.5) / DT))):
        th, rate = _phase(k * DT)
        T = T0.copy()
        T[:3, 3] = centre + RADIUS * np.array([np.cos(th), np.sin(th), 0.0])
        twist = np.zeros(6)
        twist[:3] = RADIUS * rate * np.array([-np.sin(th), np.cos(th), 0.0])
        s = clik.step(qs[-1], T, twist)
        worst = max(worst, float(np.linalg.norm(s.error[:3])))
        dqs.append(s.dq)
        qs.append(qs[-1] + DT * s.dq)
    return np.array(qs), np.array(dqs), worst


def _stack(name: str, robot: dlsik.Robot) -> list[tasks.Task]:
    return {
        "posture": [tasks.Posture(q_rest=np.zeros(7), gain=5.0)],
        "joint-limit-distance": [tasks.JointLimitDistance(gain=5.0)],
        "singularity-avoidance": [tasks.SingularityAvoidance()],
        "custom": [tasks.Custom(lambda q: robot.jacobian(q, frame="panda_joint4")[:3],
                                np.array([0.0, 0.0, 0.05]))],
        "all": [tasks.SingularityAvoidance(), tasks.JointLimitDistance(gain=5.0), tasks.Posture(gain=2.0)],
    }[name]


@pytest.mark.parametrize("name", ["posture", "joint-limit-distance", "singularity-avoidance", "custom", "all"])
def test_lower_levels_keep_a_slow_circle_feasible_under_acceleration_limits(panda: dlsik.Robot,
                                                                            name: str) -> None:
    limits = JointLimits(panda.lower, panda.upper, panda.velocity_limits, acceleration=ACC)
    q, dq, worst = _circle(panda, dlsik.Clik(panda, limits=limits, tasks=_stack(name, panda)), PANDA_Q0)
    assert worst < 1e-3
    assert np.all(q >= panda.lower - TOL) and np.all(q <= panda.upper + TOL)
    assert np.all(np.abs(dq) <= panda.velocity_limits + TOL)
    change = np.abs(np.diff(np.vstack([np.zeros(7), dq]), axis=0))  # the first cycle starts from rest
    assert np.all(change <= ACC * DT * (1.0 + 1e-9))


def test_a_lower_level_still_moves_under_acceleration_limits(panda: dlsik.Robot) -> None:
    """The lower levels are slowed (at most half of a T per joint and cycle), not stopped."""
    limits = JointLimits(panda.lower, panda.upper, panda.velocity_limits, acceleration=ACC)
    q, _, _ = _circle(panda, dlsik.Clik(panda, limits=limits, tasks=_stack("posture", panda)), PANDA_Q0)
    alone, _, _ = _circle(panda, dlsik.Clik(panda, limits=limits), PANDA_Q0)
    assert np.linalg.norm(q[-1]) < np.linalg.norm(alone[-1]) - 1e-3  # nearer the rest posture 0
