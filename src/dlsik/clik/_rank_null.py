"""The lower levels' null-space basis of the main task when A A^T loses one rank (docs/servo.md).

When a joint saturates, the main task's free columns A (m, n; the others zero) may be of full
rank only to a few digits: the smallest eigenvalue of G = A A^T lies below the rank test
RANK_RTOL trace(G) of :func:`dlsik.clik._null.complement`, which then takes that direction
out of the row space W = {A^T q_i / s_i : lambda_i > RANK_RTOL trace(G)} and gives the basis
of W's orthogonal complement on the free joints. That needs the eigenvectors of G (Jacobi
sweeps). With the Householder QR of the free columns of A^T = Q R (:func:`qr_free`),
G = R^T R, A^T q_i = Q R q_i = s_i Q u_i with u_i the eigenvectors of R R^T, so

    W's complement = span(Q[:, m:]) + span(Q [u_1; 0])

when lambda_1 alone lies below the test: Q's trailing columns (A's exact null space on the free
joints) and Q applied to the eigenvector u_1 of R R^T of the smallest eigenvalue, found by
inverse iteration (two triangular solves a step). The number of eigenvalues below the test
comes from the Sturm count of G's tridiagonal form (:func:`tridiagonal`, the pivots of
T - x I); a second count at 1e4 times the test proves lambda_2 >= 1e4 lambda_1 (each step of the
iteration cuts the other directions by that factor), and the iterate is accepted when its
residual |R R^T u - mu u| is at rounding level. Otherwise (two or more eigenvalues below the
test, a gap too narrow, fewer free joints than rows) the caller takes the eigen-decomposition.
The basis differs from complement's by an orthogonal change of coordinates (the same space to
rounding): the lower levels' solution does not depend on the basis.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray
from dlsik.clik._sns import RANK_RTOL
from dlsik.clik._tree_fast import q_column, qr_free, r_inv_frob2, tridiagonal

__all__ = ["rank_null", "sturm_count", "GAP", "STEPS"]

# lambda_2 >= GAP lambda_1 is proved before the inverse iteration (each step cuts by GAP)
GAP = 1e4
# the inverse iteration's steps at most
STEPS = 8


@nb.njit(cache=True, error_model="numpy")
def sturm_count(d: FloatArray, e: FloatArray, m: int, x: float) -> int:
    """The number of eigenvalues below x of the symmetric tridiagonal T (diagonal d (m,),
    off-diagonal e[:m - 1]): the negative pivots of T - x I = L D L^T (Sylvester's inertia; a
    zero pivot is taken as a tiny positive one, x moved up by rounding)."""
    cnt = 0
    piv = 1.0
    for i in range(m):
        t = e[i - 1] * e[i - 1] if i > 0 else 0.0
        piv = (d[i] - x) - (t / piv if i > 0 else 0.0)
        if piv == 0.0:
            piv = 1e-300
        if piv < 0.0:
            cnt += 1
    return cnt


@nb.njit(cache=True, error_model="numpy")
def _inverse_step(X: FloatArray, d: FloatArray, m: int, u: FloatArray, x: FloatArray) -> bool:
    """u <- (R R^T)^-1 u normalised (x = R^-1 u, then u = R^-T x; R of :func:`qr_free`); False
    when the result is not finite or zero."""
    for i in range(m - 1, -1, -1):  # R x = u (R[i, k] = X[k, i], k > i)
        acc = u[i]
        for k in range(i + 1, m):
            acc -= X[k, i] * x[k]
        x[i] = acc / d[i]
    nrm = 0.0
    for i in range(m):  # R^T u = x (R^T[i, k] = X[i, k], k < i)
        acc = x[i]
        for k in range(i):
            acc -= X[i, k] * u[k]
        u[i] = acc / d[i]
        nrm += u[i] * u[i]
    if not (nrm > 0.0 and nrm < math.inf):
        return False
    inv = 1.0 / math.sqrt(nrm)
    for i in range(m):
        u[i] *= inv
    return True


@nb.njit(cache=True, error_model="numpy")
def _residual(X: FloatArray, d: FloatArray, m: int, u: FloatArray, w: FloatArray) -> tuple[float, float]:
    """(mu, |R R^T u - mu u|) for a unit u: mu = |R^T u|^2 (w (m,) scratch: R^T u)."""
    mu = 0.0
    for i in range(m):  # w = R^T u
        acc = d[i] * u[i]
        for k in range(i):
            acc += X[i, k] * u[k]
        w[i] = acc
        mu += acc * acc
    res = 0.0
    for i in range(m):  # R w - mu u
        acc = d[i] * w[i]
        for k in range(i + 1, m):
            acc += X[k, i] * w[k]
        acc -= mu * u[i]
        res += acc * acc
    return mu, math.sqrt(res)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _free_count(free: FloatArray, n: int) -> int:
    k = 0
    for j in range(n):
        if free[j] != 0.0:
            k += 1
    return k


@nb.njit(cache=True, error_model="numpy")
def rank_null(A: FloatArray, G: FloatArray, tr: float, free: FloatArray, m: int, n: int, X: FloatArray,
              Z: FloatArray, beta: FloatArray, idx: FloatArray, d: FloatArray, x: FloatArray, Bs: FloatArray,
              S: FloatArray, proved: bool, tri_d: FloatArray, tri_e: FloatArray, tri: bool) -> int:
    """Orthonormal basis Z (n, r) of the null space that :func:`dlsik.clik._null.complement`
    gives for A (m, n; its non-free columns zero) and G = A A^T (m, m) of trace ``tr`` (the
    rank test's scale): r = nf - m + c, c in {0, 1} the eigenvalues of G at most RANK_RTOL tr
    (module docstring). Returns r, or -1 when this shortcut does not apply (the caller takes the
    eigen-decomposition). ``proved``: G's full rank is proved already (c = 0). ``tri``: tri_d,
    tri_e (m,) hold G's tridiagonal form already (:func:`tridiagonal`): the count of the small
    eigenvalues comes from it, without the QR's bound. Scratch: X
    (m, n), beta, idx, d, x (n,) as :func:`dlsik.clik._tree_fast.qr_null`; Bs (m, m) and the
    rows of S (>= 6, n) (n >= m)."""
    if proved and _free_count(free, n) == m:  # full rank on as many free joints as rows: no null space
        return 0
    nf, trq = qr_free(A, free, m, n, X, beta, idx, d)
    if nf < 0:
        return -1
    c = 0
    if not proved and (tri or not r_inv_frob2(X, d, m, x) * (RANK_RTOL * trq + 1e-300) < 1.0):
        tiny = RANK_RTOL * tr + 1e-300
        dt = tri_d
        et = tri_e
        if not tri:
            dt = S[0]
            et = S[1]
            tridiagonal(G, m, Bs, dt, et, S[2], S[3])
        c = sturm_count(dt, et, m, tiny)
        if c > 1 or (c == 1 and sturm_count(dt, et, m, GAP * tiny) != 1):
            return -1
    r = nf - m
    for k in range(r):  # Q e_(m + k): A's null space on the free joints
        for i in range(nf):
            x[i] = 1.0 if i == m + k else 0.0
        q_column(X, beta, idx, m, nf, n, x, Z, k)
    if c == 0:
        return r
    u = S[4]
    w = S[5]
    for i in range(m):
        u[i] = 1.0 / math.sqrt(m)
    ok = False
    for step in range(STEPS):
        if not _inverse_step(X, d, m, u, x):
            return -1
        if step > 0:
            mu, res = _residual(X, d, m, u, w)
            if mu > RANK_RTOL * tr + 1e-300:
                return -1
            if res <= 1e3 * 2.2e-16 * trq:
                ok = True
                break
    if not ok:
        return -1
    for i in range(nf):
        x[i] = u[i] if i < m else 0.0
    q_column(X, beta, idx, m, nf, n, x, Z, r)
    return r + 1
