"""Selectively damped least squares (Buss & Kim 2005; docs/theory.md section 3).

An iteration method for position targets, not a tracking law: each singular triple's joint
step is clamped according to how much joint motion it costs per unit of task motion.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.errors import InputError, RangeError, ShapeError
from dlsik.validation import check_array, check_int, check_scalar

__all__ = ["sdls_step"]


@nb.njit(cache=True, error_model="numpy", inline="always")
def _clamp_max_abs(w: FloatArray, d: float) -> None:
    """w <- w * d / max|w_j| when max|w_j| > d (in place)."""
    big = 0.0
    for j in range(w.shape[0]):
        big = max(big, abs(w[j]))
    if big > d:
        scale = d / big
        for j in range(w.shape[0]):
            w[j] *= scale


@nb.njit(cache=True, error_model="numpy")
def _nb_sdls(J: FloatArray, e: FloatArray, gamma_max: float, block: int, rcond: float) -> FloatArray:
    m, n = J.shape
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    nb_blocks = m // block
    rho = np.zeros(n)  # rho_j = sum_l |J_{l, j}| over the task blocks l
    for j in range(n):
        for lb in range(nb_blocks):
            acc = 0.0
            for k in range(lb * block, (lb + 1) * block):
                acc += J[k, j] * J[k, j]
            rho[j] += math.sqrt(acc)
    dq = np.zeros(n)
    phi = np.empty(n)
    cut = rcond * s[0] if s.shape[0] > 0 else 0.0
    for i in range(s.shape[0]):
        if s[i] <= cut or s[i] == 0.0:
            continue
        alpha = 0.0
        N = 0.0
        for lb in range(nb_blocks):
            acc = 0.0
            for k in range(lb * block, (lb + 1) * block):
                acc += U[k, i] * U[k, i]
            N += math.sqrt(acc)
        for k in range(m):
            alpha += U[k, i] * e[k]
        M = 0.0
        for j in range(n):
            M += abs(Vt[i, j]) * rho[j]
        M /= s[i]
        gamma = gamma_max * min(1.0, N / M) if M > 0.0 else gamma_max
        for j in range(n):
            phi[j] = alpha / s[i] * Vt[i, j]
        _clamp_max_abs(phi, gamma)
        for j in range(n):
            dq[j] += phi[j]
    _clamp_max_abs(dq, gamma_max)
    return dq


def sdls_step(J: ArrayLike, e: ArrayLike, *, gamma_max: float = math.pi / 4, block: int | None = None,
              rcond: float = 1e-10) -> FloatArray:
    """One SDLS joint step dq (n,) toward the task error e (m,) for J (m, n) (Buss & Kim 2005).

    Per singular triple (s_i, u_i, v_i): phi_i = (u_i^T e / s_i) v_i, clamped to max-abs
    gamma_i = gamma_max min(1, N_i / M_i), with N_i = sum_l |u_i block l| (task-space size)
    and M_i = s_i^-1 sum_j |v_ji| rho_j, rho_j = sum_l |J block l, column j| (joint motion
    per unit task motion); then dq = sum phi_i clamped to max-abs gamma_max [rad].

    Args:
        gamma_max: the largest joint step [rad] (about pi/4).
        block: rows per end-effector block (3 for [position; orientation] rows); default 3
            when m is a multiple of 3, else 1.
        rcond: singular values <= rcond s_1 are ignored.
    """
    Jc = check_array(J, "J", [(None, None)])
    if Jc.shape[0] < 1 or Jc.shape[1] < 1:
        raise ShapeError(f"J: expected at least one row and one column, got shape {Jc.shape}")
    ec = check_array(e, "e", [(Jc.shape[0],)])
    g = check_scalar(gamma_max, "gamma_max", low=0.0, low_open=True)
    m = Jc.shape[0]
    b = (3 if m % 3 == 0 else 1) if block is None else check_int(block, "block", low=1)
    if m % b:
        raise InputError(f"block: expected a divisor of the {m} rows of J, got {b}")
    rc = check_scalar(rcond, "rcond", low=0.0, high=1.0)
    dq = _nb_sdls(Jc, ec, g, b, rc)
    if not np.isfinite(dq).all():
        raise RangeError("J, e: expected input whose SDLS step is representable in float64, got a step that "
                         "overflows; rescale J or e")
    return dq
