"""Damping schedules: the damping factor lam^2 as a function of the singular values.

docs/theory.md section 2. Every schedule is a small immutable object with one method,
``lam2(sigma_est, ...)`` [same units as sigma^2], and flags telling the damped solve what it
needs (|v|, the full SVD). The compiled law (``schedule_lam2``, ``optimal_lam2``) is the one
implementation; :class:`dlsik.DampedInverse` calls it inside its own compiled solve.

| class | law |
|---|---|
| Constant(lam) | lam^2 = lam^2 (Wampler 1986) |
| SigmaBand(eps, lam_max) | 0 if s_min >= eps, else (1 - (s_min/eps)^2) lam_max^2 (Chiaverini et al. 1994) |
| Manipulability(w0, lam0) | lam0^2 (1 - w/w0)^2 if w < w0, else 0; w = sqrt(det J J^T) (Nakamura & Hanafusa 1986) |
| VelocityBound(qd_max) | d = |v|/qd_max: 0 if s_min >= d; s_min (d - s_min) if s_min >= d/2; d^2/4 else |
| OptimalVelocityBound(qd_max) | least lam^2 with |dq| <= qd_max (Newton on the secular equation) |
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numba as nb
import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.errors import InputError, RangeError
from dlsik.validation import check_array, check_scalar

__all__ = [
    "Schedule",
    "Constant",
    "SigmaBand",
    "Manipulability",
    "VelocityBound",
    "OptimalVelocityBound",
    "schedule_lam2",
    "optimal_lam2",
]

CONSTANT, SIGMA_BAND, MANIPULABILITY, VELOCITY_BOUND, OPTIMAL = 0, 1, 2, 3, 4

# Parameters (lengths in the units of sigma, speeds) are accepted in [PARAM_MIN, PARAM_MAX]
# (and lam, lam_max, lam0 may be 0): beyond, lam^2 or |v| / qd_max leave float64's range.
PARAM_MIN, PARAM_MAX = 1e-100, 1e100

# Newton on the secular equation stops when |dq| <= qd_max (1 + NEWTON_RTOL).
NEWTON_RTOL = 1e-13
NEWTON_MAX_ITER = 200


@nb.njit(cache=True, error_model="numpy")
def schedule_lam2(kind: int, p0: float, p1: float, sigma_min: float, v_norm: float, w: float) -> float:
    """lam^2 of the closed-form schedules (all but OPTIMAL) from s_min, |v| and w."""
    if kind == CONSTANT:
        return p0 * p0
    if kind == SIGMA_BAND:  # p0 = eps, p1 = lam_max
        if sigma_min >= p0:
            return 0.0
        r = sigma_min / p0
        return (1.0 - r * r) * p1 * p1
    if kind == MANIPULABILITY:  # p0 = w0, p1 = lam0
        if w >= p0:
            return 0.0
        r = 1.0 - w / p0
        return p1 * p1 * r * r
    if kind == VELOCITY_BOUND:  # p0 = qd_max
        d = v_norm / p0
        if sigma_min >= d:
            return 0.0
        if sigma_min >= 0.5 * d:
            return sigma_min * (d - sigma_min)
        return 0.25 * d * d
    return 0.0


@nb.njit(cache=True, error_model="numpy")
def _secular(s: FloatArray, g: FloatArray, mu: float, cut: float) -> tuple[float, float]:
    """(|dq(mu)|, |dq|^2 / sum c_i^2/(s_i^2 + mu)^3) with c_i = s_i g_i, over s_i > cut.

    Both are computed from the terms q_i = (|c_i| / (s_i^2 + mu)) / max_j(...), so nothing
    under- or overflows even when mu is many orders of magnitude above the s_i^2.
    """
    kmax = 0.0
    for i in range(s.shape[0]):
        if s[i] > cut:
            kmax = max(kmax, abs(s[i] * g[i]) / (s[i] * s[i] + mu))
    if not kmax > 0.0:
        return 0.0, 0.0
    n2 = 0.0
    s3 = 0.0
    for i in range(s.shape[0]):
        if s[i] > cut:
            d = s[i] * s[i] + mu
            q = abs(s[i] * g[i]) / d / kmax
            n2 += q * q
            s3 += q * q / d
    return kmax * math.sqrt(n2), n2 / s3


@nb.njit(cache=True, error_model="numpy")
def optimal_lam2(s: FloatArray, g: FloatArray, qd_max: float, rcond: float) -> float:
    """The least lam^2 = mu >= 0 with |dq(mu)| <= qd_max (Deo & Walker 1995).

    |dq(mu)|^2 = sum s_i^2 g_i^2 / (s_i^2 + mu)^2 with g = U^T v; values s_i <= rcond s_1 are
    left out (the truncated pseudoinverse at mu = 0). Newton on psi(mu) = 1/|dq(mu)| - 1/qd_max,
    which is concave, so the iterates approach the root from below without overshooting:
    mu <- mu + (|dq|/qd_max - 1) |dq|^2 / sum c_i^2/(s_i^2 + mu)^3.
    """
    smax = 0.0
    for i in range(s.shape[0]):
        smax = max(smax, s[i])
    if not smax > 0.0:
        return 0.0
    # scale-free form: s = a sh, mu = a^2 muh, |dq(mu)| = |dqh(muh)| / a (no over/underflow)
    sh = s / smax
    target = qd_max * smax
    cut = rcond
    mu = 0.0
    for _ in range(NEWTON_MAX_ITER):
        nrm, ratio = _secular(sh, g, mu, cut)
        if nrm <= target * (1.0 + NEWTON_RTOL):
            break
        step = (nrm / target - 1.0) * ratio
        if not step > mu * 1e-16:
            mu *= 1.0 + 1e-12
            break
        mu += step
    if mu == 0.0:
        return 0.0
    return (mu * smax) * smax


class Schedule:
    """A damping schedule: ``lam2(sigma_est, ...)`` maps the estimated singular values to lam^2.

    Flags for the damped solve: ``needs_v_norm`` (uses |v|), ``needs_svd`` (uses the full SVD),
    ``per_direction`` (the law can damp each estimated direction by its own s, for
    ``mode="filtered"``).
    """

    _kind: ClassVar[int]
    needs_v_norm: ClassVar[bool] = False
    needs_svd: ClassVar[bool] = False
    per_direction: ClassVar[bool] = False

    def _params(self) -> tuple[float, float]:
        raise NotImplementedError

    def lam2(self, sigma_est: ArrayLike, *, v_norm: float = 0.0, w: float = 0.0,
             g: ArrayLike | None = None) -> float:
        """lam^2 for the singular values ``sigma_est`` (1-D, smallest first).

        Args:
            sigma_est: estimated singular values; the schedules use the smallest, sigma_est[0]
                (``OptimalVelocityBound`` needs all of them).
            v_norm: |v| of the commanded twist (``VelocityBound``).
            w: the manipulability sqrt(det J J^T) (``Manipulability``).
            g: U^T v, aligned with ``sigma_est`` (``OptimalVelocityBound``).
        """
        s = _check_sigma(sigma_est)
        vn = check_scalar(v_norm, "v_norm", low=0.0)
        ww = check_scalar(w, "w", low=0.0)
        p0, p1 = self._params()
        return _finite(float(schedule_lam2(self._kind, p0, p1, float(s[0]), vn, ww)))


def _check_sigma(sigma_est: ArrayLike) -> FloatArray:
    """Singular values: a non-empty 1-D array of finite numbers >= 0."""
    s = check_array(sigma_est, "sigma_est", [(None,)])
    if s.size == 0:
        raise InputError("sigma_est: expected at least one singular value, got none")
    if np.any(s < 0.0):
        raise InputError(f"sigma_est: expected singular values >= 0, got min {float(s.min())}")
    return s


def _finite(lam2: float) -> float:
    """lam2 when finite, else RangeError (the inputs' scale leaves float64's range)."""
    if not 0.0 <= lam2 <= 1.7976931348623157e308:
        raise RangeError(f"lam2: expected a finite damping, got {lam2} (sigma_est, v_norm or w out of the "
                         f"representable range for this schedule)")
    return lam2


def _positive(value: float, name: str, *, allow_zero: bool = False) -> float:
    """A parameter in [PARAM_MIN, PARAM_MAX] (or 0 with ``allow_zero``)."""
    x = check_scalar(value, name, low=0.0, low_open=not allow_zero, high=PARAM_MAX)
    if x < PARAM_MIN and not (allow_zero and x == 0.0):
        zero = "0 or " if allow_zero else ""
        raise InputError(f"{name}: expected {zero}a number in [{PARAM_MIN:g}, {PARAM_MAX:g}] (beyond, the "
                         f"damping is not representable in float64), got {x}")
    return x


@dataclass(frozen=True)
class Constant(Schedule):
    """lam^2 = lam^2 everywhere (Wampler 1986). ``lam = 0`` is the (truncated) pseudoinverse."""

    lam: float
    _kind: ClassVar[int] = CONSTANT
    per_direction: ClassVar[bool] = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "lam", _positive(self.lam, "lam", allow_zero=True))

    def _params(self) -> tuple[float, float]:
        return self.lam, 0.0


@dataclass(frozen=True)
class SigmaBand(Schedule):
    """The paper's band law: lam^2 = (1 - (s_min/eps)^2) lam_max^2 inside s_min < eps, else 0.

    Chiaverini, Siciliano & Egeland 1994; Chiaverini 1997 eq. 15. Continuous, monotone, zero
    outside the band. ``eps`` is the band width eps_band, ``lam_max`` the damping at s_min = 0.
    """

    eps: float = 0.04
    lam_max: float = 0.04
    _kind: ClassVar[int] = SIGMA_BAND
    per_direction: ClassVar[bool] = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "eps", _positive(self.eps, "eps"))
        object.__setattr__(self, "lam_max", _positive(self.lam_max, "lam_max", allow_zero=True))

    def _params(self) -> tuple[float, float]:
        return self.eps, self.lam_max

    @property
    def max_gain(self) -> float:
        """Worst-case gain max_s s/(s^2 + lam^2(s)) (docs/theory.md section 2).

        1/eps if lam_max >= eps/sqrt(2), else 1/(2 lam_max sqrt(1 - lam_max^2/eps^2)).
        """
        if self.lam_max >= self.eps / math.sqrt(2.0):
            return 1.0 / self.eps
        return 1.0 / (2.0 * self.lam_max * math.sqrt(1.0 - (self.lam_max / self.eps) ** 2))


@dataclass(frozen=True)
class Manipulability(Schedule):
    """lam^2 = lam0^2 (1 - w/w0)^2 for w = sqrt(det J J^T) < w0, else 0 (Nakamura & Hanafusa 1986)."""

    w0: float
    lam0: float
    _kind: ClassVar[int] = MANIPULABILITY

    def __post_init__(self) -> None:
        object.__setattr__(self, "w0", _positive(self.w0, "w0"))
        object.__setattr__(self, "lam0", _positive(self.lam0, "lam0", allow_zero=True))

    def _params(self) -> tuple[float, float]:
        return self.w0, self.lam0


@dataclass(frozen=True)
class VelocityBound(Schedule):
    """The exact joint-speed bound (Maciejewski & Klein 1988; Baerlocher 2001).

    d = |v| / qd_max; lam^2 = 0 if s_min >= d, s_min (d - s_min) if d/2 <= s_min < d, d^2/4
    below: every per-direction gain s/(s^2 + lam^2) is then <= 1/d, so |dq| <= qd_max [rad/s]
    (with exact s_min; on an estimate, up to the estimate's error).
    """

    qd_max: float
    _kind: ClassVar[int] = VELOCITY_BOUND
    needs_v_norm: ClassVar[bool] = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "qd_max", _positive(self.qd_max, "qd_max"))

    def _params(self) -> tuple[float, float]:
        return self.qd_max, 0.0


@dataclass(frozen=True)
class OptimalVelocityBound(Schedule):
    """The least damping with |dq| <= qd_max (Deo & Walker 1995): a trust-region subproblem.

    Solves |dq(mu)| = qd_max, |dq(mu)|^2 = sum s_i^2 g_i^2 / (s_i^2 + mu)^2, g = U^T v, by
    Newton; lam^2 = 0 when the (truncated) pseudoinverse already meets the bound. Needs the
    full SVD each cycle. ``rcond`` is the relative truncation of the mu = 0 pseudoinverse.
    """

    qd_max: float
    rcond: float = 1e-10
    _kind: ClassVar[int] = OPTIMAL
    needs_v_norm: ClassVar[bool] = True
    needs_svd: ClassVar[bool] = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "qd_max", _positive(self.qd_max, "qd_max"))
        object.__setattr__(self, "rcond", check_scalar(self.rcond, "rcond", low=0.0, high=1.0))

    def _params(self) -> tuple[float, float]:
        return self.qd_max, self.rcond

    def lam2(self, sigma_est: ArrayLike, *, v_norm: float = 0.0, w: float = 0.0,
             g: ArrayLike | None = None) -> float:
        """The least lam^2 for all singular values ``sigma_est`` and g = U^T v (same order)."""
        s = _check_sigma(sigma_est)
        if g is None:
            raise InputError("g: OptimalVelocityBound needs g = U^T v (one entry per singular value)")
        gg = check_array(g, "g", [(s.shape[0],)])
        return _finite(float(optimal_lam2(s, gg, self.qd_max, self.rcond)))


from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
