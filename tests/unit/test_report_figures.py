"""Every figure the report writes, drawn from a quick run: no two text artists overlap, the arm fills
its panels in the strip figures (matplotlib's boxes on the drawn canvas)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import dlsik
from dlsik.report import claim_figures as CF
from dlsik.report import figures as F
from dlsik.report import sweep_figures as S

pytest.importorskip("matplotlib")


@pytest.fixture(scope="module")
def runs() -> tuple[Any, dict[str, Any], Any]:
    from dlsik.experiments.redundant import run_redundant
    from dlsik.experiments.reproduction import reproduce
    from dlsik.report import metrics_json

    res = reproduce(dlsik.load_robot("irb2000"), quick=True, names=("wrist", "shoulder", "wrist-end"))
    red = run_redundant(dlsik.load_robot("panda"), time_scale=0.3)  # a short path: only its figure is read
    return res, metrics_json(res), red


def _arm_share(fig: Any) -> list[float]:
    """Per 3-D panel: the arm's drawn extent over the panel's, the larger of width and height."""
    renderer = fig.canvas.get_renderer()
    out = []
    for ax in fig.axes:
        if not hasattr(ax, "zaxis"):
            continue
        arm = ax.get_lines()[0].get_window_extent(renderer)
        box = ax.get_window_extent(renderer)
        out.append(max(arm.width / box.width, arm.height / box.height))
    return out


def test_no_figure_has_overlapping_text_and_the_arm_fills_the_strip(
    runs: tuple[Any, dict[str, Any], Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from dlsik.report import figures_for
    from dlsik.report.redundant import redundant_figure

    res, doc, red = runs
    overlaps: dict[str, list[tuple[str, str]]] = {}
    arm: dict[str, list[float]] = {}
    real = F._save

    def check(fig: Any, path: Path, dpi: int) -> Path:
        overlaps[path.name] = F.text_overlaps(fig)
        if path.name.endswith("_strip.png"):
            arm[path.name] = _arm_share(fig)
        return real(fig, path, dpi)

    for module in (F, CF, S):
        monkeypatch.setattr(module, "_save", check)
    names = figures_for(res, doc, tmp_path, strip=True, detail=True, dpi=80)
    redundant_figure(red, 0.04, tmp_path / "redundant.png", dpi=80)
    written = {f for files in names.values() for f in files} | {"redundant.png"}
    assert {k: v for k, v in overlaps.items() if v} == {}
    assert set(arm) == {"wrist_strip.png", "shoulder_strip.png"}
    assert all(min(v) > 0.5 for v in arm.values()), arm  # 0.40 before the zoom
    assert set(overlaps) == written and len(written) == 17  # 4 per crossing scenario, 1 variant, 8 more


def test_the_overlap_check_finds_overlapping_labels(tmp_path: Path) -> None:
    plt = F._plt()
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.set_xticks([0.0, 0.01, 1.0], ["a long label", "another long label", "1"])
    ax.set_title("title")
    assert ("a long label", "another long label") in F.text_overlaps(fig)
    plt.close(fig)
