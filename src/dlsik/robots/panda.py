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

from dlsik.model.robot import Robot

__all__ = ["build", "MDH", "FLANGE", "HAND"]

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
    )
