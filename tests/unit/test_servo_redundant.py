"""A 7-joint arm on a reachable line: singularity avoidance keeps sigma_min up and the error small."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik import tasks
from servo_arms import IIWA_LINE, IIWA_Q0, iiwa14, shifted


@pytest.fixture(scope="module")
def line() -> tuple[dlsik.Robot, dlsik.Trajectory]:
    robot = iiwa14()
    if robot is None:
        pytest.skip("rtb-data is not installed")
    T0 = robot.fk(IIWA_Q0)
    T1 = shifted(T0, 0.09 * IIWA_LINE)
    return robot, dlsik.Trajectory.waypoints(np.stack([T0, T1, T1]), [1.0, 1.0])  # the line, then a 1 s hold


def test_the_plain_step_drifts_into_a_singularity(line) -> None:  # noqa: ANN001
    robot, traj = line
    rec = dlsik.track(robot, traj, IIWA_Q0)
    assert rec.sigma_min.min() < 0.2 * rec.sigma_min[0]
    assert rec.position_error_norm.max() > 1e-3


def test_singularity_avoidance_keeps_sigma_min_and_tracks(line) -> None:  # noqa: ANN001
    robot, traj = line
    rec = dlsik.track(robot, traj, IIWA_Q0, tasks=[tasks.SingularityAvoidance(), tasks.Posture()])
    assert rec.sigma_min.min() > 0.8 * rec.sigma_min[0]
    assert rec.position_error_norm.max() < 1e-4
    assert not rec.position_limits.exceeded and not rec.speed_limits.exceeded
