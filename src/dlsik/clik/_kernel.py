"""Compiled part of one CLIK step: FK + Jacobian, pose error and the commanded twist.

One call does what a servo cycle needs before the damped solve (docs/theory.md section 5)::

    T, J = fk_jac(q);  e = [p_d - p; e_o(R_d, R)];  v = v_d + K e,  K = diag(k_p I3, k_o I3)

and checks the inputs the Python layer passes through without copying.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.model._kernels import fk_jac
from dlsik.singular._views import view1, view2
from dlsik.spatial import _nb_pose_error

__all__ = ["clik_prepare", "ws_size", "OK", "BAD_Q", "BAD_POSE", "NOT_RIGID", "BAD_TWIST", "BAD_RANGE",
           "RANGE_LEVEL"]

OK, BAD_Q, BAD_POSE, NOT_RIGID, BAD_TWIST = 0, 1, 2, 3, 4
# statuses of the servo step: the main solve overflows; lower level i + 1 overflows (RANGE_LEVEL + i)
BAD_RANGE, RANGE_LEVEL = 5, 16
# orthonormality tolerance of the desired rotation, as dlsik.validation.check_pose
RIGID_TOL = 1e-6


@nb.njit(cache=True)
def _pose_status(T: FloatArray) -> int:
    acc = 0.0
    for i in range(4):  # NaN as soon as one entry is NaN or infinite (no branch per entry)
        for j in range(4):
            acc += T[i, j] * 0.0
    if acc != 0.0:
        return BAD_POSE
    worst = abs(T[3, 0]) + abs(T[3, 1]) + abs(T[3, 2]) + abs(T[3, 3] - 1.0)
    for i in range(3):  # R^T R - I, its upper triangle (entry (j, i) is entry (i, j), bit for bit)
        for j in range(i, 3):
            d = T[0, i] * T[0, j] + T[1, i] * T[1, j] + T[2, i] * T[2, j]
            if i == j:
                d -= 1.0
            worst = max(worst, abs(d))
    det = (T[0, 0] * (T[1, 1] * T[2, 2] - T[1, 2] * T[2, 1])
           - T[0, 1] * (T[1, 0] * T[2, 2] - T[1, 2] * T[2, 0])
           + T[0, 2] * (T[1, 0] * T[2, 1] - T[1, 1] * T[2, 0]))
    if worst > RIGID_TOL or abs(det - 1.0) > RIGID_TOL:
        return NOT_RIGID
    return OK


# layout of the workspace ``ws`` (one float array, so the kernel call unboxes few arguments)
WS_KP, WS_KO, WS_MODE, WS_OFFSET, WS_T = 0, 1, 2, 3, 6
WS_J = WS_T + 16


def ws_size(n: int) -> int:
    """Length of the workspace for n joints: gains, mode, offset, T (16), J (6 n), v (6)."""
    return WS_J + 6 * n + 6


@nb.njit(cache=True)
def clik_prepare(F: FloatArray, jtype: IntArray, q: FloatArray, T_des: FloatArray, twist_des: FloatArray,
                 ws: FloatArray, e: FloatArray) -> int:
    """Fill T, J and v in ``ws`` and the error e (6,) in place; return a status code (OK = 0).

    ws = [k_p, k_o, mode, offset (3), T (4x4), J (6xn), v (6)], row-major blocks.
    """
    n = jtype.shape[0]
    # reference-count-free views (a slice and a reshape cost atomic counts and a helper call each)
    T = view2(ws, WS_T, 4, 4)
    J = view2(ws, WS_J, 6, n)
    v = view1(ws, WS_J + 6 * n, 6)
    if not fk_jac(F, jtype, q, view1(ws, WS_OFFSET, 3), T, J):
        return BAD_Q
    status = _pose_status(T_des)
    if status != OK:
        return status
    for i in range(6):
        if not math.isfinite(twist_des[i]):
            return BAD_TWIST
    _nb_pose_error(T, T_des, int(ws[WS_MODE]), e)
    k_p = ws[WS_KP]
    k_o = ws[WS_KO]
    for i in range(3):
        v[i] = twist_des[i] + k_p * e[i]
        v[3 + i] = twist_des[3 + i] + k_o * e[3 + i]
    return OK
