"""Figures of the reproduction, in the style of the paper: stacked time plots per scenario.

matplotlib is imported here only, inside the functions (plotting stays out of the math); every
function takes recordings and a path, writes one PNG and returns the path.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["scenario_figure", "estimator_figure", "joints_figure", "strip_figure", "text_overlaps", "COLORS"]

COLORS = {
    "pinv-open": "#bbbbbb",
    "pinv": "#222222",
    "dls-constant-small": "#d62728",
    "dls-constant-large": "#ff7f0e",
    "dls-band-exact": "#9467bd",
    "dls-band-online": "#1f77b4",
    "dls-band-online-1": "#17becf",
    "dls-band-online-open": "#8c564b",
    "filtered": "#bcbd22",
    "weighted": "#2ca02c",
    "velocity-bound": "#e377c2",
    "dls-band-isvd": "#7f7f7f",
    "filtered-1": "#dbdb8d",
}
OVERVIEW = (
    "pinv",
    "dls-constant-small",
    "dls-constant-large",
    "dls-band-online",
    "dls-band-online-open",
    "weighted",
    "velocity-bound",
)
_FLOOR = 1e-9  # log axes: values below are drawn at the floor


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _texts(fig: Any) -> list[Any]:
    """The text artists drawn on ``fig``: every axes' drawn tick labels, axis labels, titles,
    texts and annotations, legend entries; the figure's texts, title and legends."""
    out: list[Any] = [*fig.texts, *(t for leg in fig.legends for t in leg.get_texts())]
    if fig._suptitle is not None:
        out.append(fig._suptitle)
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        axes = [ax.xaxis, ax.yaxis, *([ax.zaxis] if hasattr(ax, "zaxis") else [])]
        for axis in axes:
            # the ticks drawn (inside the view), not every tick object the axis keeps
            out += [lab for tick in axis._update_ticks() for lab in (tick.label1, tick.label2)]
            out.append(axis.label)
        out += [ax.title, ax._left_title, ax._right_title, *ax.texts]
        if ax.get_legend() is not None:
            out += ax.get_legend().get_texts()
    seen: set[int] = set()  # the suptitle is also among the figure's texts
    return [t for t in out if t.get_visible() and t.get_text().strip() and not (id(t) in seen or seen.add(id(t)))]


def text_overlaps(fig: Any, *, tolerance: float = 1.0) -> list[tuple[str, str]]:
    """Pairs of text artists of ``fig`` (:func:`_texts`) whose boxes on the drawn canvas overlap
    by more than ``tolerance`` [px] in both directions, as (text, text). Draws the figure."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in _texts(fig)]
    out = []
    for i, (a, ba) in enumerate(boxes):
        for b, bb in boxes[i + 1 :]:
            dx = min(ba.x1, bb.x1) - max(ba.x0, bb.x0)
            dy = min(ba.y1, bb.y1) - max(ba.y0, bb.y0)
            if dx > tolerance and dy > tolerance:
                out.append((a, b))
    return out


def _save(fig: Any, path: Path, dpi: int) -> Path:
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    _plt().close(fig)
    return path


def _env(
    t: np.ndarray, y: np.ndarray, *, low: bool = False, points: int = 1500
) -> tuple[np.ndarray, np.ndarray]:
    """At most ``points`` samples for drawing, keeping each block's max (or min): no peak is lost."""
    k = max(len(t) // points, 1)
    if k == 1:
        return t, y
    m = (len(t) // k) * k
    blocks = y[:m].reshape(-1, k)
    return t[:m:k], (blocks.min(axis=1) if low else blocks.max(axis=1))


def _band_shade(ax: Any, rec: Any, eps: float) -> None:
    inside = rec.sigma_min < eps
    if inside.any():
        ax.fill_between(rec.t, 0, 1, where=inside, transform=ax.get_xaxis_transform(), color="#eeeeee", lw=0)


def scenario_figure(result: Any, eps: float, path: Path, *, dpi: int = 110) -> Path:
    """s_min (exact, and the on-line estimate), lam, joint speeds against the limits, |dq|, |e_p| [mm],
    orientation error [deg] against time."""
    plt = _plt()
    fig, axes = plt.subplots(6, 1, figsize=(9, 13.5), sharex=True)
    ref = result.recordings["dls-band-online"]
    for name in OVERVIEW:
        rec = result.recordings[name]
        c = COLORS[name]
        axes[0].semilogy(
            *_env(rec.t, np.maximum(rec.sigma_min, _FLOOR), low=True), color=c, lw=1.2, label=name
        )
        axes[1].plot(*_env(rec.t, rec.lam), color=c, lw=1.2)
        axes[2].semilogy(*_env(rec.t, np.maximum(rec.joint_speed_ratio.max(axis=1), _FLOOR)), color=c, lw=1.2)
        axes[3].semilogy(*_env(rec.t, np.maximum(np.linalg.norm(rec.dq, axis=1), _FLOOR)), color=c, lw=1.2)
        axes[4].semilogy(*_env(rec.t, np.maximum(1e3 * rec.position_error_norm, _FLOOR)), color=c, lw=1.2)
        axes[5].semilogy(*_env(rec.t, np.maximum(np.degrees(rec.rotation_error), _FLOOR)), color=c, lw=1.2)
    axes[0].semilogy(
        *_env(ref.t, np.maximum(ref.sigma_min_est, _FLOOR), low=True),
        color="k",
        ls=":",
        lw=1.4,
        label="dls-band-online: on-line estimate",
    )
    axes[0].axhline(eps, color="k", ls="--", lw=0.8)
    axes[0].text(ref.t[0], eps * 1.15, f"band eps = {eps:.3g}", fontsize=8)
    axes[2].axhline(1.0, color="r", ls="--", lw=0.8)
    axes[2].text(ref.t[0], 1.15, "speed limit", fontsize=8, color="r")
    labels = [
        "s_min of J",
        "lambda",
        "max_i |dq_i| / limit_i",
        "|dq| [rad/s]",
        "|e_p| [mm]",
        "orientation error [deg]",
    ]
    for ax, label in zip(axes, labels, strict=True):
        ax.set_ylabel(label)
        ax.grid(True, which="major", alpha=0.3)
        _band_shade(ax, ref, eps)
    axes[4].set_ylim(bottom=1e-7)
    axes[5].set_ylim(bottom=1e-6)
    axes[-1].set_xlabel("t [s]  (grey: dls-band-online inside the band)")
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    fig.suptitle(f"{result.scenario.name}: {result.scenario.description}", fontsize=9, wrap=True)
    return _save(fig, path, dpi)


def estimator_figure(result: Any, eps: float, path: Path, *, dpi: int = 110) -> Path:
    """The two smallest singular values, the one- and two-value estimates, their errors, lam and cond(J)."""
    plt = _plt()
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for name in ("pinv", "dls-band-online"):
        rec = result.recordings[name]
        cond = rec.singular_values[:, 0] / np.maximum(rec.sigma_min, 1e-300)
        axes[3].semilogy(*_env(rec.t, np.minimum(cond, 1e12)), color=COLORS[name], lw=1.2, label=name)
    for name, style in (("dls-band-online", "-"), ("dls-band-online-1", "--")):
        rec = result.recordings[name]
        c = COLORS[name]
        if name == "dls-band-online":
            axes[0].semilogy(
                rec.t, rec.singular_values[:, -1], color="k", lw=2.5, alpha=0.35, label="s_6 exact"
            )
            axes[0].semilogy(rec.t, rec.singular_values[:, -2], color="k", lw=1.0, ls=":", label="s_5 exact")
        axes[0].semilogy(
            rec.t, np.maximum(rec.sigma_min_est, _FLOOR), color=c, ls=style, lw=1.2, label=f"{name} estimate"
        )
        axes[1].semilogy(
            rec.t,
            np.maximum(np.abs(rec.sigma_min_est - rec.sigma_min), 1e-16),
            color=c,
            ls=style,
            lw=1.2,
            label=name,
        )
        axes[2].plot(rec.t, rec.lam, color=c, ls=style, lw=1.2, label=name)
    exact = result.recordings["dls-band-exact"]
    axes[2].plot(exact.t, exact.lam, color=COLORS["dls-band-exact"], lw=0.8, label="dls-band-exact")
    axes[0].axhline(eps, color="k", ls="--", lw=0.8)
    axes[0].set_ylabel("singular values")
    axes[1].set_ylabel("|s_min estimate - s_min|")
    axes[2].set_ylabel("lambda")
    axes[3].set_ylabel("condition number of J")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{result.scenario.name}: on-line estimate of the smallest singular values", fontsize=9)
    return _save(fig, path, dpi)


def joints_figure(result: Any, path: Path, *, dpi: int = 110) -> Path:
    """Each joint's speed against its limit, for the pseudoinverse and band damping."""
    plt = _plt()
    names = ("pinv", "dls-constant-small", "dls-band-online", "velocity-bound")
    fig, axes = plt.subplots(len(names), 1, figsize=(9, 2.3 * len(names)), sharex=True)
    for ax, name in zip(axes, names, strict=True):
        rec = result.recordings[name]
        for i in range(rec.dq.shape[1]):
            ax.plot(rec.t, rec.dq[:, i] / rec.velocity_limits[i], lw=1.0, label=f"q{i + 1}")
        ax.axhline(1.0, color="r", ls="--", lw=0.8)
        ax.axhline(-1.0, color="r", ls="--", lw=0.8)
        peak = rec.joint_speed_ratio.max()
        ax.set_ylim(-max(1.5, min(peak, 30) * 1.1), max(1.5, min(peak, 30) * 1.1))
        ax.set_ylabel("dq_i / limit_i")
        ax.set_title(f"{name}: peak {peak:.2f} x limit", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, ncol=6, loc="upper left")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{result.scenario.name}: joint speeds against their limits (dashed)", fontsize=9)
    return _save(fig, path, dpi)


def strip_figure(result: Any, eps: float, path: Path, *, frames: int = 6, dpi: int = 100) -> Path:
    """Stick figures of the arm at times around the closest approach, pseudoinverse and band DLS."""
    plt = _plt()
    names = ("pinv", "dls-band-online")
    ref = result.recordings["dls-band-online"]
    k_min = int(np.argmin(ref.sigma_min))
    inside = np.flatnonzero(ref.sigma_min < eps)
    lo, hi = (inside[0], inside[-1]) if inside.size else (max(k_min - 200, 0), k_min + 200)
    span = max(hi - lo, 20)
    ks = np.linspace(max(lo - span // 2, 0), min(hi + span // 2, len(ref) - 1), frames).astype(int)
    fig = plt.figure(figsize=(2.2 * frames, 5.2))
    robot = result.scenario.robot
    # the view fits the arm's own points over every frame drawn (equal scale on the three axes)
    every = np.vstack(
        [np.zeros((1, 3))] + [robot.frames(result.recordings[n].q[k])[:, :3, 3] for n in names for k in ks]
    )
    centre = 0.5 * (every.min(axis=0) + every.max(axis=0))
    half = 0.5 * float(np.max(every.max(axis=0) - every.min(axis=0)))
    for row, name in enumerate(names):
        rec = result.recordings[name]
        for col, k in enumerate(ks):
            ax = fig.add_subplot(len(names), frames, row * frames + col + 1, projection="3d")
            pts = np.vstack([np.zeros(3), robot.frames(rec.q[k])[:, :3, 3]])
            ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-o", color=COLORS[name], ms=2, lw=2)
            ax.plot([0, 0], [0, 0], [centre[2] - half, centre[2] + half], color="k", lw=0.5, ls=":")
            ax.set_xlim(centre[0] - half, centre[0] + half)
            ax.set_ylim(centre[1] - half, centre[1] + half)
            ax.set_zlim(centre[2] - half, centre[2] + half)
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_zticks([])
            ax.view_init(elev=25, azim=-60)
            ax.set_box_aspect(None, zoom=1.35)  # the arm, not the empty box around it, fills the panel
            ax.set_title(
                f"{name}\nt = {rec.t[k]:.2f} s, q1 {math.degrees(rec.q[k, 0]):.0f} q4 "
                f"{math.degrees(rec.q[k, 3]):.0f} q5 {math.degrees(rec.q[k, 4]):.0f} deg",
                fontsize=6,
            )
    fig.suptitle(f"{result.scenario.name}: the arm passing the singularity (dotted: axis 1)", fontsize=9)
    return _save(fig, path, dpi)
