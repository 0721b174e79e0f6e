"""Compiled shortcuts of the servo step for a main task of more than 6 rows (a tree's stacked
frame tasks, m0 = 6 k; docs/trees.md, "One compiled call per cycle").

A chain's step (m0 = 6) takes them too (its Gram matrix by the ordered sums of
:func:`dlsik.clik._sns.gram_rows`). The m0 x m0 eigen-decomposition of each SNS iteration is the
step's largest cost; with
an isotropic damping (every direction damped by the same lam^2) and a Gram matrix of full rank
the solve does not need the eigenvectors, only the smallest eigenvalue (for the schedule):

- the smallest eigenvalue alone (:func:`min_eig`: a Householder reduction to tridiagonal form,
  then Laguerre's iteration on its characteristic polynomial from below, each iterate proved
  below the smallest eigenvalue by Sturm's pivots), exact to about eps |G| as the Jacobi
  eigenvalues are, at a fraction of the cost of the Jacobi sweeps with their eigenvectors;
- the damped solve ``x = A^T (A A^T + lam^2 I)^-1 r`` takes the Cholesky factor of
  ``A A^T + lam^2 I`` (:func:`chol_factor`, :func:`chol_apply`), exact to rounding whatever the
  accuracy of the eigenvectors;
- in the SNS iterations after the first (a joint saturated: G loses a column's share), the
  eigenvalues are not needed at all when the bound lambda_min >= 1 / trace(G^-1) (from the
  Cholesky factor, :func:`chol_inv_frob2`) already puts the smallest singular value where the
  schedule gives its far-from-singular lam^2 (SigmaBand: sigma >= eps; VelocityBound:
  sigma >= |v| / qd_max; Constant: any): the schedule's value is then known exactly;
- the lower levels' null-space basis of the main task is the trailing columns of the
  Householder QR of the free columns of A^T (:func:`qr_null`), with a bound on the smallest
  eigenvalue of A A^T (1 / trace((A A^T)^-1)) that proves the full rank the QR needs; when it
  does not, the caller falls back to the eigen-decomposition (:func:`dlsik.clik._null.complement`).

Both give, to rounding, what the eigen-decomposition gives: the same damped solve, and a basis
of the same null space (the lower levels' solution does not depend on the basis chosen). The
shortcut's Gram matrix has its dot products reassociated (:func:`gram_fast`, :data:`FAST`, to
rounding: they vectorise).
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray
from dlsik.clik._sns import RANK_RTOL

__all__ = ["FAST", "MIN_EIG_STEPS", "NULL_COND", "chol_apply", "chol_apply2", "chol_factor", "chol_inv_frob2",
           "chol_null", "gram_fast", "min_eig", "q_column", "qr_free", "qr_null", "r_inv_frob2", "tridiagonal"]

# reassociation and contraction only (the dot products vectorise); NaN and infinity keep their
# meaning (the step tests finiteness)
FAST = {"reassoc", "contract", "nsz"}


@nb.njit(cache=True, error_model="numpy", fastmath=FAST)
def gram_fast(A: FloatArray, m: int, n: int, G: FloatArray) -> float:
    """:func:`dlsik.clik._sns.gram_rows` (G = A A^T, m x m, of the m x n block of A; returns
    trace(G)) with its dot products reassociated (to rounding)."""
    tr = 0.0
    for i in range(m):
        for j in range(i, m):
            acc = 0.0
            for k in range(n):
                acc += A[i, k] * A[j, k]
            G[i, j] = acc
            G[j, i] = acc
        tr += G[i, i]
    return tr


@nb.njit(cache=True, error_model="numpy")
def chol_factor(G: FloatArray, lam2: float, m: int, Lf: FloatArray) -> bool:
    """Lower Cholesky factor Lf (m, m) of G + lam2 I; False when a pivot is not positive."""
    for j in range(m):
        d = G[j, j] + lam2
        for k in range(j):
            d -= Lf[j, k] * Lf[j, k]
        if not d > 0.0:
            return False
        d = math.sqrt(d)
        Lf[j, j] = d
        inv = 1.0 / d
        for i in range(j + 1, m):
            acc = G[i, j]
            for k in range(j):
                acc -= Lf[i, k] * Lf[j, k]
            Lf[i, j] = acc * inv
    return True


@nb.njit(cache=True, error_model="numpy")
def chol_apply(A: FloatArray, Lf: FloatArray, r: FloatArray, m: int, n: int, y: FloatArray,
               out: FloatArray) -> None:
    """out (n,) = A^T (Lf Lf^T)^-1 r: the damped least-squares solution of A x = r."""
    for i in range(m):  # Lf z = r
        acc = r[i]
        for k in range(i):
            acc -= Lf[i, k] * y[k]
        y[i] = acc / Lf[i, i]
    for i in range(m - 1, -1, -1):  # Lf^T y = z
        acc = y[i]
        for k in range(i + 1, m):
            acc -= Lf[k, i] * y[k]
        y[i] = acc / Lf[i, i]
    for j in range(n):
        out[j] = 0.0
    for i in range(m):
        yi = y[i]
        for j in range(n):
            out[j] += A[i, j] * yi


@nb.njit(cache=True, error_model="numpy")
def chol_apply2(A: FloatArray, Lf: FloatArray, r: FloatArray, s: FloatArray, m: int, n: int, y: FloatArray,
                z: FloatArray, out: FloatArray, out2: FloatArray) -> None:
    """:func:`chol_apply` of two right-hand sides with one factor: out (n,) = A^T (Lf Lf^T)^-1 r
    and out2 (n,) = A^T (Lf Lf^T)^-1 s, each bit for bit as :func:`chol_apply` alone (the same
    operations in the same order), the two triangular solves' chains side by side. y, z (m,)
    are scratch."""
    for i in range(m):  # Lf y = r, Lf z = s
        acc = r[i]
        acc2 = s[i]
        for k in range(i):
            lik = Lf[i, k]
            acc -= lik * y[k]
            acc2 -= lik * z[k]
        d = Lf[i, i]
        y[i] = acc / d
        z[i] = acc2 / d
    for i in range(m - 1, -1, -1):  # Lf^T y = y, Lf^T z = z
        acc = y[i]
        acc2 = z[i]
        for k in range(i + 1, m):
            lki = Lf[k, i]
            acc -= lki * y[k]
            acc2 -= lki * z[k]
        d = Lf[i, i]
        y[i] = acc / d
        z[i] = acc2 / d
    for j in range(n):
        out[j] = 0.0
        out2[j] = 0.0
    for i in range(m):
        yi = y[i]
        zi = z[i]
        for j in range(n):
            aij = A[i, j]
            out[j] += aij * yi
            out2[j] += aij * zi


@nb.njit(cache=True, error_model="numpy")
def qr_free(A: FloatArray, free: FloatArray, m: int, n: int, X: FloatArray, beta: FloatArray, idx: FloatArray,
            d: FloatArray) -> tuple[int, float]:
    """The Householder QR of the free columns of A^T (nf, m) = Q R: returns (nf, tr), tr the sum of
    the squares of A's free entries; nf = -1 when nf < m or a column of A^T vanishes below its
    diagonal (no R). X (m, n) receives the reflectors (row k: H_k's vector on entries k .. nf - 1)
    and R above the diagonal (R[i, j] = X[j, i], i < j), d (m,) R's diagonal, beta (m,) the
    reflectors' 2 / |v|^2, idx (n,) the free joints' indices."""
    nf = 0
    tr = 0.0
    for j in range(n):
        if free[j] != 0.0:
            idx[nf] = j
            nf += 1
    if nf < m:
        return -1, tr
    for k in range(m):
        for c in range(nf):
            v = A[k, int(idx[c])]
            X[k, c] = v
            tr += v * v
    for k in range(m):  # reflector k on X[k, k:nf] (column k of A^T below the diagonal)
        nrm = 0.0
        for i in range(k, nf):
            nrm += X[k, i] * X[k, i]
        nrm = math.sqrt(nrm)
        if not nrm > 0.0:
            return -1, tr
        alpha = -nrm if X[k, k] >= 0.0 else nrm
        X[k, k] -= alpha  # v = x - alpha e_1, |v|^2 = 2 nrm (nrm + |x_0|)
        vv = 2.0 * nrm * (nrm + abs(X[k, k] + alpha))
        beta[k] = 2.0 / vv
        d[k] = alpha
        for j in range(k + 1, m):
            acc = 0.0
            for i in range(k, nf):
                acc += X[k, i] * X[j, i]
            f = beta[k] * acc
            for i in range(k, nf):
                X[j, i] -= f * X[k, i]
    return nf, tr


@nb.njit(cache=True, error_model="numpy")
def q_column(X: FloatArray, beta: FloatArray, idx: FloatArray, m: int, nf: int, n: int, x: FloatArray,
             Z: FloatArray, c: int) -> None:
    """Z[:, c] = Q x on the free joints (0 on the others): x (nf,) in the coordinates of
    :func:`qr_free`'s Q = H_0 H_1 ... H_(m-1), overwritten."""
    for k in range(m - 1, -1, -1):
        acc = 0.0
        for i in range(k, nf):
            acc += X[k, i] * x[i]
        f = beta[k] * acc
        for i in range(k, nf):
            x[i] -= f * X[k, i]
    for j in range(n):
        Z[j, c] = 0.0
    for i in range(nf):
        Z[int(idx[i]), c] = x[i]


@nb.njit(cache=True, error_model="numpy")
def qr_null(A: FloatArray, free: FloatArray, m: int, n: int, X: FloatArray, Z: FloatArray, beta: FloatArray,
            idx: FloatArray, d: FloatArray, x: FloatArray, proved: bool = False) -> int:
    """Orthonormal basis Z (n, r) of {x : A x = 0, x_j = 0 for joints not free}, r = nf - m, from
    the Householder QR of the free columns of A^T (nf, m): A^T = Q R, Z = Q[:, m:] on the free
    joints (:func:`qr_free`). Returns r, or -1 when A A^T (m x m, A's non-free columns zero) is
    not proved of full rank: lambda_min >= 1 / trace((A A^T)^-1) = 1 / |R^-1|_F^2 must exceed
    RANK_RTOL trace(A A^T) (the rank test of :func:`dlsik.clik._null.complement`). Scratch: X
    (m, n) the columns of A^T as rows (then the reflectors), beta, idx, d, x (n,). ``proved``:
    the caller has proved that full rank already (the servo step's SNS iteration of this A, with
    a margin of 1e3 over the test: :func:`chol_inv_frob2`'s bound or :func:`min_eig`): the bound
    is not formed again.
    """
    nf, tr = qr_free(A, free, m, n, X, beta, idx, d)
    if nf < 0:
        return -1
    if not proved and not r_inv_frob2(X, d, m, x) * (RANK_RTOL * tr + 1e-300) < 1.0:
        return -1
    r = nf - m
    for c in range(r):  # Q e_(m + c)
        for i in range(nf):
            x[i] = 1.0 if i == m + c else 0.0
        q_column(X, beta, idx, m, nf, n, x, Z, c)
    return r


# chol_null applies where trace(G) trace(G^-1) <= NULL_COND (so cond(G) <= NULL_COND): the
# projection's rounding stays far below the QR's rank test
NULL_COND = 1e6


@nb.njit(cache=True, error_model="numpy")
def chol_null(A: FloatArray, G: FloatArray, tr: float, free: FloatArray, m: int, n: int, Lf: FloatArray,
              Y: FloatArray, Z: FloatArray, x: FloatArray, s: FloatArray) -> int:
    """Z[:, 0]: the unit vector spanning {x : A x = 0, x_j = 0 for joints not free} when the free
    joints are m + 1 (one direction: a 7-joint arm under a 6-D task) and G = A A^T (m, m; trace
    ``tr``) is well conditioned (trace(G) trace(G^-1) <= NULL_COND). Returns 1, or -1 where it does
    not apply (the caller takes :func:`qr_null`).

    With G = L L^T and Y = L^-1 A, the projector on A's row space is A^T G^-1 A = Y^T Y, so
    z = e_k - Y^T Y e_k is A's null direction, from the free unit vector e_k that the row space
    leaves most of (the largest 1 - |Y e_k|^2, at least 1 / (m + 1): they add up to 1); it is
    projected once more (z -= Y^T (Y z)) and normalised. About a third of the QR's operations, in
    sums that do not wait on each other. Scratch: Lf (m, m) (the factor, then L^-1 in its upper
    triangle: :func:`chol_inv_frob2`), Y (m, n), x, s (m,)."""
    nf = 0
    for j in range(n):
        if free[j] != 0.0:
            nf += 1
    if nf != m + 1 or not chol_factor(G, 0.0, m, Lf):
        return -1
    if not chol_inv_frob2(Lf, m, x) * tr <= NULL_COND:
        return -1
    for i in range(m):  # Y = L^-1 A (L^-1[i, i] = x[i], L^-1[i, j] = Lf[j, i] for j < i)
        for k in range(n):
            acc = x[i] * A[i, k]
            for j in range(i):
                acc += Lf[j, i] * A[j, k]
            Y[i, k] = acc
    best = -1
    top = -math.inf
    for k in range(n):
        if free[k] == 0.0:
            continue
        acc = 0.0
        for i in range(m):
            acc += Y[i, k] * Y[i, k]
        if 1.0 - acc > top:
            top = 1.0 - acc
            best = k
    if not top >= 0.5 / nf:  # (rounding beyond the bound: the QR decides)
        return -1
    for j in range(n):  # z = e_best - Y^T Y e_best
        acc = 0.0
        for i in range(m):
            acc += Y[i, j] * Y[i, best]
        Z[j, 0] = ((1.0 if j == best else 0.0) - acc) if free[j] != 0.0 else 0.0
    for i in range(m):  # s = Y z
        acc = 0.0
        for j in range(n):
            acc += Y[i, j] * Z[j, 0]
        s[i] = acc
    nrm = 0.0
    for j in range(n):  # z -= Y^T s
        if free[j] == 0.0:
            continue
        acc = 0.0
        for i in range(m):
            acc += Y[i, j] * s[i]
        v = Z[j, 0] - acc
        Z[j, 0] = v
        nrm += v * v
    if not nrm > 0.25 / nf:
        return -1
    inv = 1.0 / math.sqrt(nrm)
    for j in range(n):
        Z[j, 0] *= inv
    return 1


@nb.njit(cache=True, error_model="numpy")
def r_inv_frob2(X: FloatArray, d: FloatArray, m: int, x: FloatArray) -> float:
    """|R^-1|_F^2 of :func:`qr_free`'s R, column by column (R[i, j] = X[j, i] above the
    diagonal, d[i] on it); x (m,) is scratch."""
    inv2 = 0.0
    for j in range(m):
        for i in range(j, -1, -1):  # R x = e_j
            acc = 1.0 if i == j else 0.0
            for k in range(i + 1, j + 1):
                acc -= X[k, i] * x[k]
            x[i] = acc / d[i]
            inv2 += x[i] * x[i]
    return inv2


@nb.njit(cache=True, error_model="numpy")
def chol_inv_frob2(Lf: FloatArray, m: int, x: FloatArray) -> float:
    """|Lf^-1|_F^2 = trace((Lf Lf^T)^-1): 1 / it bounds the smallest eigenvalue of Lf Lf^T from
    below (lambda_min >= 1 / sum_i 1 / lambda_i). x (m,) is scratch (the reciprocals of the
    diagonal); the strictly upper triangle of Lf (which a lower factor leaves unused) receives
    X = Lf^-1 below its diagonal, transposed (X[i, j] at Lf[j, i]).

    X row by row, X[i, j] = -(sum_{j <= k < i} Lf[i, k] X[k, j]) / Lf[i, i] for j < i and
    X[i, i] = 1 / Lf[i, i]: one division per row, and the sums of one row independent of each
    other (they run side by side), each reading rows of Lf."""
    tot = 0.0
    for i in range(m):
        inv = 1.0 / Lf[i, i]
        x[i] = inv
        tot += inv * inv
        for j in range(i):
            acc = Lf[i, j] * x[j]
            for k in range(j + 1, i):
                acc += Lf[i, k] * Lf[j, k]
            v = -acc * inv
            Lf[j, i] = v
            tot += v * v
    return tot


@nb.njit(cache=True, error_model="numpy")
def tridiagonal(G: FloatArray, m: int, B: FloatArray, d: FloatArray, e: FloatArray, v: FloatArray,
                w: FloatArray) -> None:
    """The symmetric m x m block of G reduced to tridiagonal form T = H^T G H by Householder
    reflections (eigenvalues kept, to rounding): d (m,) its diagonal, e[:m - 1] its off-diagonal.
    B (m, m) is overwritten (G's copy, reduced in place); v, w (m,) are scratch. The products
    run as row updates (no dot-product chains): p = B v by rows of the symmetric B, then
    B -= v w^T + w v^T with w = beta p - (beta^2 / 2) (p^T v) v."""
    for i in range(m):
        for j in range(m):
            B[i, j] = G[i, j]
    for k in range(m - 2):
        nrm = 0.0
        for i in range(k + 1, m):
            nrm += B[i, k] * B[i, k]
        nrm = math.sqrt(nrm)
        d[k] = B[k, k]
        x0 = B[k + 1, k]
        if not nrm > 0.0:
            e[k] = 0.0
            continue
        alpha = -nrm if x0 >= 0.0 else nrm
        for i in range(k + 1, m):
            v[i] = B[i, k]
        v[k + 1] = x0 - alpha  # v = x - alpha e_1, |v|^2 = 2 nrm (nrm + |x_0|)
        beta = 1.0 / (nrm * (nrm + abs(x0)))
        e[k] = alpha
        for i in range(k + 1, m):
            w[i] = 0.0
        for j in range(k + 1, m):  # w = B v (B symmetric: row j times v_j)
            vj = v[j]
            for i in range(k + 1, m):
                w[i] += B[j, i] * vj
        pv = 0.0
        for i in range(k + 1, m):
            w[i] *= beta
            pv += w[i] * v[i]
        h = 0.5 * beta * pv
        for i in range(k + 1, m):
            w[i] -= h * v[i]
        for i in range(k + 1, m):
            vi = v[i]
            wi = w[i]
            for j in range(k + 1, m):
                B[i, j] -= vi * w[j] + wi * v[j]
    if m >= 2:
        d[m - 2] = B[m - 2, m - 2]
        e[m - 2] = B[m - 1, m - 2]
    d[m - 1] = B[m - 1, m - 1]


# Laguerre steps of min_eig before it gives up (it converges cubically to a simple smallest
# eigenvalue; a cluster of k nearly equal ones costs a few more steps, each cutting the distance
# to it by a constant factor, until the iterate is within the cluster's width)
MIN_EIG_STEPS = 60


@nb.njit(cache=True, error_model="numpy")
def min_eig(G: FloatArray, m: int, B: FloatArray, d: FloatArray, e: FloatArray, v: FloatArray,
            w: FloatArray) -> float:
    """The smallest eigenvalue of the symmetric positive definite m x m block of G, without
    eigenvectors; -1.0 when it is not found (G not positive definite to rounding, or no
    convergence in MIN_EIG_STEPS steps): the caller then takes the eigen-decomposition.

    G is reduced to the tridiagonal T (:func:`tridiagonal`); then Laguerre's iteration on
    p(x) = det(T - x I) from x = 0: with s = sum_i 1 / (r_i - x) and h = sum_i 1 / (r_i - x)^2
    over the eigenvalues r_i, the step m / (s + sqrt((m - 1)(m h - s^2))) from an x below all
    of them stays below the smallest r_1 (p has real roots only), so the iterates climb
    monotonically to it. s, h and the proof that x lies below r_1 come from the pivots of
    T - x I = L D L^T (all positive, Sturm): D_i = (d_i - x) - e_(i-1)^2 / D_(i-1),
    s = -sum_i D_i' / D_i, h = sum_i ((D_i' / D_i)^2 - D_i'' / D_i). The result is exact to
    about the rounding of the reduction, eps |G|, as the Jacobi eigenvalues are.
    """
    tridiagonal(G, m, B, d, e, v, w)
    gn = 0.0  # |T| (Gershgorin): the pivots' rounding is about eps |T|; steps below it stop
    for i in range(m):
        gn = max(gn, abs(d[i]) + (abs(e[i - 1]) if i > 0 else 0.0) + (abs(e[i]) if i < m - 1 else 0.0))
    # Laguerre's exact step never passes r_1, and the computed one errs by about eps |T|: a pivot
    # lost at x > 0 (T - x I no longer positive definite to rounding) means x = r_1 to rounding
    x = 0.0
    for _ in range(MIN_EIG_STEPS):
        piv = d[0] - x
        if not piv > 0.0:
            return x if x > 0.0 else -1.0
        dp = -1.0
        dpp = 0.0
        qi = 1.0 / piv
        s = qi
        h = qi * qi
        for i in range(1, m):
            t = e[i - 1] * e[i - 1]
            tq2 = t * qi * qi
            dpp = tq2 * (dpp - 2.0 * dp * dp * qi)
            dp = -1.0 + tq2 * dp
            piv = (d[i] - x) - t * qi
            if not piv > 0.0:
                return x if x > 0.0 else -1.0
            qi = 1.0 / piv
            r = dp * qi
            s -= r
            h += r * r - dpp * qi
        step = m / (s + math.sqrt(max((m - 1) * (m * h - s * s), 0.0)))
        if not (step > 2.2e-16 * x and step > 1e-16 * gn):
            return x + step if step > 0.0 else x
        x += step
    return -1.0
