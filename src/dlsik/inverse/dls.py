"""Damped least squares with scheduled damping: :class:`DampedInverse` and its :class:`DlsStep`.

docs/theory.md sections 1-4 (Wampler 1986; Nakamura & Hanafusa 1986; Chiaverini, Siciliano &
Egeland 1994; Chiaverini, Egeland & Kanestrom 1991; Maciejewski & Klein 1988). Matrices in,
joint velocity out: J is any m x n matrix (m task rows, n joints, m, n >= 1).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np

from dlsik._typing import ArrayLike, FloatArray, IntArray
from dlsik.damping import Schedule, SigmaBand
from dlsik._compile import ensure
from dlsik.errors import InputError, RangeError, ShapeError
from dlsik.inverse._kernels import ERR_RANGE, ERR_SHAPE, PATH_SHARED, PATH_SVD, _SOLVE_SIG, dls_solve
from dlsik.inverse._layout import (
    F_BETA2,
    F_H,
    F_LAM2,
    F_P0,
    F_P1,
    F_RCOND,
    I_FALLBACKS,
    I_FILTERED,
    I_H,
    I_KIND,
    I_M,
    I_MA,
    I_N,
    I_NA,
    I_PATH,
    I_WEIGHTED,
    iw_size,
    ws_size,
)
from dlsik.singular import Estimator, ExactSVD, InverseIteration
from dlsik.singular.estimators import _busy
from dlsik.singular._pool import RowPool
from dlsik.validation import check_array, check_choice, check_scalar

__all__ = ["DampedInverse", "DlsStep", "Mode"]

Mode = Literal["isotropic", "filtered"]
MODES: tuple[str, ...] = ("isotropic", "filtered")
_new = object.__new__


@dataclass(frozen=True)
class DlsStep:
    """The result of one damped solve.

    Attributes:
        dq: joint velocity (n,) [rad/s or m/s per joint].
        lam2: the damping factor lam^2 used (filtered mode: the largest per-direction lam_i^2).
        sigma_est: the estimated smallest singular values of the (weighted) matrix, smallest
            first (c,) (all p = min(m, n) of them for ExactSVD and IncrementalSVD).
        sigma_min_exact: the exact s_min when the estimator is :class:`ExactSVD`, else None.
    """

    dq: FloatArray
    lam2: float
    sigma_est: FloatArray
    sigma_min_exact: float | None = None

    @property
    def sigma_min_est(self) -> float:
        """The estimated smallest singular value sigma_min_est = sigma_est[0]."""
        return float(self.sigma_est[0])

    @property
    def lam(self) -> float:
        """The damping factor lam = sqrt(lam2)."""
        return float(np.sqrt(self.lam2))


def _task_weights(weights: ArrayLike | None, task_weights: ArrayLike | None) -> ArrayLike | None:
    """``weights``, or the deprecated ``task_weights`` (with a DeprecationWarning); not both."""
    if task_weights is None:
        return weights
    if weights is not None:
        raise InputError("task_weights: the deprecated name of weights; got both weights= and task_weights=, "
                         "give weights= only")
    warnings.warn("DampedInverse(task_weights=) is deprecated: use weights= (the same keyword as solve_ik, "
                  "Clik and track)", DeprecationWarning, stacklevel=3)
    return task_weights


def _weights(value: ArrayLike | None, name: str) -> FloatArray | None:
    if value is None:
        return None
    w = check_array(value, name, [(None,)])
    if w.size == 0 or np.any(w < 0.0):
        raise InputError(f"{name}: expected a non-empty 1-D array of weights >= 0, got {w.tolist()}")
    if not np.any(w > 0.0):
        raise InputError(f"{name}: expected at least one positive weight, got {w.tolist()}")
    return w


def _range_error() -> RangeError:
    return RangeError(
        "J, v: expected input whose damped solve is representable in float64, got a result that "
        "overflows (dq, lam^2 or the estimate would be infinite) or a velocity bound that underflows; "
        "rescale J or v")


class DampedInverse:
    """The singularity-robust inverse dq = J#(lam) v with lam^2 scheduled on sigma estimates.

    Minimises |W (v - J dq)|^2 + lam^2 |Wq dq|^2 with Jt = W J Wq^+ (docs/theory.md section 3):
    dq = Wq^+ Jt^T (Jt Jt^T + lam^2 I)^-1 W v; the schedule runs on the estimated singular
    values of Jt. One compiled call per ``solve`` (estimate + schedule + Cholesky + two
    triangular solves). With :class:`~dlsik.singular.InverseIteration` the estimate of the
    current J is computed on the Cholesky factor of J J^T + lam_prev^2 I (two extra triangular
    solves per tracked value); when the schedule then gives the same lam^2 (outside the band,
    or at saturation) the solve reuses that factor (``last_path == "shared"``), otherwise it
    factors J J^T + lam^2 I once more (``"factor"``), so lam^2 is always the schedule of the
    current estimate. |Wq dq| <= |W v| / (2 lam) whenever lam > 0. When the damped matrix is
    numerically singular (lam = 0 at rank loss) or J is badly scaled (max |J_ij| outside
    [1e-50, 1e50]) the exact-SVD path is taken (``"svd"``, counted in ``fallbacks``).

    Args:
        schedule: the damping law (default ``SigmaBand(eps=0.04, lam_max=0.04)``).
        estimator: the sigma estimator (default ``InverseIteration(count=2)``); it holds the
            estimator's state, so give each inverse its own (and do not update it elsewhere
            while the inverse uses it).
        weights: the task weights diag(W) (m,), >= 0; a zero weight ignores that task
            coordinate (its row is left out, so it is not mistaken for a singularity):
            ``(1, 1, 1, 0, 0, 0)`` is position-only tracking, e.g. for an arm of fewer than 6
            joints. The same keyword as ``solve_ik(weights=)``, ``Clik(weights=)`` and
            ``track(weights=)``.
        joint_weights: diag(Wq) (n,), >= 0; Wq^+ is used (1/w_j: a larger weight moves the
            joint less), and w_j = 0 freezes joint j (its column is left out, dq_j = 0).
            Singular values, and the VelocityBound schedules, refer to Jt and Wq dq.
        mode: ``"isotropic"`` (lam^2 I) or ``"filtered"`` (only the estimated directions with s
            inside the band are damped, each by its own s, plus the floor beta^2 I).
        beta: isotropic floor of the filtered mode (beta^2 << lam_max^2).
        rcond: truncation, relative to s_1, of the pseudoinverse used when the damped matrix is
            singular (lam = 0 at rank loss).
        task_weights: the former name of ``weights``, deprecated (a DeprecationWarning; the same
            behaviour); giving both raises InputError.

    Range: every result is finite (and within the velocity bound on the exact-SVD path), or
    ``solve`` raises :class:`~dlsik.errors.RangeError` (finite input whose result would
    overflow, e.g. |v| near 1e308). Threads: an inverse and its estimator carry state, so
    each belongs to one thread at a time; concurrent use raises
    :class:`~dlsik.errors.ConcurrentUseError` (one inverse per thread; a Robot may be shared).
    """

    def __init__(
        self,
        schedule: Schedule | None = None,
        estimator: Estimator | None = None,
        weights: ArrayLike | None = None,
        joint_weights: ArrayLike | None = None,
        mode: Mode = "isotropic",
        *,
        beta: float = 1e-3,
        rcond: float = 1e-10,
        task_weights: ArrayLike | None = None,
    ) -> None:
        self.schedule: Schedule = SigmaBand(eps=0.04, lam_max=0.04) if schedule is None else schedule
        self.estimator: Estimator = InverseIteration(count=2) if estimator is None else estimator
        if not isinstance(self.schedule, Schedule):
            raise InputError(f"schedule: expected a dlsik.damping schedule, got {type(schedule).__name__}")
        if not isinstance(self.estimator, Estimator):
            raise InputError(f"estimator: expected a dlsik.singular estimator, got {type(estimator).__name__}")
        self.mode: Mode = check_choice(mode, "mode", MODES)
        if self.mode == "filtered" and not self.schedule.per_direction:
            raise InputError(
                f"mode='filtered' needs a schedule with a per-direction law (SigmaBand, Constant); "
                f"got {type(self.schedule).__name__}"
            )
        self.beta = check_scalar(beta, "beta", low=0.0, high=1e100)
        self.rcond = check_scalar(rcond, "rcond", low=0.0, high=1.0)
        self._tw = _weights(_task_weights(weights, task_weights), "weights")
        jw = _weights(joint_weights, "joint_weights")
        self._jwi = None if jw is None else np.where(jw > 0.0, 1.0 / np.where(jw > 0.0, jw, 1.0), 0.0)
        self._exact = isinstance(self.estimator, ExactSVD)
        self._shape: tuple[int, int] = (-1, -1)
        self._vshape: tuple[int] = (-1,)
        self._iw: IntArray = np.full(I_H, -1, dtype=np.int64)
        self._ibuf: IntArray = self._iw
        self._ws: FloatArray = np.zeros(0)
        self._buf: FloatArray = self._ws
        self._est: FloatArray = self.estimator._est
        self._fallbacks = 0
        self._dq_pool = RowPool(1)
        self._sig_pool = RowPool(1)
        self._dq_rows = self._dq_pool.rows
        self._sig_rows = self._sig_pool.rows
        self._lock = self.estimator._lock  # one lock for the inverse and its estimator
        ensure(dls_solve, _SOLVE_SIG)

    # -- state -------------------------------------------------------------------------------
    def _allocate(self, m: int, n: int) -> None:
        if self._tw is not None and self._tw.shape[0] != m:
            raise ShapeError(f"J: expected {self._tw.shape[0]} rows to match weights, got {m}")
        if self._jwi is not None and self._jwi.shape[0] != n:
            raise ShapeError(f"J: expected {self._jwi.shape[0]} columns to match joint_weights, got {n}")
        if self._shape[0] > 0:
            self._fallbacks += int(self._iw[I_FALLBACKS])
        tw = np.ones(m) if self._tw is None else self._tw
        jwi = np.ones(n) if self._jwi is None else self._jwi
        rows = np.flatnonzero(tw > 0.0)
        cols = np.flatnonzero(jwi > 0.0)
        ma, na = rows.size, cols.size
        isize, size = iw_size(ma, na), ws_size(ma, na)
        self.estimator._state_for(ma, na, prefix=(isize, size))
        ibuf, buf = self.estimator._ibuf, self.estimator._buf
        iw, ws = ibuf[:isize], buf[:size]
        iw[:] = 0
        ws[:] = 0.0
        iw[I_M], iw[I_N], iw[I_MA], iw[I_NA] = m, n, ma, na
        iw[I_KIND] = self.schedule._kind
        iw[I_FILTERED] = self.mode == "filtered"
        iw[I_WEIGHTED] = not (self._tw is None and self._jwi is None)
        iw[I_H : I_H + ma] = rows
        iw[I_H + ma : I_H + ma + na] = cols
        ws[F_P0], ws[F_P1] = self.schedule._params()
        ws[F_BETA2] = self.beta**2
        ws[F_RCOND] = self.rcond
        ws[F_H : F_H + ma] = tw[rows]
        ws[F_H + ma : F_H + ma + na] = jwi[cols]
        self._iw, self._ws = iw, ws
        self._ibuf, self._buf = ibuf, buf
        self._shape = (m, n)
        self._est = self.estimator._est
        self.estimator._mark_fresh()
        self._dq_pool = RowPool(n)
        self._sig_pool = RowPool(self.estimator._values(min(ma, na)))
        self._dq_rows = self._dq_pool.rows
        self._sig_rows = self._sig_pool.rows

    def reset(self) -> None:
        """Forget the estimator's memory and the last damping; the next solve re-seeds (full SVD)."""
        if not self._lock.acquire(False):
            raise _busy(self)
        try:
            self.estimator._mark_fresh()
            if self._shape[0] > 0:
                self._ws[F_LAM2] = 0.0
        finally:
            self._lock.release()

    # -- solve -------------------------------------------------------------------------------
    def solve(self, J: ArrayLike, v: ArrayLike) -> DlsStep:
        """dq for the Jacobian-like matrix J (m, n) and the commanded twist v (m,).

        Raises:
            ShapeError: J is not a non-empty 2-D array, v does not have m entries, or the
                weights do not fit J.
            NonFiniteError: J or v holds NaN or infinity.
            RangeError: finite input whose result is not representable in float64.
            ConcurrentUseError: another thread is inside this inverse (or its estimator).
        """
        lock = self._lock
        if not lock.acquire(False):
            raise _busy(self)
        try:
            return self._solve(J, v)
        finally:
            lock.release()

    def _solve(self, J: ArrayLike, v: ArrayLike) -> DlsStep:
        rows = self._dq_rows
        dq = rows.pop() if rows else self._dq_pool.take()
        rows = self._sig_rows
        sig = rows.pop() if rows else self._sig_pool.take()
        try:
            lam2 = dls_solve(J, v, self._ibuf, self._buf, dq, sig)
        except TypeError:  # not C-contiguous float64 arrays: coerce and retry
            lam2 = ERR_SHAPE
        if lam2 < 0.0:
            if lam2 == ERR_RANGE:
                raise _range_error()
            return self._solve_slow(J, v)
        step = _new(DlsStep)
        d = step.__dict__
        d["dq"] = dq
        d["lam2"] = lam2
        d["sigma_est"] = sig
        if self._exact:  # else the class default None
            d["sigma_min_exact"] = sig[0]
        return step

    def _solve_slow(self, J: ArrayLike, v: ArrayLike) -> DlsStep:
        Jc = check_array(J, "J", [(None, None)])
        if Jc.shape[0] < 1 or Jc.shape[1] < 1:
            raise ShapeError(f"J: expected at least one row and one column, got shape {Jc.shape}")
        vc = check_array(v, "v", [(Jc.shape[0],)])
        if Jc.shape != self._shape or self.estimator._est is not self._est:
            self._allocate(*Jc.shape)
        dq = self._dq_pool.take()
        sig = self._sig_pool.take()
        lam2 = dls_solve(Jc, vc, self._ibuf, self._buf, dq, sig)
        if lam2 == ERR_RANGE:
            raise _range_error()
        if lam2 < 0.0:  # cannot happen after validation and allocation
            raise AssertionError(f"dls_solve failed with code {lam2}")
        return DlsStep(dq=dq, lam2=lam2, sigma_est=sig,
                       sigma_min_exact=float(sig[0]) if self._exact else None)

    @property
    def weights(self) -> FloatArray | None:
        """The task weights diag(W) (m,) (a read-only copy), or None when unweighted."""
        if self._tw is None:
            return None
        w = self._tw.copy()
        w.setflags(write=False)
        return w

    # -- diagnostics -------------------------------------------------------------------------
    @property
    def reseeds(self) -> int:
        """Re-seeds of the estimator (self-check failures) so far."""
        return self.estimator.reseeds

    @property
    def fallbacks(self) -> int:
        """Solves that took the truncated-SVD path (damped matrix numerically singular)."""
        cur = int(self._iw[I_FALLBACKS]) if self._shape[0] > 0 else 0
        return int(self._fallbacks + cur)

    @property
    def last_path(self) -> str:
        """How the last solve factored: 'shared' (the estimator's factor), 'factor' or 'svd'."""
        if self._shape[0] < 0:
            return "none"
        path = int(self._iw[I_PATH])
        return "shared" if path == PATH_SHARED else "svd" if path == PATH_SVD else "factor"

    def __repr__(self) -> str:
        return (f"DampedInverse(schedule={self.schedule!r}, estimator={self.estimator!r}, "
                f"mode={self.mode!r})")

