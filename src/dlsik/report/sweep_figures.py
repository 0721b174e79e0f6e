"""Figures of the sweeps: C1's constant damping, the band grid, the gain, the sample time, the miss.

matplotlib is imported lazily (through :func:`dlsik.report.figures._plt`); every function takes
the sweep results and a path, writes one PNG and returns the path.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from dlsik.report.figures import COLORS, _plt, _save

__all__ = ["tradeoff_figure", "constant_figure", "gain_figure", "sample_time_figure", "miss_figure"]


def _val(x: Any) -> float:
    """A metric for plotting: None (undefined, null in metrics.json) as NaN (not drawn)."""
    return math.nan if x is None else float(x)


def _plain_log(ax: Any) -> None:
    """Log axes labelled with plain numbers at the major ticks only (no overlapping minor labels):
    at every digit within one decade, at 1, 2 and 5 over two, at the decades over a longer range."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    for axis, lim in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        lo, hi = sorted(abs(v) for v in lim)
        decades = math.log10(hi / lo) if lo > 0 else math.inf
        subs = tuple(range(1, 10)) if decades <= 1.0 else (1.0, 2.0, 5.0) if decades <= 2.0 else (1.0,)
        axis.set_major_locator(LogLocator(base=10.0, subs=subs, numticks=10))
        axis.set_major_formatter(FuncFormatter(lambda v, _: format(v, "g")))
        axis.set_minor_formatter(NullFormatter())


def _sweep_names(sweeps: dict[str, Any], key: str) -> list[str]:
    return [k for k, v in sweeps["scenarios"].items() if key in v]


def _log_log_axes(axes: Any, ylabels: tuple[str, ...], xlabel: str) -> None:
    """Log-log axes with their labels, a grid and a legend; the x label on the last one."""
    for ax, label in zip(axes, ylabels, strict=True):
        ax.set_ylabel(label)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1].set_xlabel(xlabel)


def tradeoff_figure(sweeps: dict[str, Any], path: Path, *, dpi: int = 110) -> Path:
    """Peak error against peak joint speed for every (eps, lam_max), and the velocity-bound front."""
    plt = _plt()
    names = _sweep_names(sweeps, "band")
    fig, axes = plt.subplots(2, max(len(names), 1), figsize=(6 * max(len(names), 1), 9), squeeze=False)
    for col, name in enumerate(names):
        band, vb = sweeps["scenarios"][name]["band"], sweeps["scenarios"][name]["velocity_bound"]
        for row, (key, scale, unit) in enumerate(
            (("peak_position_error", 1e3, "mm"), ("peak_orientation_error", 180 / math.pi, "deg"))
        ):
            ax = axes[row][col]
            lams = sorted({p["lam_max"] for p in band})
            cmap = plt.get_cmap("viridis")
            for i, lam in enumerate(lams):
                pts = [p for p in band if p["lam_max"] == lam]
                ax.plot(
                    [p[key] * scale for p in pts],
                    [p["peak_joint_speed_ratio"] for p in pts],
                    "o-",
                    ms=4,
                    lw=0.6,
                    color=cmap(i / max(len(lams) - 1, 1)),
                    label=f"band, lam_max {lam:.3g} (eps increasing)",
                )
            ax.plot(
                [p[key] * scale for p in vb],
                [p["peak_joint_speed_ratio"] for p in vb],
                "s-",
                color="#e377c2",
                ms=5,
                lw=1.5,
                label="velocity bound, qd_max swept",
            )
            ax.axhline(1.0, color="r", ls="--", lw=0.8)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel(f"{key.replace('_', ' ')} [{unit}]")
            ax.set_ylabel("peak joint speed / limit")
            ax.set_title(name, fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            _plain_log(ax)
            if row == 0 and col == 0:
                ax.legend(fontsize=6)
    fig.suptitle("band (eps, lam_max) and velocity bound: each point one closed-loop run", fontsize=9)
    fig.tight_layout()
    return _save(fig, path, dpi)


def constant_figure(
    sweeps: dict[str, Any], band: dict[str, dict[str, Any]], path: Path, *, dpi: int = 110
) -> Path:
    """C1: peak joint speed / limit against the off-band RMS error, every constant lam and the band law."""
    plt = _plt()
    names = _sweep_names(sweeps, "constant_sweep")
    fig, axes = plt.subplots(1, max(len(names), 1), figsize=(5 * max(len(names), 1), 4.5), squeeze=False)
    label_sets: list[list[Any]] = []
    for ax, name in zip(axes[0], names, strict=False):
        pts = sweeps["scenarios"][name]["constant_sweep"]
        x = [max(1e3 * p["rms_position_error_outside_band"], 1e-9) for p in pts]
        y = [p["peak_joint_speed_ratio"] for p in pts]
        ax.plot(x, y, "o-", color="#ff7f0e", label="constant lam")
        labels = [
            ax.annotate(f"{p['lam']:.3g}", (xi, yi), fontsize=6, xytext=(3, 3), textcoords="offset points")
            for xi, yi, p in zip(x, y, pts, strict=True)
        ]
        label_sets.append(labels)
        b = band[name]
        ax.plot(
            [max(1e3 * _val(b["rms_position_error_outside_band"]), 1e-9)],
            [b["peak_joint_speed_ratio"]],
            "*",
            ms=14,
            color=COLORS["dls-band-online"],
            label="band law (on-line estimate)",
        )
        ax.axhline(1.0, color="r", ls="--", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("RMS |e_p| outside the band [mm] (floor 1e-9)")
        ax.set_ylabel("peak joint speed / limit")
        ax.set_title(name, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        _plain_log(ax)
        ax.legend(fontsize=7)
    fig.suptitle(
        "C1: constant damping (lam labelled where the labels do not overlap) against the band law, closed "
        "loop, no limits",
        fontsize=9,
    )
    fig.tight_layout()
    _drop_overlapping(fig, label_sets)
    return _save(fig, path, dpi)


def _drop_overlapping(fig: Any, label_sets: list[list[Any]]) -> None:
    """Remove each label that would overlap one kept before it (bunched points keep one label)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for labels in label_sets:
        kept: list[Any] = []
        for t in labels:
            box = t.get_window_extent(renderer)
            if any(box.overlaps(k) for k in kept):
                t.remove()
            else:
                kept.append(box)


def gain_figure(sweeps: dict[str, Any], path: Path, *, dpi: int = 110) -> Path:
    """Peak joint speed / limit and final error against the feedback gain K (band law)."""
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    for name in _sweep_names(sweeps, "gain"):
        pts = sweeps["scenarios"][name]["gain"]
        k = [p["gain"] for p in pts]
        axes[0].plot(k, [p["peak_joint_speed_ratio"] for p in pts], "o-", label=name)
        axes[1].plot(k, [max(1e3 * p["final_position_error"], 1e-12) for p in pts], "o-", label=name)
    axes[0].axhline(1.0, color="r", ls="--", lw=0.8)
    _log_log_axes(axes, ("peak joint speed / limit", "final |e_p| [mm]"), "feedback gain K = k_p = k_o [1/s]")
    fig.suptitle("band law on the two-value estimate against the feedback gain", fontsize=9)
    return _save(fig, path, dpi)


def sample_time_figure(sweeps: dict[str, Any], path: Path, *, dpi: int = 110) -> Path:
    """Peak joint speed and error outside the band against the sample time, K fixed and K T fixed."""
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    for name in _sweep_names(sweeps, "dt_fixed_gain"):
        for key, style, label in (("dt_fixed_gain", "o-", "K fixed"), ("dt_fixed_kt", "s--", "K T fixed")):
            pts = sweeps["scenarios"][name][key]
            dts = [1e3 * p["dt"] for p in pts]
            axes[0].plot(dts, [p["peak_joint_speed_ratio"] for p in pts], style, label=f"{name}, {label}")
            axes[1].plot(
                dts,
                [max(1e3 * p["rms_position_error_outside_band"], 1e-9) for p in pts],
                style,
                label=f"{name}, {label}",
            )
    _log_log_axes(axes, ("peak joint speed / limit", "RMS |e_p| outside band [mm]"), "sample time T [ms]")
    fig.suptitle("band law against the sample time: K = 100 1/s fixed, and K T fixed", fontsize=9)
    return _save(fig, path, dpi)


def miss_figure(sweeps: dict[str, Any], path: Path, *, dpi: int = 110) -> Path:
    """Band damping's peak joint speed and peak errors against the scaled miss distance."""
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    for name in _sweep_names(sweeps, "miss"):
        pts = sweeps["scenarios"][name]["miss"]
        f = [p["miss_scale"] for p in pts]
        axes[0].plot(f, [p["peak_joint_speed_ratio"] for p in pts], "o-", label=name)
        axes[1].plot(f, [1e3 * p["peak_position_error"] for p in pts], "o-", label=name)
        axes[2].plot(f, [math.degrees(p["peak_orientation_error"]) for p in pts], "o-", label=name)
    axes[0].axhline(1.0, color="r", ls="--", lw=0.8)
    for ax, label in zip(
        axes, ("peak joint speed / limit", "peak |e_p| [mm]", "peak orientation error [deg]"), strict=True
    ):
        ax.set_ylabel(label)
        ax.set_xscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1].set_xlabel("miss distance / the scenario's default")
    fig.suptitle("band law against how close the path passes the singular configuration", fontsize=9)
    return _save(fig, path, dpi)
