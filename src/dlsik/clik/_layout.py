"""Layout of the servo step's arrays (``cfg``, ``st``, ``out``), shared by its compiled parts.

``cfg``: header (C_*), then lower, upper, velocity, acceleration, dq_prev (5 n), one row of
C_ROW numbers per lower level (kind, m, gain, schedule kind, p0, p1, data offset, option),
then the levels' data, then (for a weighted inverse, at offset cfg[C_WOFF] > 0) the task
weights (6) and the inverse joint weights Wq^+ (n). ``st``: per-level blocks (Q, J, v, ev), scratch, then the lower levels'
n x n blocks. ``out``: dq (n), e (6), info (O_INFO: task scale, sigma_min_est, infeasible,
iterations), then lam2, scale and sigma of each level (L each).
"""

from __future__ import annotations

import numba as nb

from dlsik._typing import FloatArray

__all__ = ["C_H", "C_ROW", "O_INFO", "BOUND_TOL", "st_size", "iter_q_offset", "masked", "masked_weighted"]  # and the C_* header indices

# cfg header
C_DT, C_MARGIN, C_L, C_M, C_KIND, C_P0, C_P1, C_FILT, C_BETA2, C_LIMITS, C_ACC, C_WARM, C_WOFF = range(13)
C_H = 16
C_ROW = 8  # per lower level: kind, m, gain, schedule kind, p0, p1, data offset, option
# out info block after dq (n) and e (6): task scale, sigma_min_est, infeasible, iterations
O_INFO = 4
# tolerance of the bound checks (the final dq is clipped exactly; this is rounding only)
BOUND_TOL = 1e-12


_EXTRA = 5  # n x n blocks of the lower levels: Z, Z2, C, V, scratch


@nb.njit(cache=True)
def st_size(n: int, L: int, M: int) -> int:
    """Length of the scratch array for n joints, L levels of at most M rows."""
    return iter_q_offset(n, L, M) + 37 * (n + 2)


@nb.njit(cache=True)
def iter_q_offset(n: int, L: int, M: int) -> int:
    """Offset in ``st`` of the SNS iterations' own 6 x 6 eigenvectors (warm starts), n + 2 of
    them, followed by their n + 2 warm flags: iteration i meets a similar matrix each cycle."""
    base = L * (M * M + M * n + 2 * M) + 2 * M * M + M * n + 4 * M + 14 * n + 6
    return base + 6 * n + M * n + _EXTRA * n * n + 8 * n


@nb.njit(cache=True, error_model="numpy")
def masked(J: FloatArray, free: FloatArray, m: int, n: int, A: FloatArray) -> int:
    """A = J diag(free); returns the number of free joints."""
    nf = 0
    for j in range(n):
        nf += int(free[j])
        for i in range(m):
            A[i, j] = J[i, j] * free[j]
    return nf


@nb.njit(cache=True, error_model="numpy")
def masked_weighted(J: FloatArray, free: FloatArray, cfg: FloatArray, woff: int, n: int, values: bool,
                    A: FloatArray) -> int:
    """A = W J diag(free) Wq^+ (``values``) or its pattern (rows with W_i > 0, unweighted) for the
    null space; returns the number of free joints."""
    nf = 0
    for j in range(n):
        nf += int(free[j])
        wq = cfg[woff + 6 + j] if values else 1.0
        for i in range(6):
            wt = cfg[woff + i]
            A[i, j] = J[i, j] * free[j] * wq * (wt if values else (1.0 if wt > 0.0 else 0.0))
    return nf
