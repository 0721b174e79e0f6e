"""The record of a tracking run: what :func:`dlsik.track` returns and plots and metrics read."""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.spatial import _nb_rotation_angle

__all__ = ["Recording", "LimitReport", "limit_report"]


@dataclass(frozen=True)
class LimitReport:
    """How often and how far a run exceeded a per-joint limit.

    Attributes:
        samples: number of samples (n,) in which each joint was beyond its limit.
        max_excess: the largest amount (n,) by which each joint passed its limit (0 if never)
            [rad or rad/s].
        total: number of samples in the run.
    """

    samples: IntArray
    max_excess: FloatArray
    total: int

    @property
    def exceeded(self) -> bool:
        """True when some joint passed its limit at some sample."""
        return bool(np.any(self.samples > 0))

    @property
    def fraction(self) -> FloatArray:
        """Share of the samples (n,) in which each joint was beyond its limit."""
        return self.samples / max(self.total, 1)


def limit_report(excess: FloatArray) -> LimitReport:
    """:class:`LimitReport` from the excess (N, n) over a limit (positive where exceeded)."""
    over = excess > 0.0
    return LimitReport(over.sum(axis=0).astype(np.int64), np.where(over, excess, 0.0).max(axis=0, initial=0.0),
                       int(excess.shape[0]))


@nb.njit(cache=True)
def _rotation_angles(T: FloatArray, T_des: FloatArray, out: FloatArray) -> None:
    for k in range(T.shape[0]):
        out[k] = _nb_rotation_angle(T[k, :3, :3], T_des[k, :3, :3])


def rotation_angles(T: FloatArray, T_des: FloatArray) -> FloatArray:
    """Angles (N,) [rad] of R_des R^T for poses T, T_des (N, 4, 4)."""
    out = np.empty(T.shape[0])
    _rotation_angles(np.ascontiguousarray(T), np.ascontiguousarray(T_des), out)
    return out


@dataclass(frozen=True)
class Recording:
    """Samples k = 0..N-1 of a tracking run, taken at t_k before the step q_k -> q_{k+1}.

    Attributes:
        t: times (N,) [s].
        q: joint positions (N, n); dq: the joint speeds applied (N, n) [rad/s].
        position_error: e_p = p_d - p (N, 3) [m]; orientation_error: e_o (N, 3) as fed back
            (quaternion: |e_o| = sin(theta/2)); rotation_error: the angle theta (N,) [rad] of
            R_d R^T.
        singular_values: exact singular values of J(q_k) (N, min(6, n)), largest first (for the
            record; the inverse never sees them); sigma_min: their last column (N,).
        sigma_min_est: the inverse's estimate (N,); sigma_est: its estimates of the smallest
            singular values (N, k), smallest first (k = 1 when it gives only one).
        lam2: damping factor lambda^2 (N,).
        speed_scale: factor (N,) applied to dq to respect the speed limits (1 when not enforced).
        position_limits, speed_limits: how often and how far q and dq passed the joint limits.
        dt: sample time [s]; gain: (k_p, k_o) [1/s]; velocity_limits: (n,) [rad/s].
    """

    t: FloatArray
    q: FloatArray
    dq: FloatArray
    position_error: FloatArray
    orientation_error: FloatArray
    rotation_error: FloatArray
    singular_values: FloatArray
    sigma_min_est: FloatArray
    sigma_est: FloatArray
    lam2: FloatArray
    speed_scale: FloatArray
    position_limits: LimitReport
    speed_limits: LimitReport
    dt: float
    gain: tuple[float, float]
    velocity_limits: FloatArray
    orientation_mode: str = "quaternion"

    @property
    def sigma_min(self) -> FloatArray:
        """The exact smallest singular value of J(q_k) (N,)."""
        return self.singular_values[:, -1]

    @property
    def position_error_norm(self) -> FloatArray:
        """|e_p| (N,) [m]."""
        return np.linalg.norm(self.position_error, axis=1)

    @property
    def joint_speed_ratio(self) -> FloatArray:
        """|dq_i| / qd_max_i (N, n); above 1 where a speed limit is exceeded."""
        return np.abs(self.dq) / self.velocity_limits

    @property
    def lam(self) -> FloatArray:
        """Damping factor lambda (N,)."""
        return np.sqrt(np.maximum(self.lam2, 0.0))

    def __len__(self) -> int:
        return int(self.t.shape[0])
