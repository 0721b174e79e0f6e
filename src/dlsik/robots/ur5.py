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
    ("base_link", "base", (-0.004277, 0.036507, 0.004738), (0.000021, -0.000082, 0.005614), 0.074095, 0.0224, "base.stl"),
    ("shoulder_link", "shoulder_pan_joint", (-0.005266, -0.006426, 0.077933), (0.000234, -0.007724, 0.089101), 0.085745, 0.0130, "shoulder.stl"),
    ("upper_arm_link", "shoulder_lift_joint", (-0.005619, 0.002578, 0.128918), (-0.416984, 0.000158, 0.126879), 0.087061, 0.0148, "upperarm.stl"),
    ("forearm_link", "elbow_joint", (-0.387408, -0.000181, 0.015991), (-0.000264, -0.000219, 0.044448), 0.064264, 0.0109, "forearm.stl"),
    ("wrist_1_link", "wrist_1_joint", (-0.000074, 0.007526, 0.106392), (0.000266, -0.005464, 0.107724), 0.057347, 0.0081, "wrist1.stl"),
    ("wrist_2_link", "wrist_2_joint", (-0.000168, 0.006119, 0.093122), (0.000005, -0.007819, 0.091162), 0.057111, 0.0081, "wrist2.stl"),
    ("wrist_3_link", "wrist_3_joint", (0.000026, -0.003148, 0.061544), (0.000046, 0.000066, 0.061225), 0.040092, 0.0065, "wrist3.stl"),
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
