"""Unimation PUMA 560, the classic 6-joint arm with a spherical wrist.

Source: P. Corke, Robotics Toolbox for Python, ``roboticstoolbox/models/DH/Puma560.py``
(kinematics from Corke & Armstrong-Helouvry, "A search for consensus among model parameters
reported for the PUMA 560 robot", ICRA 1994; joint limits from Wang & Chen, IEEE Trans. RA
7(4), 1991). Standard DH, theta_i = q_i:

    i   a [m]    alpha   d [m]     (0.672 m: mounting surface to the shoulder axis)
    1   0        +pi/2   0.672
    2   0.4318   0       0
    3   0.0203   -pi/2   0.15005
    4   0        +pi/2   0.4318
    5   0        -pi/2   0
    6   0        0       0

Limits [deg]: +-160, -45..225, -225..45, -110..170, +-100, +-266. The source gives no speed
limits (``inf``). The tip is the wrist centre (d6 = 0), so ``wrist_offset = (0, 0, 0)``.

Singularities: wrist q5 = 0; elbow a3 sin q3 + d4 cos q3 = 0 (stretched: q3 = -atan2(d4, a3));
shoulder a2 cos q2 + a3 cos(q2+q3) - d4 sin(q2+q3) = 0 (the wrist centre over axis 1, up to
the d3 shoulder offset).
"""

from __future__ import annotations

import math

import numpy as np

from dlsik.model.robot import Robot

__all__ = ["build", "DH", "shoulder_singular_q3", "ELBOW_SINGULAR_Q3"]

A2, A3, D3, D4 = 0.4318, 0.0203, 0.15005, 0.4318
DH = (
    (0.0, math.pi / 2, 0.672, 0.0),
    (A2, 0.0, 0.0, 0.0),
    (A3, -math.pi / 2, D3, 0.0),
    (0.0, math.pi / 2, D4, 0.0),
    (0.0, -math.pi / 2, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0),
)
LOWER_DEG = (-160.0, -45.0, -225.0, -110.0, -100.0, -266.0)
UPPER_DEG = (160.0, 225.0, 45.0, 170.0, 100.0, 266.0)
ELBOW_SINGULAR_Q3 = -math.atan2(D4, A3)  # arm stretched, -87.3 deg


def shoulder_singular_q3(q2: float) -> float:
    """q3 [rad] with a2 cos q2 + a3 cos(phi) - d4 sin(phi) = 0, phi = q2 + q3.

    Written as rho cos(phi + beta) = -a2 cos q2, rho = hypot(a3, d4), beta = atan2(d4, a3).
    """
    rho = math.hypot(A3, D4)
    return math.acos(-A2 * math.cos(q2) / rho) - math.atan2(D4, A3) - q2


def build() -> Robot:
    """The PUMA 560 with Corke's limits and named configurations (Corke's qz, qr, qs, qn)."""
    deg = math.pi / 180.0
    pi = math.pi
    configurations = {
        "home": np.array([0.0, pi / 4, -pi, 0.0, pi / 4, 0.0]),  # Corke's qn (q3 = pi wrapped)
        "zero": np.zeros(6),  # qz, L shape; wrist-singular
        "ready": np.array([0.0, pi / 2, -pi / 2, 0.0, 0.0, 0.0]),  # qr, arm up; wrist-singular
        "stretched": np.array([0.0, 0.0, -pi / 2, 0.0, 0.0, 0.0]),  # qs; wrist-singular
        "wrist_singular": np.array([0.0, pi / 4, -pi, 0.0, 0.0, 0.0]),
        "elbow_singular": np.array([0.0, pi / 4, ELBOW_SINGULAR_Q3, 0.0, pi / 4, 0.0]),
        "shoulder_singular": np.array([0.0, 1.0, shoulder_singular_q3(1.0), 0.0, pi / 4, 0.0]),
    }
    return Robot.from_dh(
        DH,
        "standard",
        lower=[v * deg for v in LOWER_DEG],
        upper=[v * deg for v in UPPER_DEG],
        joint_names=[f"q{i + 1}" for i in range(6)],
        name="puma560",
        configurations=configurations,
        wrist_offset=(0.0, 0.0, 0.0),
        source="Corke, Robotics Toolbox for Python, models/DH/Puma560.py (Corke & Armstrong-Helouvry 1994)",
    )
