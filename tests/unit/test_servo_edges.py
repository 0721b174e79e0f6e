"""Edges of the servo step: zero-width joint limits (a fixed joint), finite input whose step is
not representable (RangeError, never NaN), and a Clik entered by two threads at once. Marked
``boundscheck`` (tests/unit/test_boundscheck.py runs them again with bounds checking on)."""

from __future__ import annotations

import threading
import warnings

import numpy as np
import pytest

import dlsik
from dlsik import ConcurrentUseError, JointLimits, RangeError, tasks
from dlsik.damping import VelocityBound
from dlsik.model.urdf import UrdfWarning
from servo_arms import PANDA_Q0, shifted

pytestmark = pytest.mark.boundscheck

DT = 1e-3


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def _run(robot: dlsik.Robot, clik: dlsik.Clik, q0: np.ndarray, cycles: int = 300) -> np.ndarray:
    """q (cycles + 1, n) along a line of 5 cm/s in x and y from the start, dq applied exactly."""
    T0 = robot.fk(q0)
    twist = np.array([0.05, 0.05, 0.0, 0.0, 0.0, 0.0])
    qs = [q0.copy()]
    for k in range(cycles):
        s = clik.step(qs[-1], shifted(T0, twist[:3] * k * DT), twist)
        assert np.all(np.isfinite(s.dq))
        qs.append(qs[-1] + DT * s.dq)
    return np.array(qs)


@pytest.mark.parametrize("speed", ["limited", "unlimited"])
def test_a_zero_width_joint_is_held_exactly(panda: dlsik.Robot, speed: str) -> None:
    """lower == upper: the joint never moves (it used to be driven v dt past its limit every other
    cycle, and the whole command was infinite without a speed limit on it)."""
    q0 = PANDA_Q0.copy()
    lower, upper = panda.lower.copy(), panda.upper.copy()
    lower[2] = upper[2] = q0[2]
    vel = panda.velocity_limits.copy()
    if speed == "unlimited":
        vel[2] = np.inf
    clik = dlsik.Clik(panda, limits=JointLimits(lower, upper, vel), tasks=[tasks.Posture(q_rest=np.zeros(7))])
    qs = _run(panda, clik, q0)
    assert np.all(qs[:, 2] == q0[2])
    assert np.abs(qs[-1] - q0).max() > 1e-3  # the other joints did move


def test_a_zero_width_joint_with_a_margin_and_acceleration_limits(panda: dlsik.Robot) -> None:
    q0 = PANDA_Q0.copy()
    lower, upper = panda.lower.copy(), panda.upper.copy()
    lower[4] = upper[4] = q0[4]
    limits = JointLimits(lower, upper, panda.velocity_limits, acceleration=np.full(7, 20.0), margin=0.01)
    qs = _run(panda, dlsik.Clik(panda, limits=limits, tasks=[tasks.SingularityAvoidance()]), q0)
    assert np.all(qs[:, 4] == q0[4])


def test_a_zero_width_joint_away_from_its_position_is_held_and_reported(panda: dlsik.Robot) -> None:
    lower, upper = panda.lower.copy(), panda.upper.copy()
    lower[2] = upper[2] = 0.5
    s = dlsik.Clik(panda, limits=JointLimits(lower, upper, panda.velocity_limits)).step(
        PANDA_Q0, shifted(panda.fk(PANDA_Q0), np.array([0.01, 0.0, 0.0])), np.zeros(6))
    assert s.dq[2] == 0.0 and s.limit_conflict[2] and np.all(np.isfinite(s.dq))


def _urdf_zero_width(velocity: str) -> str:
    """A 7-joint chain whose third joint has <limit lower="0.5" upper="0.5">."""
    links = "".join(f'<link name="l{i}"/>' for i in range(8))
    joints = []
    for i in range(7):
        limit = (f'<limit lower="0.5" upper="0.5" {velocity} effort="1"/>' if i == 2
                 else '<limit lower="-2.5" upper="2.5" velocity="2" effort="1"/>')
        axis = "0 0 1" if i % 2 == 0 else "0 1 0"
        joints.append(f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
                      f'<origin xyz="0 0 {0.1 + 0.05 * i}"/><axis xyz="{axis}"/>{limit}</joint>')
    return f'<?xml version="1.0"?><robot name="zw">{links}{"".join(joints)}</robot>'


@pytest.mark.parametrize("velocity", ['velocity="1.5"', ""], ids=["velocity", "no-velocity"])
def test_a_zero_width_urdf_limit_is_held(velocity: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UrdfWarning)
        robot = dlsik.Robot.from_urdf_string(_urdf_zero_width(velocity), tip="l7")
    assert robot.lower[2] == robot.upper[2] == 0.5
    q0 = np.array([0.3, 0.6, 0.5, -0.9, 0.4, 0.8, 0.2])
    qs = _run(robot, dlsik.Clik(robot), q0, cycles=200)
    assert np.all(qs[:, 2] == 0.5)


def test_a_twist_of_1e307_raises_range_error_as_the_plain_step(panda: dlsik.Robot) -> None:
    T = panda.fk(PANDA_Q0)
    twist = np.array([1e307, 0.0, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(RangeError, match="twist_des: expected a commanded twist .* representable in float64"):
        dlsik.Clik(panda).step(PANDA_Q0, T, twist)
    with pytest.raises(RangeError):
        dlsik.Clik(panda, limits=None).step(PANDA_Q0, T, twist)


@pytest.mark.parametrize("case", ["velocity 1e300, velocity-bound damping", "velocity 1e308", "jacobian 1e300"])
def test_a_task_whose_level_overflows_raises_range_error(panda: dlsik.Robot, case: str) -> None:
    J, v, kw = np.ones((3, 7)), np.full(3, 1e300), {"damping": VelocityBound(1.0)}
    if case == "velocity 1e308":
        v, kw = np.full(3, 1e308), {}
    elif case == "jacobian 1e300":
        J, v, kw = np.full((3, 7), 1e300), np.ones(3), {}
    # a first level along the main task's rows: it leaves the null space to the second one
    first = tasks.Custom(lambda q: panda.jacobian(q)[:1], np.zeros(1))
    clik = dlsik.Clik(panda, tasks=[first, tasks.Custom(J, v, **kw)])
    T = panda.fk(PANDA_Q0)
    with pytest.raises(RangeError, match=r"tasks\[1\]: expected a task whose level solve is representable in "
                                         r"float64, got a Custom"):
        clik.step(PANDA_Q0, T, np.zeros(6))


def test_a_range_error_leaves_the_controller_as_it_was(panda: dlsik.Robot) -> None:
    """After the refused cycle the next one is the step of a controller that never saw it (to the
    rounding of the warm-started eigenvectors, which that cycle refined once more)."""
    T = shifted(panda.fk(PANDA_Q0), np.array([0.002, 0.0, -0.001]))
    make = lambda: dlsik.Clik(panda, tasks=[tasks.SingularityAvoidance()])  # noqa: E731
    a, b = make(), make()
    a.step(PANDA_Q0, T, np.zeros(6))
    b.step(PANDA_Q0, T, np.zeros(6))
    with pytest.raises(RangeError):
        a.step(PANDA_Q0, T, np.array([0.0, 1e307, 0.0, 0.0, 0.0, 0.0]))
    np.testing.assert_allclose(a.step(PANDA_Q0, T, np.zeros(6)).dq, b.step(PANDA_Q0, T, np.zeros(6)).dq,
                               rtol=1e-12, atol=1e-15)


def test_a_huge_but_representable_task_velocity_is_scaled_not_refused(panda: dlsik.Robot) -> None:
    clik = dlsik.Clik(panda, tasks=[tasks.Custom(np.ones((3, 7)), np.full(3, 1e300))])
    s = clik.step(PANDA_Q0, panda.fk(PANDA_Q0), np.zeros(6))
    assert np.all(np.isfinite(s.dq)) and 0.0 < s.level_scale[1] < 1e-290
    assert np.all(np.abs(s.dq) <= panda.velocity_limits)


class _Gate:
    """A Custom task's Jacobian that blocks inside the step until released."""

    def __init__(self) -> None:
        self.entered = threading.Event()
        self.release = threading.Event()

    def __call__(self, q: np.ndarray) -> np.ndarray:
        if threading.current_thread() is not threading.main_thread():
            self.entered.set()
            assert self.release.wait(10.0)
        return np.ones((1, 7))


def test_a_clik_stepped_from_two_threads_raises_concurrent_use_error(panda: dlsik.Robot) -> None:
    gate = _Gate()
    clik = dlsik.Clik(panda, tasks=[tasks.Custom(gate, np.zeros(1))])
    T = panda.fk(PANDA_Q0)
    thread = threading.Thread(target=clik.step, args=(PANDA_Q0, T, np.zeros(6)))
    thread.start()
    try:
        assert gate.entered.wait(10.0)
        with pytest.raises(ConcurrentUseError, match=r"Clik.step: called from two threads at once; .* use one "
                                                     r"Clik per thread"):
            clik.step(PANDA_Q0, T, np.zeros(6))
    finally:
        gate.release.set()
        thread.join()
    assert np.all(np.isfinite(clik.step(PANDA_Q0, T, np.zeros(6)).dq))  # usable again once the other left
