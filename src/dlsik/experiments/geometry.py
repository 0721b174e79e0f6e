"""Singular configurations of a 6R arm found from its geometry (any model: DH, URDF).

Nothing here knows a robot's dimensions: the joint axes come from the angular rows of the
geometric Jacobian (column i is the unit axis z_i of joint i in the base frame), a point on each
axis from its linear rows (J_v,i = z_i x (p - o_i), so p + z_i x J_v,i lies on the axis), and
the wrist centre from ``robot.wrist_offset`` (the model layer's detector, :mod:`dlsik.model.wrist`,
which these helpers share). The three singularities of an
arm with a spherical wrist (docs/reproduction.md, "Scenarios on any arm"):

- wrist: axes 4 and 6 aligned; the signed measure (z4 x z6) . z5 changes sign through q5*;
- shoulder: the wrist centre in the plane spanned by axis 1 and axis 2's direction (on axis 1
  when there is no shoulder offset); the signed measure r = (p_w - o_1) . unit(z2 x z1);
- elbow: the wrist centre on the line through axes 2 and 3 (the forearm in line with the upper
  arm, stretched or folded); the signed measure ((o_3 - o_2) x (p_w - o_3)) . z2.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import InputError, ModelError
from dlsik.model.wrist import axis_points, meeting_point
from dlsik.model.wrist import joint_axes as axes

__all__ = [
    "axes",
    "axis_points",
    "wrist_centre",
    "wrist_measure",
    "shoulder_measure",
    "elbow_measure",
    "find_root",
    "with_speed_limits",
    "check_six_joint_arm",
]


def wrist_centre(robot: Any, q: FloatArray) -> FloatArray:
    """The wrist centre (3,) [m]: the robot's (declared, or found from its geometry by the model's
    detector, :mod:`dlsik.model.wrist`), else the point nearest to axes 4-6 (least squares: an
    arm without a spherical wrist, such as the UR5, still has a point its wrist turns about)."""
    if robot.wrist_offset is not None:
        T = robot.fk(q)
        return T[:3, :3] @ robot.wrist_offset + T[:3, 3]
    try:
        return meeting_point(axes(robot, q)[3:6], axis_points(robot, q)[3:6])[0]
    except ModelError:
        raise ModelError(f"robot {robot.name!r}: axes 4, 5 and 6 are parallel: the arm has no wrist centre") from None


def wrist_measure(robot: Any, q: FloatArray) -> float:
    """(z4 x z6) . z5: the signed sine of the angle between axes 4 and 6; 0 on the wrist singularity."""
    z = axes(robot, q)
    return float(np.cross(z[3], z[5]) @ z[4])


def shoulder_measure(robot: Any, q: FloatArray) -> float:
    """r = (p_w - o_1) . unit(z2 x z1) [m]: the wrist centre's distance from the plane of axis 1 and z2."""
    z, o = axes(robot, q), axis_points(robot, q)
    along = np.cross(z[1], z[0])
    n = float(np.linalg.norm(along))
    if not n > 1e-12:
        raise ModelError(
            f"robot {robot.name!r}: axes 1 and 2 are parallel: the shoulder measure is undefined"
        )
    return float((wrist_centre(robot, q) - o[0]) @ (along / n))


def elbow_measure(robot: Any, q: FloatArray) -> float:
    """((o_3 - o_2) x (p_w - o_3)) . z2 [m^2]: 0 when the wrist centre is in line with axes 2 and 3."""
    z, o = axes(robot, q), axis_points(robot, q)
    # the feet of axes 2 and 3 in the plane through the wrist centre normal to z2
    pw = wrist_centre(robot, q)
    o2 = o[1] + ((pw - o[1]) @ z[1]) * z[1]
    o3 = o[2] + ((pw - o[2]) @ z[1]) * z[1]
    return float(np.cross(o3 - o2, pw - o3) @ z[1])


def find_root(
    f: Callable[[float], float], lo: float, hi: float, *, near: float, samples: int = 181, tol: float = 1e-14
) -> float | None:
    """The root of the scalar f on [lo, hi] nearest to ``near`` (a scan for sign changes, then bisection)."""
    xs = np.linspace(lo, hi, samples)
    fs = np.array([f(float(x)) for x in xs])
    roots = []
    for k in np.flatnonzero(np.sign(fs[:-1]) * np.sign(fs[1:]) <= 0):
        a, b, fa = float(xs[k]), float(xs[k + 1]), fs[k]
        if fa == 0.0:
            roots.append(a)
            continue
        for _ in range(200):
            mid = 0.5 * (a + b)
            fm = f(mid)
            if np.sign(fm) == np.sign(fa):
                a, fa = mid, fm
            else:
                b = mid
            if b - a < tol:
                break
        roots.append(0.5 * (a + b))
    if not roots:
        return None
    root = min(roots, key=lambda x: abs(x - near))
    return 0.0 if abs(root) < 1e-12 else root


def with_speed_limits(robot: Any, qd_max: float | FloatArray) -> Any:
    """A copy of ``robot`` whose joints' speed limits [rad/s] are ``qd_max`` (one value, or (n,))."""
    from dlsik.model import Robot
    from dlsik.model.tree import require_chain

    require_chain(robot, "the experiments")  # a copy of a tree's joints as a chain would be wrong

    limits = np.broadcast_to(np.asarray(qd_max, dtype=np.float64), (robot.dof,))
    if not np.all(np.isfinite(limits) & (limits > 0)):
        raise InputError(
            f"qd_max: expected positive finite joint speed limits [rad/s], got {np.asarray(qd_max)}"
        )
    joints = [replace(j, velocity_limit=float(v)) for j, v in zip(robot.joints, limits, strict=True)]
    return Robot(
        joints,
        base=robot.base,
        tool=robot.tool,
        name=robot.name,
        configurations=robot.configurations,
        wrist_offset=robot.wrist_offset,
        source=robot.source,
    )


def check_six_joint_arm(robot: Any) -> None:
    """Raise unless the scenarios can be built: 6 revolute joints with finite speed limits."""
    from dlsik.model.tree import require_chain

    require_chain(robot, "the experiments")
    if robot.dof != 6:
        raise ModelError(
            f"robot: the reproduction's scenarios need a 6-joint arm, got {robot.name!r} with "
            f"{robot.dof} joints (a 7-joint arm has its own scenario: dlsik.experiments.redundant)"
        )
    if not np.all(np.isfinite(robot.velocity_limits)):
        missing = [
            n for n, v in zip(robot.joint_names, robot.velocity_limits, strict=True) if not math.isfinite(v)
        ]
        raise ModelError(
            f"robot {robot.name!r} has no speed limit for joints {', '.join(missing)}: "
            "give them with --qd-max RAD_PER_S (one value for every joint, or one per joint)"
        )
