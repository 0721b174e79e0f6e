"""The log pose error of position-level IK with the target's quaternion computed once per solve.

:func:`dlsik.spatial._nb_log_pose_error` converts both rotations to quaternions at every call
(Shepperd's method: two square roots and seven divisions each). In an IK solve the target is
fixed, so :func:`target_quaternion` converts it once and :func:`log_error_to` converts only the
current pose: the same arithmetic in the same order, so the same bits as
``_nb_log_pose_error(T, T_des, out)``.
"""

from __future__ import annotations

import numba as nb

from dlsik._typing import FloatArray
from dlsik.spatial import _log_of_quat, _quat_error_of, _quat_of

__all__ = ["target_quaternion", "log_error_to"]


@nb.njit(cache=True)
def target_quaternion(T_des: FloatArray) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z), w >= 0, of the rotation of T_des (4, 4)."""
    return _quat_of(T_des)


@nb.njit(cache=True)
def log_error_to(T: FloatArray, T_des: FloatArray, etad: float, dx: float, dy: float, dz: float,
                 out: FloatArray) -> None:
    """e = [p_d - p; theta r] (6,) of T against T_des (4, 4), whose rotation's quaternion is
    (etad, dx, dy, dz) (from :func:`target_quaternion`); theta r the rotation vector of R_d R^T."""
    for i in range(3):
        out[i] = T_des[i, 3] - T[i, 3]
    eta, ex, ey, ez = _quat_of(T)
    w, vx, vy, vz = _quat_error_of(eta, ex, ey, ez, etad, dx, dy, dz)
    _log_of_quat(w, vx, vy, vz, out[3:])
