"""The figures that carry C3 and C4 on the report's first page.

- :func:`split_figure`: C3's position/orientation split, two panels (position error [mm],
  orientation error [deg]) against time, the weighted and unweighted runs compared at matched
  feasibility (their ``-limited`` runs where either exceeds a speed limit), one row per
  crossing scenario;
- :func:`decay_figure`: C4 on the scenario runs, |e_p| and |e_o| of the band law (closed loop)
  and of its open-loop run on log axes, the band shaded, and the predicted decay after the last
  exit drawn from the exit.

matplotlib is imported lazily (:func:`dlsik.report.figures._plt`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from dlsik.report.figures import COLORS, _band_shade, _env, _plt, _save

__all__ = ["split_figure", "decay_figure"]

_DEG = 180.0 / math.pi


def _matched(r: Any) -> tuple[str, str]:
    """The (unweighted, weighted) run names compared at matched feasibility."""
    m = r.metrics
    free = (
        m["weighted"]["peak_joint_speed_ratio"] <= 1.0
        and m["dls-band-online"]["peak_joint_speed_ratio"] <= 1.0
    )
    if free or "weighted-limited" not in m:
        return "dls-band-online", "weighted"
    return "dls-band-online-limited", "weighted-limited"


def split_figure(res: Any, names: list[str], eps: float, path: Path, *, dpi: int = 110) -> Path:
    """C3: position and orientation error, weighted against unweighted, per scenario (rows)."""
    plt = _plt()
    rows = max(len(names), 1)
    fig, axes = plt.subplots(rows, 2, figsize=(11, 2.6 * rows), squeeze=False, sharex="row")
    for row, name in enumerate(names):
        r = res.scenarios[name]
        plain, weighted = _matched(r)
        for col, (label, scale) in enumerate((("|e_p| [mm]", 1e3), ("|e_o| [deg]", _DEG))):
            ax = axes[row, col]
            _band_shade(ax, r.recordings[plain], eps)
            for run, color in ((plain, COLORS["dls-band-online"]), (weighted, COLORS["weighted"])):
                rec = r.recordings[run]
                y = rec.position_error_norm if col == 0 else rec.rotation_error
                ax.plot(*_env(rec.t, scale * y), color=color, lw=1.2, label=run)
            ax.set_ylabel(label)
            ax.set_title(f"{name}: {r.scenario.deweighted} de-weighted", fontsize=9)
            ax.grid(True, alpha=0.3)
            if col == 0:  # each row says which runs it compares (plain or -limited)
                ax.legend(fontsize=7, loc="upper left")
        if row == rows - 1:
            for ax in axes[row]:
                ax.set_xlabel("t [s]")
    fig.suptitle("C3: where the weighted method puts the error (grey: inside the band)", fontsize=10)
    fig.tight_layout()
    return _save(fig, path, dpi)


def decay_figure(
    res: Any, names: list[str], doc: dict[str, Any], eps: float, path: Path, *, dpi: int = 110
) -> Path:
    """C4: the band law's errors closed and open loop (log), with the predicted decay after the band."""
    plt = _plt()
    rows = max(len(names), 1)
    fig, axes = plt.subplots(rows, 2, figsize=(11, 2.6 * rows), squeeze=False)
    for row, name in enumerate(names):
        r = res.scenarios[name]
        met = doc["scenarios"][name]["methods"]["dls-band-online"]
        for col, (key, label, scale) in enumerate(
            (("position", "|e_p| [m]", 1.0), ("orientation", "|e_o| [rad]", 1.0))
        ):
            ax = axes[row, col]
            _band_shade(ax, r.recordings["dls-band-online"], eps)
            for run in ("dls-band-online", "dls-band-online-open"):
                rec = r.recordings[run]
                y = rec.position_error_norm if key == "position" else rec.rotation_error
                ax.plot(*_env(rec.t, np.maximum(scale * y, 1e-12)), color=COLORS[run], lw=1.1, label=run)
            t0, rate = met.get("exit_time"), met.get(f"exit_rate_{key}_predicted")
            if t0 is not None and rate is not None and math.isfinite(rate):
                rec = r.recordings["dls-band-online"]
                k = int(np.searchsorted(rec.t, t0))
                y = rec.position_error_norm if key == "position" else rec.rotation_error
                tt = rec.t[k : k + int(5.0 / (rate * rec.dt))]
                ax.plot(
                    tt,
                    np.maximum(y[k] * np.exp(-rate * (tt - t0)), 1e-12),
                    "k--",
                    lw=1.0,
                    label=f"predicted {rate:.3g} 1/s",
                )
            ax.set_yscale("log")
            ax.set_ylabel(label)
            ax.set_title(name, fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7, loc="lower left")
            if row == rows - 1:
                ax.set_xlabel("t [s]")
    fig.suptitle(
        "C4: error decay after the band, measured on the scenario runs (grey: inside the band)", fontsize=10
    )
    fig.tight_layout()
    return _save(fig, path, dpi)
