"""Universal Robots UR5 (CB3), 6 joints, no spherical wrist.

Source: Universal Robots, "DH parameters for calculations of kinematics and dynamics"
(universal-robots.com, support article). Standard DH, theta_i = q_i:

    i   a [m]      alpha   d [m]
    1   0          +pi/2   0.089159
    2   -0.425     0       0
    3   -0.39225   0       0
    4   0          +pi/2   0.10915
    5   0          -pi/2   0.09465
    6   0          0       0.0823

The tip is the tool flange (DH frame 6; ROS ``tool0``). Limits +-360 deg on every joint and
180 deg/s on every joint (UR5 technical specifications). Axes 5 and 6 meet 0.0823 m behind the
flange: ``wrist_offset = (0, 0, -0.0823)``.

Singularities (Hawkins, "Analytic inverse kinematics for the Universal Robots UR-5/UR-10
arms", 2013): wrist q5 = 0 (axes 2, 3, 4, 6 parallel); elbow q3 = 0 (arm stretched); shoulder
a2 cos q2 + a3 cos(q2+q3) + d5 sin(q2+q3+q4) = 0 (the wrist in the plane of axes 1 and 2).
"""

from __future__ import annotations

import math

import numpy as np

from dlsik.model.robot import Robot

__all__ = ["build", "DH", "shoulder_singular_q4"]

A2, A3, D5 = -0.425, -0.39225, 0.09465
DH = (
    (0.0, math.pi / 2, 0.089159, 0.0),
    (A2, 0.0, 0.0, 0.0),
    (A3, 0.0, 0.0, 0.0),
    (0.0, math.pi / 2, 0.10915, 0.0),
    (0.0, -math.pi / 2, D5, 0.0),
    (0.0, 0.0, 0.0823, 0.0),
)


def shoulder_singular_q4(q2: float, q3: float) -> float:
    """q4 [rad] with a2 cos q2 + a3 cos(q2+q3) + d5 sin(q2+q3+q4) = 0 (needs |..| <= d5)."""
    return math.asin(-(A2 * math.cos(q2) + A3 * math.cos(q2 + q3)) / D5) - q2 - q3


def build() -> Robot:
    """The UR5 with its limits and named configurations."""
    pi = math.pi
    configurations = {
        "home": np.array([0.0, -pi / 2, pi / 2, -pi / 2, -pi / 2, 0.0]),
        "zero": np.zeros(6),  # stretched and wrist-singular (the middle of the joint range)
        "upright": np.array([0.0, -pi / 2, 0.0, -pi / 2, 0.0, 0.0]),  # UR's "home"; elbow and wrist
        "wrist_singular": np.array([0.0, -pi / 2, pi / 2, -pi / 2, 0.0, 0.0]),
        "elbow_singular": np.array([0.0, -pi / 2, 0.0, -pi / 2, -pi / 2, 0.0]),
        "shoulder_singular": np.array([0.0, -pi / 2, 0.2, shoulder_singular_q4(-pi / 2, 0.2), -pi / 2, 0.0]),
    }
    return Robot.from_dh(
        DH,
        "standard",
        lower=[-2 * pi] * 6,
        upper=[2 * pi] * 6,
        velocity_limits=[pi] * 6,
        joint_names=["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                     "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"],
        name="ur5",
        configurations=configurations,
        wrist_offset=(0.0, 0.0, -0.0823),
        source="Universal Robots, DH parameters for calculations of kinematics and dynamics (UR5)",
    )
