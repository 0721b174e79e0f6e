"""Arms of fewer than six joints that nobody here wrote: the 4-joint Lynxmotion AL5D of rtb-data
and the 5-joint SO-100 of example-robot-data (both test dependencies), and a 5-joint DH arm."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np

import dlsik
from dlsik.bench.data import erd_robots, rtbdata_xacro
from dlsik.model import UrdfWarning

__all__ = ["AL5D_Q", "SO100_Q", "al5d", "al5d_urdf", "five_joint_dh", "so100", "so100_urdf"]

# configurations well inside the limits, away from the arms' singularities
AL5D_Q = np.array([0.3, 0.4, 0.6, -0.3])
SO100_Q = np.array([0.2, 1.0, -1.0, 0.5, 0.2])


def al5d_urdf() -> str:
    root = rtbdata_xacro()
    assert root is not None, "rtb-data is a test dependency"
    return str(root / "lynxmotion_al5d_description" / "urdf" / "al5d_robot.urdf")


def so100_urdf() -> str:
    root = erd_robots()
    assert root is not None, "example-robot-data is a test dependency"
    return str(Path(root) / "so_arm_description" / "urdf" / "so100.urdf")


def _quiet(load):  # the URDFs leave out speed limits (a UrdfWarning each), not what these tests are about
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UrdfWarning)
        return load()


def al5d() -> dlsik.Robot:
    return _quiet(lambda: dlsik.Robot.from_urdf(al5d_urdf(), tip="link4"))


def so100() -> dlsik.Robot:
    return _quiet(lambda: dlsik.Robot.from_urdf(so100_urdf(), tip="gripper", base="base"))


def five_joint_dh() -> dlsik.Robot:
    """A 5-joint arm (the KUKA youBot's DH table: waist, shoulder, elbow, wrist pitch, wrist roll)."""
    rows = [(0.033, math.pi / 2, 0.147, 0.0), (0.155, 0.0, 0.0, math.pi / 2), (0.135, 0.0, 0.0, 0.0),
            (0.0, math.pi / 2, 0.0, math.pi / 2), (0.0, 0.0, 0.2175, 0.0)]
    return dlsik.Robot.from_dh(rows, lower=np.full(5, -2.5), upper=np.full(5, 2.5), velocity_limits=np.full(5, 2.0),
                               name="youbot5")
