"""Numbers of a run for metrics.json (docs/reproduction.md, "What is measured").

"Inside the band" means the exact s_min of the run's own J(q_k) is below eps_band. The error
recovered by feedback after the band is not an error *outside* it: samples within
``settle_time`` of leaving the band count as neither inside nor outside.

A metric over an empty set of samples (an RMS or peak outside the band of a run that never
leaves it, inside the band of one that never enters it) is undefined: NaN here, ``null`` in
metrics.json, "not evaluable" in the report, and never counted for or against a claim.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.clik import Recording
from dlsik.errors import DlsikError

__all__ = [
    "METRIC_KEYS",
    "SET_KEYS",
    "DECAY_KEYS",
    "band_masks",
    "run_metrics",
    "run_details",
    "is_undefined",
    "exit_decay",
]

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
    "peak_joint_acceleration",
    "peak_joint_jerk",
    "open_drift_outside_band",
)
# the metrics over a subset of the samples (NaN when the subset is empty)
SET_KEYS: frozenset[str] = frozenset(
    {
        "rms_position_error_outside_band",
        "rms_orientation_error_outside_band",
        "peak_position_error_outside_band",
        "peak_orientation_error_outside_band",
        "open_drift_outside_band",
    }
)


# C4 on the run itself (NaN when the run does not leave the band or has nothing to converge)
DECAY_KEYS: tuple[str, ...] = (
    "exit_rate_position",
    "exit_rate_position_predicted",
    "exit_rate_orientation",
    "exit_rate_orientation_predicted",
    "exit_time",
)
SET_KEYS = SET_KEYS | frozenset(DECAY_KEYS)
METRIC_KEYS = METRIC_KEYS + DECAY_KEYS
DECADES = 2.0  # the decay is fitted over this many decades after the exit


def is_undefined(value: Any) -> bool:
    """True for a metric that could not be evaluated: None (null in metrics.json) or NaN."""
    return value is None or (isinstance(value, float) and math.isnan(value))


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
    """RMS of x over mask; NaN over an empty mask (undefined, never 0)."""
    return float(np.sqrt(np.mean(x[mask] ** 2))) if mask.any() else math.nan


def _peak(x: FloatArray, mask: FloatArray) -> float:
    """max of x over mask; NaN over an empty mask."""
    return float(x[mask].max()) if mask.any() else math.nan


def _drift(e: FloatArray, outside: FloatArray) -> float:
    """Sum of |e_{k+1} - e_k| [m] over consecutive sample pairs both outside the band; NaN if none.

    The error a method makes away from the singularity (the error carried out of the band is not
    counted): in open loop, the integration error of the pseudoinverse or the damping error of
    a constant.
    """
    pair = outside[:-1] & outside[1:]
    if not pair.any():
        return math.nan
    return float(np.linalg.norm(np.diff(e, axis=0)[pair], axis=1).sum())


def _derivative_peaks(rec: Recording) -> tuple[float, float]:
    """Peak |ddq_i| / limit_i [1/s] and |dddq_i| / limit_i [1/s^2] by finite differences of dq."""
    rate = rec.dq / rec.velocity_limits[None, :]
    if len(rec) < 3:
        return math.nan, math.nan
    acc = np.diff(rate, axis=0) / rec.dt
    jerk = np.diff(acc, axis=0) / rec.dt
    return float(np.abs(acc).max()), float(np.abs(jerk).max())


def _decay(e: FloatArray, t: FloatArray, start: int, rate: float) -> float:
    """Decay rate [1/s] of the error's transient from sample ``start``: the fitted slope of ln|dE|.

    dE_k = e_{k+1} - e_k (vectors): differencing removes the slowly varying tracking floor
    (v_d's discretisation keeps |e| at a small steady value that a fit of ln|e| would take for
    a slow decay), and the transient of e_{k+1} = (1 - T k) e_k + d_k shows in dE at the same
    rate. The floor of |dE| is its median 5 to 10 predicted time constants after ``start``; the
    fit runs while |dE| > 3 x floor, over at most :data:`DECADES` decades. NaN when the
    transient starts less than :data:`DECADES` decades above its floor (too little to measure).
    """
    d = np.linalg.norm(np.diff(e, axis=0), axis=1)
    tau = max(int(math.ceil(1.0 / (rate * (t[1] - t[0])))), 1) if math.isfinite(rate) and rate > 0 else 10
    if start + 10 * tau >= len(d):
        return math.nan
    floor = max(float(np.median(d[start + 5 * tau : start + 10 * tau])), 1e-300)
    if d[start] < 10.0**DECADES * floor:
        return math.nan
    stop_at = max(3.0 * floor, d[start] * 10.0**-DECADES)
    below = np.flatnonzero(d[start:] < stop_at)
    stop = max(start + (int(below[0]) if below.size else 10 * tau), start + 3)
    sel = slice(start, stop)
    return float(-np.polyfit(t[sel], np.log(np.maximum(d[sel], 1e-300)), 1)[0])


def exit_decay(
    rec: Recording, eps_band: float, gain: tuple[float, float] | None, orientation_error: str
) -> dict[str, float]:
    """The error decay after the run's last exit from the band, measured and predicted [1/s].

    From the first sample after the last exit with lam = 0 (the damping released), the
    transients of e_p and of e_o (as fed back) are fitted by exp(-r t) (:func:`_decay`). The
    prediction is the discrete
    closed-loop rate -ln|1 - T k_eff| / T with k_eff = k c sigma^2 / (sigma^2 + lam^2) averaged
    over the window (c = 1/2 for the quaternion error's vector part, 1 for position and the
    angle-axis error). All NaN without feedback, or when the run never leaves the band.
    """
    out = dict.fromkeys(DECAY_KEYS, math.nan)
    if gain is None:
        return out
    inside = rec.sigma_min < eps_band
    exits = np.flatnonzero(inside[:-1] & ~inside[1:]) + 1
    if exits.size == 0 or inside[-1]:
        return out
    free = np.flatnonzero(rec.lam2[exits[-1] :] == 0.0)
    if free.size == 0:
        return out
    start = int(exits[-1] + free[0])
    out["exit_time"] = float(rec.t[start])
    s2 = rec.sigma_min[start:] ** 2
    shrink = float(np.mean(s2 / (s2 + rec.lam2[start:])))
    factor = {"position": 1.0, "orientation": 0.5 if orientation_error == "quaternion" else 1.0}
    errors = {"position": rec.position_error, "orientation": rec.orientation_error}
    for (key, e), k in zip(errors.items(), gain, strict=True):
        kt = rec.dt * k * factor[key] * shrink
        # |1 - T k| per sample: for 1 < T k < 2 an alternating decay; T k = 1 dead-beat (inf)
        predicted = -math.log(abs(1.0 - kt)) / rec.dt if kt != 1.0 else math.inf
        out[f"exit_rate_{key}_predicted"] = predicted
        out[f"exit_rate_{key}"] = _decay(e, rec.t, start, predicted)
    return out


def _gain(rec: Recording) -> tuple[float, float] | None:
    """The recording's (k_p, k_o), None for an open-loop run."""
    k = tuple(float(x) for x in rec.gain)
    return None if not any(k) else (k[0], k[1])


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
    weighted runs); default the run's s_min of J. The keys of :data:`SET_KEYS` are NaN when
    their set of samples is empty. ``peak_joint_acceleration`` / ``_jerk``: the largest finite
    difference of dq_i / limit_i [1/s, 1/s^2]; ``open_drift_outside_band`` [m]: see
    :func:`_drift`; the ``exit_rate_*`` keys (:data:`DECAY_KEYS`): :func:`exit_decay` with the
    recording's own gain and orientation error form. ``max_estimator_error`` is None (null) when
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
    acc, jerk = _derivative_peaks(rec)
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
        "peak_position_error_outside_band": _peak(ep, outside),
        "peak_orientation_error_outside_band": _peak(eo, outside),
        "peak_joint_acceleration": acc,
        "peak_joint_jerk": jerk,
        "open_drift_outside_band": _drift(rec.position_error, outside),
        **exit_decay(rec, eps_band, _gain(rec), rec.orientation_mode),
    }
    for key, value in out.items():
        if key in DECAY_KEYS or (key in SET_KEYS and is_undefined(value)):
            continue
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
        "peak_position_error_inside_band": _peak(ep, inside),
        "peak_orientation_error_inside_band": _peak(eo, inside),
        "rms_position_error_inside_band": _rms(ep, inside),
        "rms_orientation_error_inside_band": _rms(eo, inside),
        "peak_position_error_outside_band": _peak(ep, outside),
        "peak_orientation_error_outside_band": _peak(eo, outside),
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
