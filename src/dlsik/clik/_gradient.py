"""Compiled gradients of singular-value measures of a geometric Jacobian (docs/servo.md).

For a singular triple (s, u, v) of J (6, n), d s / d q_k = u^T (dJ/dq_k) v. The columns of a
geometric Jacobian J_i = [Jv_i; Jw_i] (Jw_i = z_i for a revolute joint, 0 for a prismatic one)
have closed-form derivatives::

    k < i:   dJv_i/dq_k = Jw_k x Jv_i,   dJw_i/dq_k = Jw_k x Jw_i
    k >= i:  dJv_i/dq_k = Jw_i x Jv_k,   dJw_i/dq_k = 0

(joint k rotates everything after it; joint i's axis does not move with later joints, but the
point does). With a_k = sum_{i>k} v_i Jv_i, b_k = sum_{i>k} v_i Jw_i and C = sum_i v_i Jw_i::

    d s / d q_k = u_v . (Jw_k x a_k) + u_w . (Jw_k x b_k) + u_v . ((C - b_k) x Jv_k)

which costs O(n) per singular triple.
"""

from __future__ import annotations

import numba as nb

from dlsik._typing import FloatArray

__all__ = ["singular_value_gradient"]


@nb.njit(cache=True, error_model="numpy", inline="always")
def _triple(x0: float, x1: float, x2: float, y0: float, y1: float, y2: float,
            u0: float, u1: float, u2: float) -> float:
    """u . (x cross y)."""
    return u0 * (x1 * y2 - x2 * y1) + u1 * (x2 * y0 - x0 * y2) + u2 * (x0 * y1 - x1 * y0)


@nb.njit(cache=True, error_model="numpy")
def singular_value_gradient(J: FloatArray, u: FloatArray, v: FloatArray, weight: float, g: FloatArray) -> None:
    """g (n,) += weight * u^T (dJ/dq_k) v for k = 0..n-1; J (6, n), u (6,), v (n,)."""
    n = J.shape[1]
    c0 = c1 = c2 = 0.0
    for i in range(n):
        c0 += v[i] * J[3, i]
        c1 += v[i] * J[4, i]
        c2 += v[i] * J[5, i]
    a0 = a1 = a2 = 0.0
    b0 = b1 = b2 = 0.0
    for k in range(n - 1, -1, -1):
        wx, wy, wz = J[3, k], J[4, k], J[5, k]
        t = _triple(wx, wy, wz, a0, a1, a2, u[0], u[1], u[2])
        t += _triple(wx, wy, wz, b0, b1, b2, u[3], u[4], u[5])
        t += _triple(c0 - b0, c1 - b1, c2 - b2, J[0, k], J[1, k], J[2, k], u[0], u[1], u[2])
        g[k] += weight * t
        a0 += v[k] * J[0, k]
        a1 += v[k] * J[1, k]
        a2 += v[k] * J[2, k]
        b0 += v[k] * wx
        b1 += v[k] * wy
        b2 += v[k] * wz
