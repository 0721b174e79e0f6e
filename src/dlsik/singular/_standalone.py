"""The standalone estimator update kernel and the guards of the stateful objects.

``_nb_update`` is what ``Estimator.update`` runs when the estimator is used on its own (a
:class:`dlsik.DampedInverse` updates its estimator inside its own compiled solve instead).
It is compiled on the first standalone update, for one signature only (see
:mod:`dlsik._compile`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from dlsik._compile import ensure
from dlsik._typing import FloatArray, IntArray
from dlsik.errors import ConcurrentUseError, RangeError
from dlsik.singular._kernels import estimate
from dlsik.singular._layout import E_M, E_N, E_OUT, E_READY, est_blocks
from dlsik.singular._linalg import gram
from dlsik.singular._views import all_finite

__all__ = ["SCALE_LOW", "SCALE_HIGH"]

# Outside this range of max |J_ij| an update falls back to the exact SVD (squares would
# over/underflow); the damped solve uses the same range.
SCALE_LOW, SCALE_HIGH = 1e-50, 1e50

_UPDATE_SIG = nb.float64(nb.float64[:, ::1], nb.int64[::1], nb.float64[::1], nb.float64[::1])


@nb.njit(cache=True, error_model="numpy")
def _nb_update(J: FloatArray, ie: IntArray, est: FloatArray, out: FloatArray) -> float:
    """Standalone update of the state (``ie``, ``est``); out[:c] <- the estimate.

    Returns c, or -1 (non-finite J), -2 (shape), -3 (an estimate not representable: J's
    entries so large that even the SVD overflows).
    """
    m, n = J.shape
    if m != ie[E_M] or n != ie[E_N] or out.shape[0] != ie[E_OUT]:
        return -2.0
    if not all_finite(J):
        return -1.0
    p = min(m, n)
    s = est_blocks(est, m, n)
    A = s.A
    Kb = s.K
    K = J
    if m > n:
        for i in range(m):
            for j in range(n):
                Kb[j, i] = J[i, j]
        K = Kb
    sigma = s.sigma
    amax = 0.0
    for i in range(m):
        for j in range(n):
            amax = max(amax, abs(J[i, j]))
    if amax > 0.0 and not (SCALE_LOW < amax < SCALE_HIGH):  # J J^T could over/underflow
        s = np.linalg.svd(K, full_matrices=False)[1]
        c = ie[E_OUT]
        for i in range(c):
            out[i] = s[p - 1 - i]
        ie[E_READY] = 0  # re-seed on the next update
        return _checked(out, c)
    tr = gram(K, A)
    c, _ = estimate(J, K, A, tr, s.L, 0.0, ie, est)
    for i in range(c):
        out[i] = sigma[i]
    return _checked(out, c)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _checked(out: FloatArray, c: int) -> float:
    """c, or -3 when an estimate is not a finite number >= 0."""
    for i in range(c):
        if not (0.0 <= out[i] <= 1.7976931348623157e308):
            return -3.0
    return float(c)


_ERR_RANGE = -3.0
_READY: list[bool] = []  # non-empty once _nb_update is compiled (lazily: a DampedInverse never needs it)


def _ready() -> None:
    ensure(_nb_update, _UPDATE_SIG)
    _READY.append(True)


def _range_error() -> RangeError:
    return RangeError("J: expected entries whose singular values are representable in float64 "
                      "(|J_ij| up to about 1e300), got a matrix whose estimate overflows")


def _busy(obj: object) -> ConcurrentUseError:
    return ConcurrentUseError(
        f"{type(obj).__name__}: used by two threads at once; it carries state from one call to the "
        f"next, so give each thread its own (Robot and schedules may be shared)")
