"""Compiled measures of a map's solutions: Jacobian, its singular values, joint-limit margin.

For each J_b (m, n) the columns of A = J_b (m >= n) or A = J_b^T (m < n) are rotated
pairwise until orthogonal (Hestenes' one-sided Jacobi, the incremental SVD's own sweep
:func:`dlsik.singular._jacobi.jacobi_sweep`); the column norms are then the
r = min(m, n) singular values, within a few units of round-off of s_1 like LAPACK's SVD
(the tests compare them), and without LAPACK's per-call overhead. :func:`measure_batch` fuses the Jacobian of the model
with it, one configuration per core at a time. Each element is computed alone, so its answer
does not depend on the stack it is in.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.model._kernels import fk_jac_tip
from dlsik.singular._jacobi import jacobi_sweep

__all__ = ["MAX_SWEEPS", "ORTHOGONALITY_TOL", "measure_batch"]

ORTHOGONALITY_TOL = 1e-15  # |a_i . a_j| / (|a_i| |a_j|) below which a pair counts as orthogonal
MAX_SWEEPS = 60  # far above the 6-10 sweeps a 6 x 7 matrix needs (quadratic convergence)


@nb.njit(cache=True, error_model="numpy")
def _min_and_product(A: FloatArray, tol: float, max_sweeps: int) -> tuple[float, float]:
    no_rotations = np.empty((0, A.shape[1]))  # only the column norms are wanted, not V
    for _ in range(max_sweeps):
        if not jacobi_sweep(A, no_rotations, tol) > tol:  # no pair was rotated: orthogonal
            break
    lo = math.inf
    pr = 1.0
    for j in range(A.shape[1]):
        s = 0.0
        for k in range(A.shape[0]):
            s += A[k, j] * A[k, j]
        s = math.sqrt(s)
        lo = min(lo, s)
        pr *= s
    return lo, pr


@nb.njit(cache=True, parallel=True, error_model="numpy")
def measure_batch(F: FloatArray, jtype: IntArray, Q: FloatArray, rows: IntArray, lo: FloatArray, span: FloatArray,
                  tol: float, max_sweeps: int, sig_min: FloatArray, prod: FloatArray, margin: FloatArray) -> None:
    """Per configuration Q[b] (n,): sigma_min and product of the singular values of the rows
    ``rows`` of the tip Jacobian, and min_j min(q_j - lo_j, lo_j + span_j - q_j) / span_j over
    the joints with span_j > 0 (others have span 0 and are left out; 0.5 if none), clipped to [0, 0.5]."""
    B, n = Q.shape
    m = rows.shape[0]
    for b in nb.prange(B):
        T = np.empty((4, 4))
        J = np.empty((6, n))
        fk_jac_tip(F, jtype, Q[b], T, J)
        A = np.empty((m, n)) if m >= n else np.empty((n, m))
        for i in range(m):
            for j in range(n):
                if m >= n:
                    A[i, j] = J[rows[i], j]
                else:
                    A[j, i] = J[rows[i], j]
        sig_min[b], prod[b] = _min_and_product(A, tol, max_sweeps)
        best = 0.5
        for j in range(n):
            if span[j] > 0.0:
                d = min(Q[b, j] - lo[j], lo[j] + span[j] - Q[b, j]) / span[j]
                best = min(best, d)
        margin[b] = max(best, 0.0)
