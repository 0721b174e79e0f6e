"""One-sided Jacobi sweep of the incremental SVD (Maciejewski & Klein 1989; docs/theory.md section 4)."""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray

__all__ = ["jacobi_sweep"]


@nb.njit(cache=True, error_model="numpy")
def jacobi_sweep(B: FloatArray, V: FloatArray, skip_tol: float) -> float:
    """One sweep of one-sided Jacobi rotations on the columns of B (m, n), applied to V (k, n).

    Maciejewski & Klein 1989: a pair (i, j) is rotated so that b_i and b_j become orthogonal,
    unless their normalised inner product is below skip_tol or one column is (numerically)
    zero. Returns the largest normalised inner product seen before rotating (the self-check:
    close to zero once B V is orthogonal). V (n, n) accumulates the right rotations; a V of
    shape (0, n) skips them (only the singular values, the column norms, are wanted).
    """
    m, n = B.shape
    scale = 0.0
    for j in range(n):
        for i in range(m):
            scale += B[i, j] * B[i, j]
    zero = 1e-30 * scale + 1e-300
    worst = 0.0
    for i in range(n - 1):
        for j in range(i + 1, n):
            alpha = 0.0
            beta = 0.0
            gamma = 0.0
            for k in range(m):
                alpha += B[k, i] * B[k, i]
                beta += B[k, j] * B[k, j]
                gamma += B[k, i] * B[k, j]
            prod = alpha * beta
            if alpha <= zero or beta <= zero or not prod > 0.0:  # zero column, or underflow
                continue
            cosine = abs(gamma) / math.sqrt(prod)
            if not cosine > skip_tol:  # also skips NaN from overflow
                worst = max(worst, cosine) if cosine == cosine else worst
                continue
            worst = max(worst, cosine)
            zeta = (beta - alpha) / (2.0 * gamma)
            t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
            cs = 1.0 / math.sqrt(1.0 + t * t)
            sn = cs * t
            for k in range(m):
                bi = B[k, i]
                bj = B[k, j]
                B[k, i] = cs * bi - sn * bj
                B[k, j] = sn * bi + cs * bj
            for k in range(V.shape[0]):
                vi = V[k, i]
                vj = V[k, j]
                V[k, i] = cs * vi - sn * vj
                V[k, j] = sn * vi + cs * vj
    return worst
