"""The estimator's state: an integer header, a float header and named blocks (docs/architecture.md).

An estimator for an m x n matrix (p = min(m, n), r = max(m, n)) keeps two arrays:

- ``ie`` (int64, length ``E_INTS``): kind, count, iterations, sweeps, re-seed counter, ready
  flag, shape (m, n) and the number of values an update returns (the ``E_*`` indices);
- ``est`` (float64, length :func:`est_size`): the float header (the ``F_*`` indices: check
  tolerance, certificate tolerance, last self-check) and then the blocks of :class:`EstBlocks`,
  in that order.

A damped inverse keeps its own state in front of these, in the same two allocations
(:mod:`dlsik.inverse._layout`), so that its compiled solve takes one array of each type.
Kernels read the blocks by name: ``s = est_blocks(est, m, n)``, then ``s.Q``, ``s.sigma``.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb

from dlsik._typing import FloatArray
from dlsik.singular._views import view1, view2

__all__ = ["EstBlocks", "est_blocks", "est_size", "head_blocks", "E_INTS", "F_H"]  # and the E_* / F_* indices

# integer header (ie)
E_KIND, E_COUNT, E_ITERS, E_SWEEPS, E_RESEEDS, E_READY, E_M, E_N, E_OUT = range(9)
E_INTS = 9
# float header (est)
F_CHECK_TOL, F_CERT_TOL, F_CHECK = range(3)
F_H = 4  # blocks start here (a multiple of 4 entries: 32-byte offsets, as the allocation's)


class EstBlocks(NamedTuple):
    """Views into ``est`` (C-contiguous), in storage order.

    Q (p, p): the tracked Gram-space directions, smallest value first; V (n, n): the
    incremental SVD's right rotations; sigma (p,): the estimated singular values, ascending;
    then scratch: y (p,), AQ (p, 2), A (p, p), L (p, p), K (p, r), B (m, n), S (p, p) (the
    certificate's factor).
    """

    Q: FloatArray
    V: FloatArray
    sigma: FloatArray
    y: FloatArray
    AQ: FloatArray
    A: FloatArray
    L: FloatArray
    K: FloatArray
    B: FloatArray
    S: FloatArray


def est_size(m: int, n: int) -> int:
    """Length of ``est`` for an m x n matrix (header and blocks)."""
    p, r = min(m, n), max(m, n)
    return F_H + p * p + n * n + p + p + 2 * p + p * p + p * p + p * r + m * n + p * p


@nb.njit(cache=True, error_model="numpy", inline="always")
def est_blocks(est: FloatArray, m: int, n: int) -> EstBlocks:
    """The named blocks of ``est`` for an m x n matrix (views: writing them writes ``est``)."""
    p = min(m, n)
    r = max(m, n)
    o = F_H
    Q = view2(est, o, p, p)
    o += p * p
    V = view2(est, o, n, n)
    o += n * n
    sigma = view1(est, o, p)
    o += p
    y = view1(est, o, p)
    o += p
    AQ = view2(est, o, p, 2)
    o += 2 * p
    A = view2(est, o, p, p)
    o += p * p
    L = view2(est, o, p, p)
    o += p * p
    K = view2(est, o, p, r)
    o += p * r
    B = view2(est, o, m, n)
    o += m * n
    return EstBlocks(Q, V, sigma, y, AQ, A, L, K, B, view2(est, o, p, p))


def head_blocks(est: FloatArray, m: int, n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(Q, V, sigma) of :func:`est_blocks`, from Python (NumPy views: seeding, ``sigma_est``)."""
    p = min(m, n)
    o = F_H
    Q = est[o : o + p * p].reshape(p, p)
    o += p * p
    V = est[o : o + n * n].reshape(n, n)
    o += n * n
    return Q, V, est[o : o + p]
