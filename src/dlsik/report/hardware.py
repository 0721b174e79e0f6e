"""Verdicts of the hardware-effects runs (``dlsik reproduce --hardware``): the judging of the numbers
that :func:`dlsik.experiments.hardware.run_hardware` measured."""

from __future__ import annotations

import math
from typing import Any

from dlsik.experiments.hardware import HARDWARE_THRESHOLDS
from dlsik.report.claims import combine

__all__ = ["hardware_verdicts"]


def hardware_verdicts(hw: dict[str, Any], eps: float) -> list[dict[str, Any]]:
    """One row per hardware case: the band law within the limits as commanded, its estimator,
    its accuracy off the band and the convergence at the end (:data:`HARDWARE_THRESHOLDS`), each
    "supported" / "partly" / "not supported" over the scenarios."""
    th = HARDWARE_THRESHOLDS
    rows = []
    for case in hw["cases"]:
        label = case["label"]
        checks: dict[str, list[str]] = {"feasible": [], "estimator": [], "accurate": [], "converges": []}
        for runs in hw["scenarios"].values():
            r = runs.get(label, {})
            if r.get("diverged"):
                for v in checks.values():
                    v.append("not supported")
                continue
            checks["feasible"].append(
                "supported" if r["commanded_peak_speed_ratio"] <= 1.0 else "not supported"
            )
            checks["estimator"].append(
                "supported" if r["max_estimator_error"] < th["estimate_rel"] * eps else "not supported"
            )
            rms = r["rms_position_error_outside_band"]
            checks["accurate"].append(
                "not evaluable"
                if not math.isfinite(rms)
                else ("supported" if rms < th["accurate_outside"] else "not supported")
            )
            ok = (
                r["final_position_error"] < th["final_position"]
                and r["final_orientation_error"] < th["final_orientation"]
            )
            checks["converges"].append("supported" if ok else "not supported")
        rows.append({"case": label, **{k: combine(v) for k, v in checks.items()}})
    return rows
