"""On-line estimators of the smallest singular values of a matrix (docs/theory.md section 4).

Each estimator is a small stateful object (docs/architecture.md rule 1):

- ``reset(J)`` seeds it from one full SVD and returns the estimate;
- ``update(J)`` advances it to a new J and returns the estimated smallest singular values,
  smallest first, as a 1-D array;
- a self-check after every update re-seeds from a full SVD when it fails; ``reseeds`` counts
  those re-seeds (the first seed is not counted).

J is any m x n matrix (m, n >= 1); there are p = min(m, n) singular values. The estimators
never see a robot. When an estimator is given to :class:`dlsik.DampedInverse`, the inverse
updates it inside its own compiled call (for inverse iteration the Cholesky factor of the
damped matrix J J^T + lam^2 I is shared with the solve); use one estimator per inverse.

Threads: an estimator carries memory from one update to the next, so it belongs to one
thread at a time. Two threads inside ``update``/``reset`` of the same estimator (or of the
inverse that owns it) at once raise :class:`~dlsik.errors.ConcurrentUseError`; give each
thread its own estimator and inverse.
"""

from __future__ import annotations

import threading

import numpy as np

from dlsik._typing import ArrayLike, FloatArray, IntArray
from dlsik.errors import InputError
from dlsik.singular._kernels import EXACT, INCREMENTAL, INVERSE_ITERATION
from dlsik.singular._layout import (
    E_COUNT,
    E_INTS,
    E_ITERS,
    E_KIND,
    E_M,
    E_N,
    E_OUT,
    E_READY,
    E_RESEEDS,
    E_SWEEPS,
    F_CERT_TOL,
    F_CHECK,
    F_CHECK_TOL,
    F_H,
    est_size,
    head_blocks,
)
from dlsik.singular._pool import RowPool
from dlsik.singular._standalone import (  # noqa: F401 - SCALE_* and _nb_update are used by callers
    _ERR_RANGE,
    _READY,
    SCALE_HIGH,
    SCALE_LOW,
    _busy,
    _nb_update,
    _range_error,
    _ready,
)
from dlsik.validation import check_array, check_int, check_scalar

__all__ = ["Estimator", "ExactSVD", "IncrementalSVD", "InverseIteration"]


def _unallocated() -> tuple[IntArray, FloatArray]:
    """Header-only state arrays that match no shape (so the compiled update reports -2)."""
    ie = np.zeros(E_INTS, dtype=np.int64)
    ie[E_M] = ie[E_N] = -1
    return ie, np.zeros(F_H)


class Estimator:
    """Common machinery: the state arrays, shape handling, reset/update, the re-seed count."""

    _kind: int = EXACT

    def __init__(self, *, count: int = 0, iterations: int = 1, check_tol: float = 1e-3,
                 max_sweeps: int = 1, certify: float = 0.0) -> None:
        self._count = count
        self._certify = certify
        self._iterations = iterations
        self._check_tol = check_tol
        self._max_sweeps = max_sweeps
        self._ie, self._est = _unallocated()
        self._shape: tuple[int, int] = (0, 0)
        self._reseeds = 0
        self._pool = RowPool(1)
        self._ibuf: IntArray = self._ie
        self._buf: FloatArray = self._est
        self._prefix = (0, 0)
        self._lock = threading.Lock()  # detects use by two threads at once (never waits)

    # -- state -------------------------------------------------------------------------------
    def _state_for(self, m: int, n: int, *, prefix: tuple[int, int] = (0, 0)) -> FloatArray:
        """The state arrays for an m x n matrix (allocated, unseeded, on a shape change).

        With ``prefix`` = (ints, floats) != (0, 0) the state is (re)allocated as the tails of
        one int64 buffer ``self._ibuf`` and one float64 buffer ``self._buf`` whose first entries
        belong to the caller (the damped inverse keeps its own state there, so its compiled
        solve takes one array of each type for both).
        """
        if self._shape != (m, n) or prefix != self._prefix:
            self._reseeds = int(self._ie[E_RESEEDS])
            ibuf = np.zeros(prefix[0] + E_INTS, dtype=np.int64)
            buf = np.zeros(prefix[1] + est_size(m, n))
            ie = ibuf[prefix[0]:]
            est = buf[prefix[1]:]
            self._ibuf, self._buf = ibuf, buf
            self._prefix = prefix
            ie[E_KIND] = self._kind
            ie[E_COUNT] = self._count
            ie[E_ITERS] = self._iterations
            ie[E_SWEEPS] = self._max_sweeps
            ie[E_RESEEDS] = self._reseeds
            ie[E_M], ie[E_N] = m, n
            p = min(m, n)
            ie[E_OUT] = self._values(p)
            est[F_CHECK_TOL] = self._check_tol
            est[F_CERT_TOL] = self._certify
            self._pool = RowPool(self._values(p))
            Q, V = head_blocks(est, m, n)[:2]
            Q[:] = np.eye(p)[:, ::-1]
            V[:] = np.eye(n)
            self._ie, self._est = ie, est
            self._shape = (m, n)
        return self._est

    def _values(self, p: int) -> int:
        """How many values an update returns for p = min(m, n)."""
        return p if self._kind != INVERSE_ITERATION else min(self._count, p)

    def _mark_fresh(self) -> None:
        self._ie[E_READY] = 0

    # -- public ------------------------------------------------------------------------------
    def reset(self, J: ArrayLike) -> FloatArray:
        """Seed from one full SVD of J (m, n); returns the smallest singular values, ascending.

        Raises:
            ShapeError, NonFiniteError: as :meth:`update`.
            RangeError: J's singular values are not representable (entries near 1e308).
            ConcurrentUseError: another thread is inside this estimator.
        """
        if not self._lock.acquire(False):
            raise _busy(self)
        try:
            Jc = self._coerce(J)
            self._mark_fresh()
            return self._run(Jc)
        finally:
            self._lock.release()

    def update(self, J: ArrayLike) -> FloatArray:
        """Advance to J (m, n); returns the estimated smallest singular values, ascending.

        A change of shape re-seeds from a full SVD (not counted as a re-seed).

        Raises:
            ShapeError: J is not a non-empty 2-D array.
            NonFiniteError: J holds NaN or infinity.
            RangeError: J's singular values are not representable (entries near 1e308).
            ConcurrentUseError: another thread is inside this estimator.
        """
        if not self._lock.acquire(False):
            raise _busy(self)
        try:
            if not _READY:  # first standalone update in this process: compile for one signature
                _ready()
            rows = self._pool.rows  # a fresh row without a method call (the hot path)
            out = rows.pop() if rows else self._pool.take()
            try:
                code = _nb_update(J, self._ie, self._est, out)
            except TypeError:  # another layout or dtype: coerce at the boundary (one signature)
                code = -2.0
            if code > 0.0:
                return out
            if code == _ERR_RANGE:
                raise _range_error()
            return self._run(self._coerce(J))
        finally:
            self._lock.release()

    def _coerce(self, J: ArrayLike) -> FloatArray:
        Jc = check_array(J, "J", [(None, None)])
        self._check_nonempty(Jc)
        self._state_for(*Jc.shape)
        return Jc

    def _run(self, Jc: FloatArray) -> FloatArray:
        if not _READY:
            _ready()
        out = self._pool.take()
        if _nb_update(Jc, self._ie, self._est, out) == _ERR_RANGE:
            raise _range_error()
        return out

    @staticmethod
    def _check_nonempty(J: FloatArray) -> None:
        if J.shape[0] < 1 or J.shape[1] < 1:
            raise InputError(f"J: expected at least one row and one column, got shape {J.shape}")

    @property
    def reseeds(self) -> int:
        """How many times the self-check failed and a full SVD re-seeded the estimate."""
        return int(self._ie[E_RESEEDS])

    @property
    def last_check(self) -> float:
        """The self-check quantity of the last update (residual or column cosine; 0 after a seed)."""
        return float(self._est[F_CHECK])

    @property
    def sigma_est(self) -> FloatArray:
        """The current estimate (ascending), empty before the first update."""
        if self._shape[0] == 0 or self._ie[E_READY] == 0:
            return np.zeros(0)
        m, n = self._shape
        return head_blocks(self._est, m, n)[2][: self._values(min(m, n))].copy()

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class ExactSVD(Estimator):
    """The exact singular values from a full SVD every update (the reference; never re-seeds)."""

    _kind = EXACT

    def __init__(self) -> None:
        super().__init__(count=0)


class IncrementalSVD(Estimator):
    """Warm-started one-sided Jacobi SVD (Maciejewski & Klein 1989; docs/theory.md section 4).

    Keeps V (n, n) from the last update; B = J V; Jacobi rotations orthogonalise the columns of
    B (and rotate V); then s_i = |b_i|. Returns all p = min(m, n) values, smallest first.

    Args:
        check_tol: self-check: the largest normalised inner product |b_i . b_j| / (|b_i| |b_j|)
            seen in the last sweep must not exceed it, else another sweep (up to
            ``max_sweeps``), then a re-seed from a full SVD.
        max_sweeps: sweeps allowed per update before the re-seed.
    """

    _kind = INCREMENTAL

    def __init__(self, *, check_tol: float = 1e-2, max_sweeps: int = 2) -> None:
        tol = check_scalar(check_tol, "check_tol", low=0.0, low_open=True, high=1.0)
        sweeps = check_int(max_sweeps, "max_sweeps", low=1)
        super().__init__(check_tol=tol, max_sweeps=sweeps)

    def __repr__(self) -> str:
        return f"IncrementalSVD(check_tol={self._check_tol}, max_sweeps={self._max_sweeps})"


class InverseIteration(Estimator):
    """Inverse iteration on the damped matrix M = J J^T + lam^2 I (docs/theory.md section 4).

    With M = L L^T: W = M^-1 Q (two triangular solves per tracked value), orthonormalise, and
    the Rayleigh-Ritz problem Q^T J J^T Q gives the estimates. ``count=2`` tracks the two
    smallest values as a block (2x2 Rayleigh-Ritz), which survives a crossing of s_{m-1}
    and s_m where the one-value estimate locks onto the wrong direction.

    Args:
        count: how many of the smallest values to track (1 or 2; at most min(m, n)).
        iterations: inverse-iteration steps per update.
        check_tol: self-check: the residual |J J^T q - s^2 q| of each Ritz pair must not exceed
            check_tol * |J|_F^2, else the estimate is re-seeded from a full SVD. A residual test
            cannot see a vector that has locked onto the wrong eigenvector (``count=1`` at a
            crossing, or after a jump of J): the certificate can.
        certify: relative accuracy r that every update proves (default 1e-6), or 0 to skip the
            proof. The estimate s of sigma_min is a Rayleigh quotient, so s >= sigma_min always;
            a Cholesky factorisation of J J^T - s^2 / (1 + r)^2 I that succeeds proves
            s - sigma_min < r sigma_min (Sylvester's law of inertia), one extra p x p
            factorisation per update. When it fails, up to 4 more inverse iterations are tried
            (a lagging estimate usually certifies after them), then a full SVD re-seeds it.
            The proof has a price for ``count=1`` where s_{m-1} is near s_m: on an IRb2000 path
            with s_5/s_6 = 1.2 and 0.004 rad per sample it re-seeds on 57 of 100 samples (the
            one vector lags by up to 2.6e-4), where ``count=2`` needs none; a looser
            ``certify=1e-4`` re-seeds on none there.
            Below sigma_min^2 of about 1e-14 |J|_F^2 rounding sets the bound instead of r.
            ``certify=0`` is the uncertified scheme (the paper's era), whose one-value
            estimate can lock onto the wrong singular value unseen.
    """

    _kind = INVERSE_ITERATION

    def __init__(self, count: int = 1, *, iterations: int = 1, check_tol: float = 1e-3,
                 certify: float = 1e-6) -> None:
        cnt = check_int(count, "count", low=1, high=2)
        its = check_int(iterations, "iterations", low=1)
        tol = check_scalar(check_tol, "check_tol", low=0.0, low_open=True)
        cert = check_scalar(certify, "certify", low=0.0, high=0.1)
        super().__init__(count=cnt, iterations=its, check_tol=tol, certify=cert)

    @property
    def count(self) -> int:
        """How many of the smallest singular values are tracked."""
        return self._count

    def __repr__(self) -> str:
        return (f"InverseIteration(count={self._count}, iterations={self._iterations}, "
                f"check_tol={self._check_tol}, certify={self._certify})")
