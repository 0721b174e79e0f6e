"""Rotations, homogeneous transforms, unit quaternions and the pose error.

Conventions: quaternions are scalar first, ``(w, x, y, z)``; a twist or pose error is
``[linear; angular]`` (6,) with the linear part in [m] and the angular part in [rad];
conversions read target-from-source (``quat_from_matrix``).

The compiled kernels (``_nb_*``) are the one implementation of each formula; the public
functions validate their input and call them. Clik and IK call the kernels directly.
"""

from __future__ import annotations

import math
from typing import Literal

import numba as nb
import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.errors import InputError
from dlsik.validation import check_array, check_choice, check_pose, check_scalar

__all__ = [
    "skew",
    "rot_x",
    "rot_y",
    "rot_z",
    "rot_axis_angle",
    "transform",
    "quat_from_matrix",
    "matrix_from_quat",
    "log_so3",
    "exp_so3",
    "slerp",
    "pose_error",
    "rotation_angle",
    "OrientationError",
]

OrientationError = Literal["quaternion", "angle-axis"]
ORIENTATION_ERRORS: tuple[str, ...] = ("quaternion", "angle-axis")

# Below this angle [rad] the small-angle series is used for log/exp (docs/architecture.md rule 8).
SMALL_ANGLE = 1e-6
# Within this distance of pi [rad] the axis is read off the symmetric part of R.
NEAR_PI = 1e-6
# Orthonormality and det tolerance of the rotations given to quat_from_matrix, log_so3, slerp.
ROTATION_TOL = 1e-6
# Beyond this rotation angle [rad] exp_so3 reduces the angle modulo 2 pi (theta^2 overflows).
HUGE_ANGLE = 1e150


# ---------------------------------------------------------------------------- kernels


@nb.njit(cache=True, inline="always")
def _quat_of(R: FloatArray) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z) with w >= 0 of a rotation matrix (Shepperd's method)."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        w = 0.25 * s
        x = (R[2, 1] - R[1, 2]) / s
        y = (R[0, 2] - R[2, 0]) / s
        z = (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2.0
        w = (R[2, 1] - R[1, 2]) / s
        x = 0.25 * s
        y = (R[0, 1] + R[1, 0]) / s
        z = (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2.0
        w = (R[0, 2] - R[2, 0]) / s
        x = (R[0, 1] + R[1, 0]) / s
        y = 0.25 * s
        z = (R[1, 2] + R[2, 1]) / s
    else:
        s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2.0
        w = (R[1, 0] - R[0, 1]) / s
        x = (R[0, 2] + R[2, 0]) / s
        y = (R[1, 2] + R[2, 1]) / s
        z = 0.25 * s
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0.0:
        n = -n
    return w / n, x / n, y / n, z / n


@nb.njit(cache=True, inline="always")
def _log_of_quat(w: float, x: float, y: float, z: float, out: FloatArray) -> None:
    """Rotation vector theta * r (3,) of a unit quaternion, theta = 2 atan2(|v|, |w|) in [0, pi]."""
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    vn = math.sqrt(x * x + y * y + z * z)
    if vn < 1e-300:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
        return
    theta = 2.0 * math.atan2(vn, w)
    # theta / vn -> 2 / w as vn -> 0
    k = 2.0 / w if theta < SMALL_ANGLE else theta / vn
    out[0] = k * x
    out[1] = k * y
    out[2] = k * z


@nb.njit(cache=True)
def _nb_quat_from_rot(R: FloatArray, out: FloatArray) -> None:
    """Unit quaternion (w, x, y, z) with w >= 0 from a rotation matrix, into out (4,)."""
    out[0], out[1], out[2], out[3] = _quat_of(R)


@nb.njit(cache=True)
def _nb_rot_from_quat(q: FloatArray, R: FloatArray) -> None:
    """Rotation matrix from a quaternion (w, x, y, z); the quaternion is normalised first.

    Overflow-safe: the components are divided by the largest |q_i| before the norm is taken,
    so (1e155, 1e155, 0, 0) is 90 deg about x, not the identity.
    """
    big = max(max(abs(q[0]), abs(q[1])), max(abs(q[2]), abs(q[3])))
    w, x, y, z = q[0] / big, q[1] / big, q[2] / big, q[3] / big
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    R[0, 0] = 1 - 2 * (y * y + z * z)
    R[0, 1] = 2 * (x * y - w * z)
    R[0, 2] = 2 * (x * z + w * y)
    R[1, 0] = 2 * (x * y + w * z)
    R[1, 1] = 1 - 2 * (x * x + z * z)
    R[1, 2] = 2 * (y * z - w * x)
    R[2, 0] = 2 * (x * z - w * y)
    R[2, 1] = 2 * (y * z + w * x)
    R[2, 2] = 1 - 2 * (x * x + y * y)


@nb.njit(cache=True)
def _nb_log_so3(R: FloatArray, out: FloatArray) -> None:
    """Rotation vector theta * r (3,) with R = exp(S(theta r)), theta in [0, pi].

    Uses the quaternion route (robust at small angles and near pi): theta = 2 atan2(|v|, w).
    """
    w, x, y, z = _quat_of(R)
    _log_of_quat(w, x, y, z, out)


@nb.njit(cache=True)
def _nb_exp_so3(w: FloatArray, R: FloatArray) -> None:
    """Rotation matrix exp(S(w)) for a rotation vector w (3,) (Rodrigues).

    Beyond HUGE_ANGLE [rad], where theta^2 would overflow, the axis form
    R = I + sin(theta) S(u) + (1 - cos(theta)) S(u)^2 is used with u = w / |w| taken
    overflow-safely (at that magnitude one ulp of theta exceeds 2 pi, so any angle about u is
    within rounding of the input; the result is a rotation, never NaN).
    """
    x, y, z = w[0], w[1], w[2]
    big = max(abs(x), max(abs(y), abs(z)))
    if big > HUGE_ANGLE:
        ux, uy, uz = x / big, y / big, z / big
        un = math.sqrt(ux * ux + uy * uy + uz * uz)
        th = min(big * un, 1.7e308)
        _rodrigues(ux / un, uy / un, uz / un, math.sin(th), 1.0 - math.cos(th), R)
        return
    th2 = x * x + y * y + z * z
    th = math.sqrt(th2)
    if th < SMALL_ANGLE:
        a = 1.0 - th2 / 6.0
        b = 0.5 - th2 / 24.0
    else:
        a = math.sin(th) / th
        b = (1.0 - math.cos(th)) / th2
    _rodrigues(x, y, z, a, b, R)


@nb.njit(cache=True, inline="always")
def _rodrigues(x: float, y: float, z: float, a: float, b: float, R: FloatArray) -> None:
    """R = I + a S(w) + b S(w)^2 for w = (x, y, z)."""
    R[0, 0] = 1.0 - b * (y * y + z * z)
    R[0, 1] = -a * z + b * x * y
    R[0, 2] = a * y + b * x * z
    R[1, 0] = a * z + b * x * y
    R[1, 1] = 1.0 - b * (x * x + z * z)
    R[1, 2] = -a * x + b * y * z
    R[2, 0] = -a * y + b * x * z
    R[2, 1] = a * x + b * y * z
    R[2, 2] = 1.0 - b * (x * x + y * y)


@nb.njit(cache=True, inline="always")
def _quat_error(T: FloatArray, T_des: FloatArray) -> tuple[float, float, float, float]:
    """Q_d * Q^-1 (w, x, y, z) of the rotations of T_des and T (4, 4), taken the short way
    (w = eta_d eta + eps_d . eps, the vector eta eps_d - eta_d eps - eps_d x eps)."""
    eta, ex, ey, ez = _quat_of(T)
    etad, dx, dy, dz = _quat_of(T_des)
    return _quat_error_of(eta, ex, ey, ez, etad, dx, dy, dz)


@nb.njit(cache=True, inline="always")
def _quat_error_of(eta: float, ex: float, ey: float, ez: float, etad: float, dx: float, dy: float,
                   dz: float) -> tuple[float, float, float, float]:
    """Q_d * Q^-1 (w, x, y, z) of the unit quaternions Q = (eta, ex, ey, ez) and Q_d = (etad, dx,
    dy, dz), taken the short way (Q_d negated when Q . Q_d < 0)."""
    if eta * etad + ex * dx + ey * dy + ez * dz < 0.0:
        etad, dx, dy, dz = -etad, -dx, -dy, -dz
    cx = dy * ez - dz * ey
    cy = dz * ex - dx * ez
    cz = dx * ey - dy * ex
    vx = eta * dx - etad * ex - cx
    vy = eta * dy - etad * ey - cy
    vz = eta * dz - etad * ez - cz
    return etad * eta + dx * ex + dy * ey + dz * ez, vx, vy, vz


@nb.njit(cache=True)
def _nb_log_pose_error(T: FloatArray, T_des: FloatArray, out: FloatArray) -> None:
    """:func:`_nb_pose_error` in its ``mode`` 2 (log) only, e = [p_d - p; theta r] (6,): what
    position-level IK compiles, without the code of the other modes."""
    for i in range(3):
        out[i] = T_des[i, 3] - T[i, 3]
    w, vx, vy, vz = _quat_error(T, T_des)
    _log_of_quat(w, vx, vy, vz, out[3:])


@nb.njit(cache=True)
def _nb_pose_error(T: FloatArray, T_des: FloatArray, mode: int, out: FloatArray) -> None:
    """Pose error e = [e_p; e_o] (6,) of T against the desired T_des, both in the base frame.

    e_p = p_d - p [m]. ``mode`` 0 (quaternion, docs/theory.md section 5): e_o = eta eps_d -
    eta_d eps - S(eps_d) eps, the vector part of Q_d * Q^-1 taken the short way; |e_o| =
    sin(theta/2). ``mode`` 1 (angle-axis): e_o = r sin(theta) from R_d R^T. ``mode`` 2
    (log): e_o = theta r, the rotation vector of R_d R^T (used by position-level IK, which
    calls :func:`_nb_log_pose_error`, the same arithmetic).
    Allocation-free: it runs in every CLIK step and IK iteration.
    """
    for i in range(3):
        out[i] = T_des[i, 3] - T[i, 3]
    if mode == 1:
        # r sin(theta) = vee of the skew part of A = R_d R^T, A[i, j] = sum_k Rd[i, k] R[j, k]
        a21 = T_des[2, 0] * T[1, 0] + T_des[2, 1] * T[1, 1] + T_des[2, 2] * T[1, 2]
        a12 = T_des[1, 0] * T[2, 0] + T_des[1, 1] * T[2, 1] + T_des[1, 2] * T[2, 2]
        a02 = T_des[0, 0] * T[2, 0] + T_des[0, 1] * T[2, 1] + T_des[0, 2] * T[2, 2]
        a20 = T_des[2, 0] * T[0, 0] + T_des[2, 1] * T[0, 1] + T_des[2, 2] * T[0, 2]
        a10 = T_des[1, 0] * T[0, 0] + T_des[1, 1] * T[0, 1] + T_des[1, 2] * T[0, 2]
        a01 = T_des[0, 0] * T[1, 0] + T_des[0, 1] * T[1, 1] + T_des[0, 2] * T[1, 2]
        out[3] = 0.5 * (a21 - a12)
        out[4] = 0.5 * (a02 - a20)
        out[5] = 0.5 * (a10 - a01)
        return
    w, vx, vy, vz = _quat_error(T, T_des)
    if mode == 2:
        _log_of_quat(w, vx, vy, vz, out[3:])
        return
    out[3] = vx
    out[4] = vy
    out[5] = vz


@nb.njit(cache=True)
def _nb_rotation_angle(R: FloatArray, R_des: FloatArray) -> float:
    """Angle [rad] in [0, pi] of the rotation R_des R^T."""
    # trace(R_d R^T) = sum_ij R_d[i,j] R[i,j]; use atan2 of |skew| and trace for accuracy.
    tr = 0.0
    for i in range(3):
        for j in range(3):
            tr += R_des[i, j] * R[i, j]
    sx = 0.0
    sy = 0.0
    sz = 0.0
    for k in range(3):
        sx += R_des[2, k] * R[1, k] - R_des[1, k] * R[2, k]
        sy += R_des[0, k] * R[2, k] - R_des[2, k] * R[0, k]
        sz += R_des[1, k] * R[0, k] - R_des[0, k] * R[1, k]
    s = 0.5 * math.sqrt(sx * sx + sy * sy + sz * sz)
    c = 0.5 * (tr - 1.0)
    return math.atan2(s, c)


# ---------------------------------------------------------------------------- public


def skew(w: ArrayLike) -> FloatArray:
    """Skew-symmetric matrix S(w) (3, 3) with S(w) x = w x x."""
    v = check_array(w, "w", [(3,)])
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rot_axis_angle(axis: ArrayLike, angle: float) -> FloatArray:
    """Rotation matrix (3, 3) of ``angle`` [rad] about the unit vector ``axis``."""
    a = check_array(axis, "axis", [(3,)])
    big = float(np.abs(a).max())
    if big == 0.0:
        raise InputError(f"axis: expected a non-zero vector, got {a.tolist()}")
    u = a / big  # overflow-safe normalisation
    u /= float(np.sqrt(u @ u))
    theta = math.fmod(check_scalar(angle, "angle"), 2.0 * math.pi)
    R = np.empty((3, 3))
    _nb_exp_so3(u * theta, R)
    return R


def rot_x(angle: float) -> FloatArray:
    """Rotation (3, 3) about x by ``angle`` [rad]."""
    return rot_axis_angle((1.0, 0.0, 0.0), angle)


def rot_y(angle: float) -> FloatArray:
    """Rotation (3, 3) about y by ``angle`` [rad]."""
    return rot_axis_angle((0.0, 1.0, 0.0), angle)


def rot_z(angle: float) -> FloatArray:
    """Rotation (3, 3) about z by ``angle`` [rad]."""
    return rot_axis_angle((0.0, 0.0, 1.0), angle)


def transform(R: ArrayLike | None = None, p: ArrayLike | None = None) -> FloatArray:
    """Homogeneous transform (4, 4) from a rotation (3, 3) and a translation (3,) [m]."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = check_array(R, "R", [(3, 3)])
    if p is not None:
        T[:3, 3] = check_array(p, "p", [(3,)])
    return T


def _check_rotation(M: FloatArray, name: str) -> FloatArray:
    """The rotation block (3, 3) of M, checked orthonormal with det +1 (within ROTATION_TOL)."""
    R = np.ascontiguousarray(M[:3, :3])
    err = float(np.abs(R.T @ R - np.eye(3)).max())
    det = float(np.linalg.det(R))
    if not (err <= ROTATION_TOL and abs(det - 1.0) <= ROTATION_TOL):
        raise InputError(f"{name}: expected a rotation (orthonormal, det +1, within {ROTATION_TOL:g}), "
                         f"got orthonormality error {err:.3g}, det {det:.6g}")
    return R


def quat_from_matrix(R: ArrayLike) -> FloatArray:
    """Unit quaternion (w, x, y, z) (4,), w >= 0, of a rotation matrix (3, 3) or a pose (4, 4)."""
    M = _check_rotation(check_array(R, "R", [(3, 3), (4, 4)]), "R")
    out = np.empty(4)
    _nb_quat_from_rot(np.ascontiguousarray(M[:3, :3]), out)
    return out


def matrix_from_quat(quat: ArrayLike) -> FloatArray:
    """Rotation matrix (3, 3) of a quaternion (w, x, y, z); it is normalised first.

    Any finite non-zero 4-vector is accepted: the normalisation is overflow- and
    underflow-safe (scaled by the largest component first).
    """
    q = check_array(quat, "quat", [(4,)])
    if not np.any(q != 0.0):
        raise InputError(f"quat: expected a non-zero quaternion (w, x, y, z), got {q.tolist()}")
    R = np.empty((3, 3))
    _nb_rot_from_quat(q, R)
    return R


def log_so3(R: ArrayLike) -> FloatArray:
    """Rotation vector theta * r (3,) [rad] of a rotation matrix (3, 3), theta in [0, pi]."""
    M = _check_rotation(check_array(R, "R", [(3, 3)]), "R")
    out = np.empty(3)
    _nb_log_so3(M, out)
    return out


def exp_so3(w: ArrayLike) -> FloatArray:
    """Rotation matrix (3, 3) of a rotation vector w (3,) [rad]."""
    v = check_array(w, "w", [(3,)])
    R = np.empty((3, 3))
    _nb_exp_so3(v, R)
    return R


def slerp(R0: ArrayLike, R1: ArrayLike, s: float) -> FloatArray:
    """Rotation (3, 3) a fraction ``s`` in [0, 1] of the way from R0 to R1 on the geodesic."""
    A = _check_rotation(check_array(R0, "R0", [(3, 3)]), "R0")
    B = _check_rotation(check_array(R1, "R1", [(3, 3)]), "R1")
    frac = check_scalar(s, "s", low=0.0, high=1.0)
    w = np.empty(3)
    _nb_log_so3(np.ascontiguousarray(B @ A.T), w)
    R = np.empty((3, 3))
    _nb_exp_so3(w * frac, R)
    return R @ A


_MODE = {"quaternion": 0, "angle-axis": 1, "log": 2}


def pose_error(
    T: ArrayLike, T_des: ArrayLike, *, orientation_error: OrientationError = "quaternion"
) -> FloatArray:
    """Pose error [e_p; e_o] (6,) of the pose T (4, 4) against T_des (4, 4), base frame.

    e_p = p_d - p [m]. ``"quaternion"``: e_o is the vector part of Q_d * Q^-1 taken the short
    way (docs/theory.md section 5; |e_o| = sin(theta/2)). ``"angle-axis"``: e_o = r sin(theta) from
    R_d R^T = R(theta, r).
    """
    check_choice(orientation_error, "orientation_error", ORIENTATION_ERRORS)
    A = check_pose(T, "T")
    B = check_pose(T_des, "T_des")
    out = np.empty(6)
    _nb_pose_error(A, B, _MODE[orientation_error], out)
    return out


def rotation_angle(R: ArrayLike, R_des: ArrayLike) -> float:
    """Angle [rad] in [0, pi] between two rotations (3, 3) or poses (4, 4)."""
    A = check_array(R, "R", [(3, 3), (4, 4)])
    B = check_array(R_des, "R_des", [(3, 3), (4, 4)])
    return float(_nb_rotation_angle(np.ascontiguousarray(A[:3, :3]), np.ascontiguousarray(B[:3, :3])))

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
