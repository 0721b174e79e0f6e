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

from dlsik.model.collision import builtin_spec
from dlsik.model.robot import Robot

__all__ = ["build", "DH", "shoulder_singular_q4", "COLLISION", "NO_SELF_COLLISION", "JOINT_NAMES"]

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


# Collision capsules (link, frame, a [m], b [m], radius [m], margin [m], mesh): fitted by
# dlsik.model._mesh_fit to the collision meshes of example-robot-data's ur_description (ur5),
# carried from the URDF's link frames into these DH frames (the URDF's base_link is this base
# turned half a turn about z), radius rounded up by 2e-6 m; each encloses its mesh's vertices
# (tests/unit/test_collision_builtin.py checks this against the meshes).
COLLISION = (
    ("base_link", "base", (-0.001051, 0.036186, 0.006003), (0.000021, -0.000082, 0.005614), 0.074095, 0.0224, "base.stl"),
    ("shoulder_link", "shoulder_pan_joint", (-0.005097, -0.008517, 0.069786), (0.000272, -0.012401, 0.089304), 0.082359, 0.0119, "shoulder.stl"),
    ("upper_arm_link", "shoulder_lift_joint", (0.000356, 0.000220, 0.131048), (-0.424981, 0.000304, 0.130844), 0.084119, 0.0131, "upperarm.stl"),
    ("forearm_link", "elbow_joint", (-0.387612, -0.000131, 0.015957), (0.000101, -0.000117, 0.044356), 0.064151, 0.0109, "forearm.stl"),
    ("wrist_1_link", "wrist_1_joint", (-0.000131, 0.008659, 0.105532), (0.000318, -0.006778, 0.107118), 0.056780, 0.0081, "wrist1.stl"),
    ("wrist_2_link", "wrist_2_joint", (0.000273, 0.005680, 0.093486), (-0.000263, -0.008080, 0.090765), 0.057139, 0.0082, "wrist2.stl"),
    ("wrist_3_link", "wrist_3_joint", (0.000016, -0.003146, 0.061564), (0.000047, 0.000066, 0.061227), 0.040092, 0.0065, "wrist3.stl"),
)
# the <disable_collisions> of example-robot-data's ur5.srdf
NO_SELF_COLLISION = (
    ("base_link", "shoulder_link"), ("base_link", "upper_arm_link"), ("forearm_link", "upper_arm_link"),
    ("forearm_link", "wrist_1_link"), ("forearm_link", "wrist_2_link"), ("forearm_link", "wrist_3_link"),
    ("shoulder_link", "upper_arm_link"), ("wrist_1_link", "wrist_2_link"), ("wrist_1_link", "wrist_3_link"),
    ("wrist_2_link", "wrist_3_link"),
)


JOINT_NAMES = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
               "wrist_3_joint")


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
        joint_names=list(JOINT_NAMES),
        name="ur5",
        configurations=configurations,
        wrist_offset=(0.0, 0.0, -0.0823),
        source="Universal Robots, DH parameters for calculations of kinematics and dynamics (UR5)",
        collision=builtin_spec(JOINT_NAMES, COLLISION, NO_SELF_COLLISION,
                               "example-robot-data ur_description ur5 collision meshes (fitted capsules)"),
    )
