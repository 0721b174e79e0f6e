"""Compiled task rows of the lower priority levels: Jacobian and desired velocity (docs/servo.md).

Kinds: POSTURE (rows of diag(w), v = k w (q_rest - q)), JOINT_LIMITS (rows of I on the bounded
joints, v = -k dH/dq with H = 1/2 sum ((q - mid) / half)^2), SINGULARITY (one row g^T, the
gradient of sigma_min or of the manipulability, v = k |g|^2: the rate gradient ascent would
give), CUSTOM (J and v written by Python before the call; v scaled by k) and FRAME (a frame
task of a kinematic tree: J and v = v_d + K e written by :mod:`dlsik.clik._tree_prepare` in the
same compiled call, before the levels).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._gradient import singular_value_gradient
from dlsik.clik._layout import G_GAIN, R_DATA, R_KIND, R_M, R_OPTION, int_row
from dlsik.clik._sns import jacobi_eig, kth_largest

__all__ = ["build_level", "main_sigma_grad", "measure_grad", "measure_gradient", "POSTURE", "JOINT_LIMITS", "SINGULARITY", "CUSTOM",
           "FRAME",
           "SIGMA_MIN", "MANIPULABILITY"]

POSTURE, JOINT_LIMITS, SINGULARITY, CUSTOM, FRAME = 1, 2, 3, 4, 5
SIGMA_MIN, MANIPULABILITY = 0, 1
# a singular value below this is treated as zero when its gradient is formed (v = J^T u / s)
S_FLOOR = 1e-12


@nb.njit(cache=True, error_model="numpy")
def build_level(ci: IntArray, irow: int, cfg: FloatArray, frow: int, q: FloatArray, J0: FloatArray,
                grad: FloatArray, n: int, Jl: FloatArray, vl: FloatArray) -> None:
    """Fill the level's Jacobian Jl (m, n) and desired velocity vl (m,) for the measured q (the
    level's int row at ci[irow], its float row at cfg[frow], its data at cfg[ci[irow + R_DATA]])."""
    kind = ci[irow + R_KIND]
    m = ci[irow + R_M]
    k = cfg[frow + G_GAIN]
    d = ci[irow + R_DATA]
    if kind == FRAME:  # filled by the tree step's prepare
        return
    if kind == CUSTOM:
        for i in range(m):
            for j in range(n):
                Jl[i, j] = cfg[d + i * n + j]
            vl[i] = k * cfg[d + m * n + i]
        return
    if kind == SINGULARITY:
        nrm = 0.0
        for j in range(n):
            Jl[0, j] = grad[j]
            nrm += grad[j] * grad[j]
        vl[0] = k * nrm
        return
    for i in range(m):
        for j in range(n):
            Jl[i, j] = 0.0
    if kind == POSTURE:  # data: set flag, q_rest (n), joint indices (m), weights (m)
        if cfg[d] == 0.0:  # q_rest=None: hold the posture of the first cycle
            for j in range(n):
                cfg[d + 1 + j] = q[j]
            cfg[d] = 1.0
        for i in range(m):
            j = int(cfg[d + 1 + n + i])
            wi = cfg[d + 1 + n + m + i]
            Jl[i, j] = wi
            vl[i] = k * wi * (cfg[d + 1 + j] - q[j])
        return
    # JOINT_LIMITS; data: joint indices (m), mid (m), half range (m)
    for i in range(m):
        j = int(cfg[d + i])
        half = cfg[d + 2 * m + i]
        Jl[i, j] = 1.0
        vl[i] = -k * (q[j] - cfg[d + m + i]) / (half * half)


@nb.njit(cache=True, error_model="numpy")
def _kth_index(ev: FloatArray, m: int, k: int, srt: FloatArray) -> int:
    """Index in ev of its k-th largest entry (srt holds ev sorted descending, from kth_largest)."""
    target = srt[k - 1]
    for i in range(m):
        if ev[i] == target:
            return i
    return 0


@nb.njit(cache=True, error_model="numpy")
def main_sigma_grad(J: FloatArray, Q: FloatArray, ev: FloatArray, tr: float, ci: IntArray, L: int, M: int,
                    n: int, srt: FloatArray, u: FloatArray, vmin: FloatArray, grad: FloatArray, m0: int) -> None:
    """grad (n,) for the measure of the stack's SingularityAvoidance level (if any); J (m0, n)."""
    measure = -1
    for lev in range(1, L):
        row = int_row(lev)
        if ci[row + R_KIND] == SINGULARITY:
            measure = ci[row + R_OPTION]
    if measure >= 0:
        measure_grad(J, Q, ev, measure, n, srt, u, vmin, grad, m0)


@nb.njit(cache=True, error_model="numpy")
def measure_grad(J: FloatArray, Q: FloatArray, ev: FloatArray, measure: int, n: int, srt: FloatArray,
                 u: FloatArray, vmin: FloatArray, grad: FloatArray, m0: int = 6) -> None:
    """grad (n,) += d sigma_min / dq (or d w / dq) of J (m0, n), from its eigen-decomposition
    J J^T = Q diag(ev) Q^T (srt: ev sorted descending, as kth_largest leaves it).

    sigma_min: u = the eigenvector of the p-th largest eigenvalue (p = min(m0, n)),
    v = J^T u / sigma_min. Manipulability w = prod of the p largest s_i:
    dw/dq = w sum_i (ds_i/dq) / s_i over those p directions.
    """
    p = min(m0, n)
    if measure == SIGMA_MIN:
        _add_grad(J, Q, _kth_index(ev, m0, p, srt), ev, n, u, vmin, 1.0, grad, m0)
        return
    w = 1.0
    for a in range(p):
        w *= math.sqrt(max(srt[a], 0.0))
    cut = srt[p - 1]
    for i in range(m0):
        if ev[i] >= cut:
            s = math.sqrt(max(ev[i], 0.0))
            _add_grad(J, Q, i, ev, n, u, vmin, w / max(s, S_FLOOR), grad, m0)


@nb.njit(cache=True, error_model="numpy")
def measure_gradient(J: FloatArray, measure: int, grad: FloatArray) -> None:
    """grad (n,) = the measure's gradient at J (m, n) (6 rows per tip), by the same code as the
    servo step (cold eigen-decomposition; allocates: for checks and callers outside the loop)."""
    m, n = J.shape
    G = J @ J.T
    Q = np.eye(m)
    ev = np.zeros(m)
    B = np.zeros((m, m))
    srt = np.zeros(m)
    jacobi_eig(G, Q, ev, B, m, False)
    kth_largest(ev, m, 1, srt)
    for j in range(n):
        grad[j] = 0.0
    measure_grad(J, Q, ev, measure, n, srt, np.zeros(m), np.zeros(n), grad, m)


@nb.njit(cache=True, error_model="numpy")
def _add_grad(J: FloatArray, Q: FloatArray, i: int, ev: FloatArray, n: int, u: FloatArray, vmin: FloatArray,
              weight: float, grad: FloatArray, m0: int) -> None:
    s = math.sqrt(max(ev[i], 0.0))
    if s < S_FLOOR:
        return
    for a in range(m0):
        u[a] = Q[a, i]
    for j in range(n):
        acc = 0.0
        for a in range(m0):
            acc += J[a, j] * u[a]
        vmin[j] = acc / s
    if m0 == 6:
        singular_value_gradient(J, u, vmin, weight, grad)
        return
    # a tree's stacked Jacobian: each tip's 6 rows are a chain's Jacobian over the joints on its
    # path (zero columns elsewhere; depth-first order puts ancestors first), so d s / dq is the
    # sum of the blocks' chain formulas u_t^T (dJ_t/dq) v (docs/trees.md)
    for t in range(m0 // 6):
        singular_value_gradient(J[6 * t : 6 * t + 6], u[6 * t : 6 * t + 6], vmin, weight, grad)
