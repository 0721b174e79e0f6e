"""Figures, metrics.json and report.md of the reproduction; matplotlib is imported lazily, only here."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dlsik.report.claims import CLAIMS, PREMISE, Claim, evaluate_claims, evaluate_premise
from dlsik.report.document import metrics_json
from dlsik.report.markdown import render_report

__all__ = [
    "CLAIMS",
    "PREMISE",
    "Claim",
    "evaluate_claims",
    "evaluate_premise",
    "metrics_json",
    "render_report",
    "figures_for",
    "figure_count",
]


def figure_count(res: Any, *, detail: bool) -> int:
    """How many figures :func:`figures_for` writes."""
    from dlsik.experiments.scenarios import SCENARIOS

    crossing = sum(1 for n in res.scenarios if n in SCENARIOS)
    claims = 2 if crossing else 0
    return (
        (4 if detail else 1) * crossing + (len(res.scenarios) - crossing) + (5 if res.sweeps else 0) + claims
    )


def figures_for(
    res: Any,
    doc: dict[str, Any],
    out: str | Path,
    *,
    strip: bool = True,
    detail: bool = True,
    dpi: int = 110,
    progress: Any = None,
) -> dict[str, list[str]]:
    """Write every figure of ``res`` into the folder ``out``; {group: [file names]}.

    Groups: each scenario's name, ``"sweeps"`` and the claims' figures ``"constant"``,
    ``"estimator"``, ``"overview"``, ``"joints"``, ``"gain"``, ``"split"`` (C3) and ``"decay"``
    (C4). ``detail``: also the estimator and
    joint-speed figures; ``strip``: the image strip of the arm (both for the crossing scenarios
    only); ``progress`` is called per figure.
    """
    from dlsik.report import claim_figures as CF
    from dlsik.report import figures as F
    from dlsik.report import sweep_figures as S

    out = Path(out)
    eps = res.parameters.eps_band
    names: dict[str, list[str]] = {}
    tick = progress or (lambda: None)
    for name, r in res.scenarios.items():
        files = [F.scenario_figure(r, eps, out / f"{name}.png", dpi=dpi)]
        if doc["scenarios"][name]["kind"] != "crossing":  # the variants: the overview only
            names[name] = [files[0].name]
            tick()
            continue
        if detail:
            files += [
                F.estimator_figure(r, eps, out / f"{name}_estimator.png", dpi=dpi),
                F.joints_figure(r, out / f"{name}_joints.png", dpi=dpi),
            ]
        if strip:
            files.append(F.strip_figure(r, eps, out / f"{name}_strip.png", dpi=dpi))
        names[name] = [f.name for f in files]
        for _ in files:
            tick()
    crossing = [n for n in res.scenarios if doc["scenarios"][n]["kind"] == "crossing"]
    names["overview"] = [f"{n}.png" for n in crossing]
    names["estimator"] = [f"{n}_estimator.png" for n in crossing if detail]
    names["joints"] = [f"{n}_joints.png" for n in crossing if detail]
    if crossing:
        names["split"] = [CF.split_figure(res, crossing, eps, out / "weighted_split.png", dpi=dpi).name]
        names["decay"] = [CF.decay_figure(res, crossing, doc, eps, out / "decay.png", dpi=dpi).name]
        tick()
        tick()
    if res.sweeps:
        band = {n: doc["scenarios"][n]["methods"]["dls-band-online"] for n in res.sweeps["scenarios"]}
        names["constant"] = [S.constant_figure(res.sweeps, band, out / "constant_damping.png", dpi=dpi).name]
        names["gain"] = [S.gain_figure(res.sweeps, out / "gain.png", dpi=dpi).name]
        files = [
            S.tradeoff_figure(res.sweeps, out / "tradeoff.png", dpi=dpi),
            S.sample_time_figure(res.sweeps, out / "sample_time.png", dpi=dpi),
            S.miss_figure(res.sweeps, out / "miss.png", dpi=dpi),
        ]
        names["sweeps"] = [f.name for f in files]
        for _ in range(5):
            tick()
    return names

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
