"""ABB (ASEA) IRb2000: the 6-joint arm of the reference experiments (Chiaverini et al. 1994).

Source: ``docs/theory.md section 8`` -- dimensions from a public simulator model whose
comments cite the maker's data sheet (shoulder axis 0.78 m above the base, upper arm 0.71 m,
elbow offset 0.125 m, forearm 0.85 m, wrist centre to tool point 0.15 m); the DH table is
derived from them. A faithful model of the geometry, not the maker's calibration.

Standard DH, theta_i = q_i + offset_i:

    i   a [m]   alpha   d [m]   offset
    1   0       -pi/2   0.78    0
    2   0.71    0       0       -pi/2
    3   0.125   -pi/2   0       0
    4   0       +pi/2   0.85    0
    5   0       -pi/2   0       0
    6   0       0       0.15    0

At q = 0 the upper arm is vertical and the forearm horizontal along +x: wrist centre
(0.85, 0, 1.615), tool point (1.0, 0, 1.615). Limits [deg]: +-180, +-100, +-60, +-200, +-120,
+-200; speed limits [deg/s]: 150, 150, 150, 360, 360, 450. The wrist centre is 0.15 m behind
the tool point: ``wrist_offset = (0, 0, -0.15)`` in the tip frame.

Singularities: wrist q5 = 0; shoulder r(q2, q3) = a2 sin q2 + a3 sin(q2+q3) + d4 cos(q2+q3) = 0
(the wrist centre on axis 1); elbow a3 sin q3 + d4 cos q3 = 0 (q3 = -81.6 deg, outside the
range).
"""

from __future__ import annotations

import math

import numpy as np

from dlsik.model.robot import Robot

__all__ = ["build", "DH", "A2", "A3", "D4", "shoulder_singular_q3"]

A2, A3, D4 = 0.71, 0.125, 0.85
DH = (
    (0.0, -math.pi / 2, 0.78, 0.0),
    (A2, 0.0, 0.0, -math.pi / 2),
    (A3, -math.pi / 2, 0.0, 0.0),
    (0.0, math.pi / 2, D4, 0.0),
    (0.0, -math.pi / 2, 0.0, 0.0),
    (0.0, 0.0, 0.15, 0.0),
)
LIMITS_DEG = (180.0, 100.0, 60.0, 200.0, 120.0, 200.0)
SPEED_DEG = (150.0, 150.0, 150.0, 360.0, 360.0, 450.0)


def shoulder_singular_q3(q2: float) -> float:
    """The q3 [rad] in (-pi/2, pi/2) that puts the wrist centre on axis 1 for the given q2.

    Solves a3 sin(phi) + d4 cos(phi) = -a2 sin(q2), phi = q2 + q3, written as
    rho sin(phi + beta) with rho = hypot(a3, d4), beta = atan2(d4, a3).
    """
    rho = math.hypot(A3, D4)
    beta = math.atan2(D4, A3)
    return math.asin(-A2 * math.sin(q2) / rho) - beta - q2


def build() -> Robot:
    """The IRb2000 model with its limits and named configurations (see the module docstring)."""
    deg = math.pi / 180.0
    q3s = shoulder_singular_q3(-0.6)  # -0.33932... (docs/theory.md section 8: -0.3393)
    configurations = {
        "home": np.array([0.0, 0.0, 0.0, 0.0, 0.5, 0.0]),
        "zero": np.zeros(6),
        "wrist_singular": np.array([0.2, 0.3, 0.1, 0.4, 0.0, 0.1]),
        "shoulder_singular": np.array([0.0, -0.6, q3s, 0.0, 0.5, 0.0]),
        "wrist_shoulder_singular": np.array([0.0, -0.6, q3s, 0.0, 0.0, 0.0]),
    }
    return Robot.from_dh(
        DH,
        "standard",
        lower=[-v * deg for v in LIMITS_DEG],
        upper=[v * deg for v in LIMITS_DEG],
        velocity_limits=[v * deg for v in SPEED_DEG],
        joint_names=[f"q{i + 1}" for i in range(6)],
        name="irb2000",
        configurations=configurations,
        wrist_offset=(0.0, 0.0, -0.15),
        source="docs/theory.md section 8 (dimensions from a simulator model citing the ABB data sheet)",
    )
