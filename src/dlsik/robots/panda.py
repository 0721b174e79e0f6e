"""Franka Emika Panda, a 7-joint redundant arm.

Source: Franka Control Interface documentation, "Robot and interface specifications"
(frankaemika.github.io/docs/control_parameters.html). Modified (Craig) DH, rows
``(a_{i-1}, alpha_{i-1}, d_i, offset_i)``, theta_i = q_i:

    joint   a [m]     alpha   d [m]
    1       0         0       0.333
    2       0         -pi/2   0
    3       0         +pi/2   0.316
    4       0.0825    +pi/2   0
    5       -0.0825   -pi/2   0.384
    6       0         +pi/2   0
    7       0.088     +pi/2   0
    flange  0         0       0.107     (the tip; ROS ``panda_link8``)

Limits [rad]: q1, q3, q5, q7 +-2.8973; q2 +-1.7628; q4 -3.0718..-0.0698; q6 -0.0175..3.7525.
Speed limits [rad/s]: 2.1750 (joints 1-4), 2.6100 (joints 5-7). ``HAND`` is the Franka Hand's
flange-to-TCP transform (Rz(-pi/4), then 0.1034 m along z); use ``robot.with_tool(HAND)``.
No spherical wrist (axis 7 is 0.088 m off axis 5), so ``wrist_offset`` is None.

Named singular configuration ``aligned_singular``: q2 = 0 lines up axes 1 and 3 (their
Jacobian columns coincide); with the arm in a vertical plane (q5 = 0, q4 = -pi/2) q6 is set
where the other six columns lose rank too (a root of their determinant, found with Brent's
method to 1e-15 rad; the tests check sigma_min < 1e-9).
"""

from __future__ import annotations

import math

import numpy as np

from dlsik.model.collision import builtin_spec
from dlsik.model.robot import Robot

__all__ = ["build", "MDH", "FLANGE", "HAND", "COLLISION", "NO_SELF_COLLISION"]

MDH = (
    (0.0, 0.0, 0.333, 0.0),
    (0.0, -math.pi / 2, 0.0, 0.0),
    (0.0, math.pi / 2, 0.316, 0.0),
    (0.0825, math.pi / 2, 0.0, 0.0),
    (-0.0825, -math.pi / 2, 0.384, 0.0),
    (0.0, math.pi / 2, 0.0, 0.0),
    (0.088, math.pi / 2, 0.0, 0.0),
)
FLANGE = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0.107], [0, 0, 0, 1.0]])
_C = math.cos(-math.pi / 4)
_S = math.sin(-math.pi / 4)
HAND = np.array([[_C, -_S, 0, 0], [_S, _C, 0, 0], [0, 0, 1.0, 0.1034], [0, 0, 0, 1.0]])
LOWER = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
UPPER = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
SPEED = (2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100)
_ALIGNED_Q6 = 3.3313685296442332  # root of det J[:, (1, 2, 4, 5, 6, 7)] at q2 = q5 = 0, q4 = -pi/2


# Collision capsules (link, frame, a [m], b [m], radius [m], margin [m], mesh): fitted by
# dlsik.model._mesh_fit to the collision meshes of example-robot-data's panda_description (the
# URDF's link frames are these DH frames), radius rounded up by 2e-6 m; each encloses its
# mesh's vertices (tests/unit/test_collision_builtin.py checks this against the meshes).
COLLISION = (
    ("panda_link0", "base", (-0.001118, -0.000360, 0.050751), (-0.058007, 0.000751, 0.023527), 0.105513, 0.0227, "link0.stl"),
    ("panda_link1", "panda_joint1", (0.000006, -0.053383, 0.333803), (0.000008, -0.000161, 0.193262), 0.076151, 0.0111, "link1.stl"),
    ("panda_link2", "panda_joint2", (-0.000088, -0.141758, 0.000013), (-0.000056, 0.001485, 0.053521), 0.076083, 0.0111, "link2.stl"),
    ("panda_link3", "panda_joint3", (0.083138, 0.042698, 0.316676), (0.000431, 0.000285, 0.235894), 0.069174, 0.0080, "link3.stl"),
    ("panda_link4", "panda_joint4", (0.000069, -0.000073, 0.042470), (-0.081631, 0.083172, 0.000386), 0.069365, 0.0078, "link4.stl"),
    ("panda_link5", "panda_joint5", (-0.000009, 0.063851, 0.387029), (0.000176, 0.010353, 0.140205), 0.067278, 0.0088, "link5.stl"),
    ("panda_link6", "panda_joint6", (0.023149, 0.006787, 0.005993), (0.086997, 0.008656, -0.000431), 0.075055, 0.0146, "link6.stl"),
    ("panda_link7", "panda_joint7", (0.032800, 0.032951, 0.081161), (-0.005106, -0.005124, 0.073199), 0.049281, 0.0099, "link7.stl"),
)
# the arm's <disable_collisions> of example-robot-data's panda.srdf (links never in contact)
NO_SELF_COLLISION = (
    ("panda_link0", "panda_link2"), ("panda_link0", "panda_link3"), ("panda_link0", "panda_link4"),
    ("panda_link1", "panda_link3"), ("panda_link1", "panda_link4"), ("panda_link2", "panda_link4"),
    ("panda_link3", "panda_link5"), ("panda_link3", "panda_link6"), ("panda_link3", "panda_link7"),
    ("panda_link4", "panda_link6"), ("panda_link4", "panda_link7"), ("panda_link5", "panda_link7"),
)


def build() -> Robot:
    """The Panda (tip at the flange) with Franka's limits and named configurations."""
    pi = math.pi
    configurations = {
        "home": np.array([0.0, -pi / 4, 0.0, -3 * pi / 4, 0.0, pi / 2, pi / 4]),  # Franka's "ready"
        "aligned_singular": np.array([0.0, 0.0, 0.0, -pi / 2, 0.0, _ALIGNED_Q6, 0.0]),
    }
    return Robot.from_dh(
        MDH,
        "modified",
        lower=LOWER,
        upper=UPPER,
        velocity_limits=SPEED,
        joint_names=[f"panda_joint{i + 1}" for i in range(7)],
        tool=FLANGE,
        name="panda",
        configurations=configurations,
        source="Franka Control Interface docs, Robot and interface specifications (modified DH)",
        collision=builtin_spec(tuple(f"panda_joint{i + 1}" for i in range(7)), COLLISION, NO_SELF_COLLISION,
                               "example-robot-data panda_description collision meshes (fitted capsules)"),
    )
