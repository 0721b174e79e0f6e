"""Compiled null-space bases of the priority levels (docs/servo.md, "Priority").

The null space left to the levels below is kept as an orthonormal basis Z (n, r) rather than a
projector P = Z Z^T: a level with Jacobian J_i is then solved in r coordinates,

    B = J_i Z,   y = (B^T B + lam^2 I)^-1 B^T r_i,   dz = Z y

which equals Chiaverini's damped form P J_i^T (J_i P J_i^T + lam^2 I)^-1 r_i, at the cost of an
r x r eigenproblem (r = n - 6 for a single redundant frame task: 1 on a 7-joint arm).
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray
from dlsik.clik._sns import RANK_RTOL

__all__ = ["complement", "reduce_basis", "drop_joint"]

# a candidate direction is kept when its residual after orthogonalisation exceeds this norm
PICK_MIN = 1e-6


@nb.njit(cache=True, error_model="numpy")
def complement(A: FloatArray, Q: FloatArray, ev: FloatArray, tr: float, m: int, n: int, free: FloatArray,
               W: FloatArray, Z: FloatArray, t: FloatArray, Tc: FloatArray) -> int:
    """Orthonormal basis Z (n, r) of {x : A x = 0, x_j = 0 for joints not free}; returns r.

    A (m, n) has its non-free columns zeroed and A A^T = Q diag(ev) Q^T. The row space is
    w_i = A^T q_i / s_i (s_i^2 > RANK_RTOL tr), stored in the rows of W (m, n); the free unit vectors are
    then orthogonalised against W and the chosen columns, the largest residual first. Each
    candidate's residual is kept in Tc (n, n: row c for e_c) and only orthogonalised against the
    newest column at each pick: the same operations, in the same order, as orthogonalising it
    afresh against W and every chosen column, at O(n^2) per pick instead of O(n^2 (m + r)).
    """
    tiny = RANK_RTOL * tr + 1e-300
    k = 0
    for i in range(m):
        if ev[i] <= tiny:
            continue
        inv = 1.0 / math.sqrt(ev[i])
        for j in range(n):
            acc = 0.0
            for a in range(m):
                acc += A[a, j] * Q[a, i]
            W[k, j] = acc * inv
        k += 1
    nfree = 0
    for j in range(n):
        nfree += int(free[j] != 0.0)
    want = nfree - k
    if want > 0:
        for c in range(n):  # e_c less its components along W
            if free[c] == 0.0:
                continue
            for j in range(n):
                Tc[c, j] = 1.0 if j == c else 0.0
            for i in range(k):
                d = 0.0
                for j in range(n):
                    d += W[i, j] * Tc[c, j]
                for j in range(n):
                    Tc[c, j] -= d * W[i, j]
    r = 0
    while r < want:
        best = -1
        best_norm = PICK_MIN
        if r > 0:  # the column chosen last, contiguous
            for j in range(n):
                t[j] = Z[j, r - 1]
        for c in range(n):
            if free[c] == 0.0:
                continue
            if r > 0:  # less its component along the column chosen last
                d = 0.0
                for j in range(n):
                    d += t[j] * Tc[c, j]
                for j in range(n):
                    Tc[c, j] -= d * t[j]
            nrm = 0.0
            for j in range(n):
                nrm += Tc[c, j] * Tc[c, j]
            nrm = math.sqrt(nrm)
            if nrm > best_norm:
                best_norm = nrm
                best = c
        if best < 0:
            break
        for j in range(n):
            t[j] = Tc[best, j]
        _residual_vec(t, W, k, Z, r, n)  # a second pass: orthogonal to rounding
        nrm = 0.0
        for j in range(n):
            nrm += t[j] * t[j]
        nrm = math.sqrt(nrm)
        for j in range(n):
            Z[j, r] = t[j] / nrm
        r += 1
    return r


@nb.njit(cache=True, error_model="numpy")
def _project_out(t: FloatArray, W: FloatArray, k: int, n: int) -> None:
    """t <- t less its components along the rows W[:k], one after the other."""
    for i in range(k):
        d = 0.0
        for j in range(n):
            d += W[i, j] * t[j]
        for j in range(n):
            t[j] -= d * W[i, j]


@nb.njit(cache=True, error_model="numpy")
def _residual_vec(t: FloatArray, W: FloatArray, k: int, Z: FloatArray, r: int, n: int) -> None:
    _project_out(t, W, k, n)
    for i in range(r):
        d = 0.0
        for j in range(n):
            d += Z[j, i] * t[j]
        for j in range(n):
            t[j] -= d * Z[j, i]


@nb.njit(cache=True, error_model="numpy")
def reduce_basis(Z: FloatArray, r: int, V: FloatArray, ev: FloatArray, ref: float, n: int, Z2: FloatArray) -> int:
    """Z <- Z V_null: keep the directions of the r-dim basis that the level did not use.

    V (r, r), ev (r,) is the eigen-decomposition of B^T B (B = J_i Z); a direction is unused
    when its eigenvalue is at most RANK_RTOL * ref (ref = |J_i|_F^2, the unprojected rows).
    Returns the new dimension.
    """
    tiny = RANK_RTOL * ref + 1e-300
    k = 0
    for i in range(r):
        if ev[i] > tiny:
            continue
        for j in range(n):
            acc = 0.0
            for a in range(r):
                acc += Z[j, a] * V[a, i]
            Z2[j, k] = acc
        k += 1
    for j in range(n):
        for i in range(k):
            Z[j, i] = Z2[j, i]
    return k


@nb.njit(cache=True, error_model="numpy")
def drop_joint(Z: FloatArray, r: int, n: int, j: int, w: FloatArray) -> int:
    """Z <- a basis of {x in span Z : x_j = 0} (a joint held by a lower level); returns r - 1.

    The null spaces are intersections of linear subspaces, so holding joint j only adds the
    constraint x_j = 0: with z = Z[j, :] / |Z[j, :]|, the Householder reflection H mapping z to
    e_1 gives Z H, whose first column is the only one with a j component; it is dropped.
    w (r,) is scratch.
    """
    nrm = 0.0
    for a in range(r):
        nrm += Z[j, a] * Z[j, a]
    nrm = math.sqrt(nrm)
    if nrm <= PICK_MIN:  # x_j is already (numerically) 0 on the whole basis
        return r
    for a in range(r):
        w[a] = Z[j, a] / nrm
    w[0] -= 1.0
    wn = 0.0
    for a in range(r):
        wn += w[a] * w[a]
    if wn > 0.0:  # Z <- Z (I - 2 w w^T / |w|^2)
        for i in range(n):
            acc = 0.0
            for a in range(r):
                acc += Z[i, a] * w[a]
            f = 2.0 * acc / wn
            for a in range(r):
                Z[i, a] -= f * w[a]
    for i in range(n):  # drop the first column
        for a in range(1, r):
            Z[i, a - 1] = Z[i, a]
    return r - 1
