"""Figures of a map: slices through it coloured by reachability and by sigma_min (PNG files).

matplotlib is imported inside :func:`slice_figures` only, so ``import dlsik.reach`` stays
light. A 3-D map gets three orthogonal slices through the voxel nearest the arm's first joint
(``origin``, by default the one stored with the map); a single-layer map (planar arms) its
one layer. Voxels without a solution are left blank in the sigma_min figure.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from dlsik.reach.result import ReachMap

__all__ = ["FIELDS", "slice_figures"]

FIELDS: dict[str, tuple[str, str]] = {
    "reachability": ("fraction of orientations reached", "viridis"),
    "sigma_min": ("median sigma_min of the solutions", "magma"),
}


def _slices(m: ReachMap, origin: np.ndarray) -> list[tuple[str, Any, tuple[str, str], np.ndarray, np.ndarray]]:
    i, j, k = (int(np.argmin(np.abs(a - c))) for a, c in zip((m.x, m.y, m.z), origin, strict=True))
    if m.z.size == 1:
        return [(f"z = {m.z[0]:.3f} m", (slice(None), slice(None), 0), ("x", "y"), m.x, m.y)]
    return [
        (f"z = {m.z[k]:.3f} m", (slice(None), slice(None), k), ("x", "y"), m.x, m.y),
        (f"y = {m.y[j]:.3f} m", (slice(None), j, slice(None)), ("x", "z"), m.x, m.z),
        (f"x = {m.x[i]:.3f} m", (i, slice(None), slice(None)), ("y", "z"), m.y, m.z),
    ]


def _extent(a: np.ndarray, b: np.ndarray) -> list[float]:
    ha = (a[1] - a[0]) / 2 if a.size > 1 else 0.5
    hb = (b[1] - b[0]) / 2 if b.size > 1 else 0.5
    return [float(a[0] - ha), float(a[-1] + ha), float(b[0] - hb), float(b[-1] + hb)]


def slice_figures(m: ReachMap, out_dir: str | Path, *, origin: np.ndarray | None = None, dpi: int = 100) -> list[Path]:
    """Write ``reachability.png`` and ``sigma_min.png`` into ``out_dir``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if origin is None:
        origin = np.asarray(m.attrs.get("grid", {}).get("origin", (0.0, 0.0, 0.0)), dtype=np.float64)
    out = Path(out_dir)
    paths = []
    for field, (label, cmap) in FIELDS.items():
        values = getattr(m, field)
        panels = _slices(m, origin)
        fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8), squeeze=False)
        finite = values[np.isfinite(values)]
        vmax = float(finite.max()) if finite.size else 1.0
        for ax, (title, index, (h, v), a, b) in zip(axes[0], panels, strict=True):
            im = ax.imshow(np.ma.masked_invalid(values[index]).T, origin="lower", extent=_extent(a, b),
                           cmap=cmap, vmin=0.0, vmax=vmax if field == "sigma_min" else 1.0, interpolation="nearest")
            ax.set(title=title, xlabel=f"{h} [m]", ylabel=f"{v} [m]", aspect="equal")
        fig.colorbar(im, ax=axes[0].tolist(), label=label, shrink=0.85)
        fig.suptitle(f"{m.attrs['robot']['name']}: {label} ({m.settings.task}, {m.settings.orientations} orientations, "
                     f"{m.settings.resolution} m)", fontsize=10)
        path = out / f"{field}.png"
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        paths.append(path)
    return paths
