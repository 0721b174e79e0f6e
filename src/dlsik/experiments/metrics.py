"""Numbers of a run for metrics.json (docs/reproduction.md, "What is measured").

"Inside the band" means the exact s_min of the run's own J(q_k) is below eps_band. The error
recovered by feedback after the band is not an error *outside* it: samples within
``settle_time`` of leaving the band count as neither inside nor outside.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.clik import Recording
from dlsik.errors import DlsikError

__all__ = ["METRIC_KEYS", "band_masks", "run_metrics", "run_details"]

METRIC_KEYS: tuple[str, ...] = (
    "peak_joint_speed",
    "peak_joint_speed_ratio",
    "peak_position_error",
    "peak_orientation_error",
    "rms_position_error_outside_band",
    "rms_orientation_error_outside_band",
    "final_position_error",
    "final_orientation_error",
    "max_estimator_error",
    "min_sigma",
    "time_in_band",
    "damped_fraction",
    "position_limit_samples",
    "position_limit_max_excess",
    "peak_position_error_outside_band",
    "peak_orientation_error_outside_band",
)


def band_masks(rec: Recording, eps_band: float, settle_time: float) -> tuple[FloatArray, FloatArray]:
    """Boolean masks (N,) inside the band (s_min < eps) and outside it (and settled)."""
    inside = rec.sigma_min < eps_band
    settling = np.zeros_like(inside)
    exits = np.flatnonzero(inside[:-1] & ~inside[1:]) + 1
    width = int(round(settle_time / rec.dt))
    for k in exits:
        settling[k : k + width] = True
    return inside, ~inside & ~settling


def _rms(x: FloatArray, mask: FloatArray) -> float:
    return float(np.sqrt(np.mean(x[mask] ** 2))) if mask.any() else 0.0


def run_metrics(
    rec: Recording,
    eps_band: float,
    settle_time: float,
    *,
    sigma_true: FloatArray | None = None,
    exact_estimator: bool = False,
) -> dict[str, Any]:
    """The metrics.json entry of one run (keys :data:`METRIC_KEYS`; SI units, rad).

    ``sigma_true``: the exact s_min (N,) of the matrix the estimator sees (the weighted J for
    weighted runs); default the run's s_min of J. ``max_estimator_error`` is None (null) when
    the exact SVD is used. ``position_limit_samples``: the most samples any one joint spent
    beyond its position limit; ``position_limit_max_excess`` [rad] how far; ``damped_fraction``
    the share of samples with lam > 0.
    """
    ep = rec.position_error_norm
    eo = rec.rotation_error
    inside, outside = band_masks(rec, eps_band, settle_time)
    speed = np.abs(rec.dq)
    truth = rec.sigma_min if sigma_true is None else sigma_true
    est_err = None if exact_estimator else float(np.max(np.abs(rec.sigma_min_est - truth)))
    out = {
        "peak_joint_speed": float(speed.max()),
        "peak_joint_speed_ratio": float(rec.joint_speed_ratio.max()),
        "peak_position_error": float(ep.max()),
        "peak_orientation_error": float(eo.max()),
        "rms_position_error_outside_band": _rms(ep, outside),
        "rms_orientation_error_outside_band": _rms(eo, outside),
        "final_position_error": float(ep[-1]),
        "final_orientation_error": float(eo[-1]),
        "max_estimator_error": est_err,
        "min_sigma": float(rec.sigma_min.min()),
        "time_in_band": float(inside.sum() * rec.dt),
        "damped_fraction": float(np.mean(rec.lam2 > 0.0)),
        "position_limit_samples": float(rec.position_limits.samples.max()),
        "position_limit_max_excess": float(rec.position_limits.max_excess.max()),
        "peak_position_error_outside_band": float(ep[outside].max()) if outside.any() else 0.0,
        "peak_orientation_error_outside_band": float(eo[outside].max()) if outside.any() else 0.0,
    }
    for key, value in out.items():
        if value is not None and not math.isfinite(value):
            raise DlsikError(f"metric {key} is not finite ({value}): the run diverged")
    return out


def run_details(rec: Recording, eps_band: float, settle_time: float) -> dict[str, Any]:
    """Extra numbers for details.json and the report: inside-band peaks, limits, the error split."""
    ep = rec.position_error_norm
    eo = rec.rotation_error
    inside, outside = band_masks(rec, eps_band, settle_time)
    ratio = rec.joint_speed_ratio
    return {
        "peak_position_error_inside_band": float(ep[inside].max()) if inside.any() else 0.0,
        "peak_orientation_error_inside_band": float(eo[inside].max()) if inside.any() else 0.0,
        "rms_position_error_inside_band": _rms(ep, inside),
        "rms_orientation_error_inside_band": _rms(eo, inside),
        "peak_position_error_outside_band": float(ep[outside].max()) if outside.any() else 0.0,
        "peak_orientation_error_outside_band": float(eo[outside].max()) if outside.any() else 0.0,
        "peak_joint_speed_norm": float(np.linalg.norm(rec.dq, axis=1).max()),
        "peak_joint_speed_ratio_per_joint": ratio.max(axis=0).tolist(),
        "speed_limit_samples": rec.speed_limits.samples.tolist(),
        "speed_limit_max_excess": rec.speed_limits.max_excess.tolist(),
        "position_limit_samples": rec.position_limits.samples.tolist(),
        "position_limit_max_excess": rec.position_limits.max_excess.tolist(),
        "max_lam": float(rec.lam.max()),
        "damped_fraction": float(np.mean(rec.lam2 > 0.0)),
        "min_gap_two_smallest": float(np.min(rec.singular_values[:, -2] - rec.singular_values[:, -1])),
        "q_range": [rec.q.min(axis=0).tolist(), rec.q.max(axis=0).tolist()],
        "samples": len(rec),
    }
