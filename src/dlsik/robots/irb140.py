"""ABB IRB 140, a small 6-joint arm with a spherical wrist.

Source: A. Gil, ARTE (A Robotics Toolbox for Education), ``robots/ABB/IRB140/parameters.m``
(dimensions, limits and speeds after the ABB IRB 140 data sheet; the same lengths as Corke's
``mdl_irb140``). Standard DH with ABB's joint zero (upper arm vertical, forearm horizontal),
theta = (q1, q2 - pi/2, q3, q4, q5, q6 + pi):

    i   a [m]   alpha   d [m]   offset
    1   0.070   -pi/2   0.352   0
    2   0.360   0       0       -pi/2
    3   0       -pi/2   0       0
    4   0       +pi/2   0.380   0
    5   0       -pi/2   0       0
    6   0       0       0.065   pi

Limits [deg]: +-180, +-100, -220..60, +-200, +-120, +-400; speeds [deg/s]: 200, 200, 260, 360,
360, 450. The tip is the flange, 0.065 m past the wrist centre: ``wrist_offset = (0, 0, -0.065)``.

rtb-data ships an IRB 140 URDF (``abb_irb140_description/urdf/irb140.urdf``) with the same joint
zero and axis directions but not to scale (its links are about 4x longer); the tests compare the
two up to orientation only.

Singularities: wrist q5 = 0; elbow d4 cos q3 = 0 (forearm in line with the upper arm, no
elbow offset: q3 = -pi/2, inside the range); shoulder a1 + a2 sin q2 + d4 cos(q2+q3) = 0 (the
wrist centre on axis 1).
"""

from __future__ import annotations

import math

import numpy as np

from dlsik.model.robot import Robot

__all__ = ["build", "DH", "shoulder_singular_q3"]

A1, A2, D4 = 0.070, 0.360, 0.380
DH = (
    (A1, -math.pi / 2, 0.352, 0.0),
    (A2, 0.0, 0.0, -math.pi / 2),
    (0.0, -math.pi / 2, 0.0, 0.0),
    (0.0, math.pi / 2, D4, 0.0),
    (0.0, -math.pi / 2, 0.0, 0.0),
    (0.0, 0.0, 0.065, math.pi),
)
LOWER_DEG = (-180.0, -100.0, -220.0, -200.0, -120.0, -400.0)
UPPER_DEG = (180.0, 100.0, 60.0, 200.0, 120.0, 400.0)
SPEED_DEG = (200.0, 200.0, 260.0, 360.0, 360.0, 450.0)


def shoulder_singular_q3(q2: float) -> float:
    """q3 [rad] in (-pi, 0] with a1 + a2 sin q2 + d4 cos(q2+q3) = 0 (wrist centre on axis 1)."""
    return -math.acos(-(A1 + A2 * math.sin(q2)) / D4) - q2


def build() -> Robot:
    """The IRB 140 with ARTE's limits and speeds and named configurations."""
    deg = math.pi / 180.0
    pi = math.pi
    configurations = {
        "home": np.array([0.0, 0.0, 0.0, 0.0, pi / 6, 0.0]),
        "zero": np.zeros(6),  # ABB calibration pose; wrist-singular
        "wrist_singular": np.array([0.3, 0.2, -0.3, 0.5, 0.0, 0.2]),
        "elbow_singular": np.array([0.0, 0.2, -pi / 2, 0.0, pi / 6, 0.0]),
        "shoulder_singular": np.array([0.0, -0.2, shoulder_singular_q3(-0.2), 0.0, pi / 6, 0.0]),
    }
    return Robot.from_dh(
        DH,
        "standard",
        lower=[v * deg for v in LOWER_DEG],
        upper=[v * deg for v in UPPER_DEG],
        velocity_limits=[v * deg for v in SPEED_DEG],
        joint_names=[f"joint_{i + 1}" for i in range(6)],
        name="irb140",
        configurations=configurations,
        wrist_offset=(0.0, 0.0, -0.065),
        source="ARTE robots/ABB/IRB140/parameters.m (A. Gil, 2012; after the ABB IRB 140 data sheet)",
    )
