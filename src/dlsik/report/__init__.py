"""Figures and report.md of the reproduction; matplotlib is imported lazily, only here."""

from dlsik.report.claims import CLAIMS, Claim, evaluate_claims
from dlsik.report.markdown import render_report, sweep_findings

__all__ = ["CLAIMS", "Claim", "evaluate_claims", "render_report", "sweep_findings", "figures_for"]


def figures_for(res, out, *, strip: bool = True, detail: bool = True, dpi: int = 110,  # type: ignore[no-untyped-def]
                progress=None):
    """Write every figure of ``res`` (a Results) into the folder ``out``; {scenario: [file names]}.

    ``detail``: also the estimator and joint-speed figures; ``strip``: the image strip of the arm.
    ``progress`` is called once per figure written.
    """
    from pathlib import Path

    from dlsik.report import figures as F

    out = Path(out)
    eps = res.parameters.eps_band
    names: dict[str, list[str]] = {}
    tick = progress or (lambda: None)
    for name, r in res.scenarios.items():
        files = [F.scenario_figure(r, eps, out / f"{name}.png", dpi=dpi)]
        if detail:
            files += [F.estimator_figure(r, eps, out / f"{name}_estimator.png", dpi=dpi),
                      F.joints_figure(r, out / f"{name}_joints.png", dpi=dpi)]
        if strip:
            files.append(F.strip_figure(r, eps, out / f"{name}_strip.png", dpi=dpi))
        names[name] = [f.name for f in files]
        for _ in files:
            tick()
    if res.sweeps:
        files = [F.tradeoff_figure(res.sweeps, out / "tradeoff.png", dpi=dpi),
                 F.sample_time_figure(res.sweeps, out / "sample_time.png", dpi=dpi),
                 F.miss_figure(res.sweeps, out / "miss.png", dpi=dpi)]
        names["sweeps"] = [f.name for f in files]
        for _ in files:
            tick()
    return names
