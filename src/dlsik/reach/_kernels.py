"""Compiled work of a map: solve and measure each target in one parallel loop.

Measures of a configuration q: for J_b (m, n), the task's rows of the tip Jacobian, the
columns of A = J_b (m >= n) or A = J_b^T (m < n) are rotated pairwise until orthogonal
(Hestenes' one-sided Jacobi, the incremental SVD's own sweep
:func:`dlsik.singular._jacobi.jacobi_sweep`); the column norms are then the r = min(m, n)
singular values, within a few units of round-off of s_1 like LAPACK's SVD (the tests
compare them), without LAPACK's per-call overhead. :func:`measure_batch` measures given
configurations; :func:`solve_and_measure` builds each target of a block, solves it with the
batch IK solver's own element (:func:`dlsik.ik._compiled.solve_element`) and measures the
solution in the same iteration, so the measures run on every core beside the solves and no
per-target array crosses into Python. Each element is computed alone, so its answer does not
depend on the stack it is in, nor on the thread that ran it.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.ik._compiled import solve_element
from dlsik.ik._kernels import N_STATE
from dlsik.model._kernels import fk_jac_tip
from dlsik.singular._jacobi import jacobi_sweep

__all__ = ["MAX_SWEEPS", "ORTHOGONALITY_TOL", "first_start", "measure_batch", "solve_and_measure",
           "solve_and_measure_serial"]

ORTHOGONALITY_TOL = 1e-15  # |a_i . a_j| / (|a_i| |a_j|) below which a pair counts as orthogonal
MAX_SWEEPS = 60  # far above the 6-10 sweeps a 6 x 7 matrix needs (quadratic convergence)

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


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


@nb.njit(cache=True, error_model="numpy")
def _measure(F: FloatArray, jtype: IntArray, q: FloatArray, rows: IntArray, lo: FloatArray, span: FloatArray,
             tol: float, max_sweeps: int) -> tuple[float, float, float]:
    """(sigma_min, product of the singular values, joint-limit margin) of one configuration q (n,)."""
    n = q.shape[0]
    m = rows.shape[0]
    T = np.empty((4, 4))
    J = np.empty((6, n))
    fk_jac_tip(F, jtype, q, T, J)
    A = np.empty((m, n)) if m >= n else np.empty((n, m))
    for i in range(m):
        for j in range(n):
            if m >= n:
                A[i, j] = J[rows[i], j]
            else:
                A[j, i] = J[rows[i], j]
    sig, pr = _min_and_product(A, tol, max_sweeps)
    best = 0.5
    for j in range(n):
        if span[j] > 0.0:
            d = min(q[j] - lo[j], lo[j] + span[j] - q[j]) / span[j]
            best = min(best, d)
    return sig, pr, max(best, 0.0)


@nb.njit(cache=True, parallel=True, error_model="numpy")
def measure_batch(F: FloatArray, jtype: IntArray, Q: FloatArray, rows: IntArray, lo: FloatArray, span: FloatArray,
                  tol: float, max_sweeps: int, sig_min: FloatArray, prod: FloatArray, margin: FloatArray) -> None:
    """Per configuration Q[b] (n,): sigma_min and product of the singular values of the rows
    ``rows`` of the tip Jacobian, and min_j min(q_j - lo_j, lo_j + span_j - q_j) / span_j over
    the joints with span_j > 0 (others have span 0 and are left out; 0.5 if none), clipped to [0, 0.5]."""
    for b in nb.prange(Q.shape[0]):
        sig_min[b], prod[b], margin[b] = _measure(F, jtype, Q[b], rows, lo, span, tol, max_sweeps)


@nb.njit(cache=True, inline="always")
def _splitmix64(x: np.uint64) -> np.uint64:
    """SplitMix64 (add the golden gamma, then finalise), as :func:`dlsik.reach.block._splitmix64`."""
    x = x + _GOLDEN
    x = (x ^ (x >> np.uint64(30))) * _M1
    x = (x ^ (x >> np.uint64(27))) * _M2
    return x ^ (x >> np.uint64(31))


@nb.njit(cache=True)
def first_start(seed: int, target: np.uint64, lo: FloatArray, hi: FloatArray, q: FloatArray) -> None:
    """q (n,) = the first IK start of target index ``target``, the values of
    :func:`dlsik.reach.block.start_configurations`: u_j from splitmix64((t n + j) ^ splitmix64(seed)),
    q_j = lo_j + u_j (hi_j - lo_j)."""
    n = q.shape[0]
    key = _splitmix64(np.uint64(seed))
    for j in range(n):
        h = _splitmix64((target * np.uint64(n) + np.uint64(j)) ^ key)
        u = float(h >> np.uint64(11)) * (1.0 / 9007199254740992.0)  # 53 bits -> [0, 1)
        q[j] = lo[j] + u * (hi[j] - lo[j])


@nb.njit(cache=True, error_model="numpy")
def _solve_and_measure_one(
    t: int, F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, we: FloatArray, params: FloatArray,
    seed: int, attempts: int, P: FloatArray, voxel_ids: np.ndarray, R: FloatArray, rows: IntArray, lo: FloatArray,
    span: FloatArray, tol: float, max_sweeps: int, reached: np.ndarray, sig_min: FloatArray, prod: FloatArray,
    margin: FloatArray,
) -> None:
    """Target t of :func:`solve_and_measure` (the arguments after ``t`` are that kernel's)."""
    n = jtype.shape[0]
    O = R.shape[0]
    v = t // O
    o = t - v * O
    T_des = np.zeros((4, 4))
    for i in range(3):
        for j in range(3):
            T_des[i, j] = R[o, i, j]
        T_des[i, 3] = P[v, i]
    T_des[3, 3] = 1.0
    q0 = np.empty(n)
    first_start(seed, voxel_ids[v] * np.uint64(O) + np.uint64(o), limits[2], limits[3], q0)
    q = np.empty(n)
    state = np.empty(N_STATE)
    found = solve_element(F, jtype, limits, wrap, T_des, q0, we, params, seed, attempts, q, state)
    reached[t] = found >= 0
    if found >= 0:
        sig_min[t], prod[t], margin[t] = _measure(F, jtype, q, rows, lo, span, tol, max_sweeps)
    else:
        sig_min[t] = np.nan
        prod[t] = np.nan
        margin[t] = np.nan


@nb.njit(cache=True, parallel=True, error_model="numpy")
def solve_and_measure(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, we: FloatArray, params: FloatArray,
    seed: int, attempts: int, P: FloatArray, voxel_ids: np.ndarray, R: FloatArray, rows: IntArray, lo: FloatArray, span: FloatArray, tol: float, max_sweeps: int,
    reached: np.ndarray, sig_min: FloatArray, prod: FloatArray, margin: FloatArray,
) -> None:
    """Solve and measure the targets t = v O + o of a block (voxel v of P (V, 3) [m], global flat
    index voxel_ids[v] (uint64), orientation o of R (O, 3, 3)).

    Target t is T = [R_o P_v; 0 1] from the first start of index voxel_ids[v] O + o
    (:func:`first_start`), solved by :func:`dlsik.ik._compiled.solve_element` with the
    leading arguments of :func:`dlsik.ik._compiled.batch_arguments`; ``reached[t]`` says
    whether it converged, and for a solution ``sig_min[t]``, ``prod[t]``, ``margin[t]`` are
    its measures (as :func:`measure_batch`), NaN otherwise.
    """
    for t in nb.prange(P.shape[0] * R.shape[0]):  # t as int64, as in the serial kernel: one compiled target function
        _solve_and_measure_one(np.int64(t), F, jtype, limits, wrap, we, params, seed, attempts, P, voxel_ids, R, rows, lo, span,
                               tol, max_sweeps, reached, sig_min, prod, margin)


# The same targets on the calling thread, without the GIL: the embedded engine runs one block per
# core in threads with it (dlsik.reach.engines.run_local); each target is the same code's
# (_solve_and_measure_one), so the two give the same bytes (tests/unit/test_reach_fused.py). A
# function of its own, not njit of the parallel kernel's py_func: numba's cache names an entry by
# the function's module, name and line, not by its flags, so the two would load each other's code.
@nb.njit(cache=True, nogil=True, error_model="numpy")
def solve_and_measure_serial(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, we: FloatArray, params: FloatArray,
    seed: int, attempts: int, P: FloatArray, voxel_ids: np.ndarray, R: FloatArray, rows: IntArray, lo: FloatArray,
    span: FloatArray, tol: float, max_sweeps: int, reached: np.ndarray, sig_min: FloatArray, prod: FloatArray,
    margin: FloatArray,
) -> None:
    """:func:`solve_and_measure` on the calling thread (same arguments, same answers)."""
    for t in range(P.shape[0] * R.shape[0]):
        _solve_and_measure_one(t, F, jtype, limits, wrap, we, params, seed, attempts, P, voxel_ids, R, rows, lo, span,
                               tol, max_sweeps, reached, sig_min, prod, margin)
