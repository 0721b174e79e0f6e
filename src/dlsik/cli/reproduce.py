"""``dlsik reproduce``: the IRb2000 experiments -> DIR/report.md, DIR/metrics.json, DIR/*.png."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import click

from dlsik.cli import main

SCENARIO_NAMES = ("wrist", "shoulder", "wrist-shoulder")


def _out_dir(ctx: click.Context, param: click.Parameter, value: str) -> Path:
    path = Path(value)
    if path.exists() and not path.is_dir():
        raise click.BadParameter(f"{value!r} exists and is not a folder; give a folder for the results", ctx, param)
    return path


@main.command("reproduce")
@click.option("--out", "out", required=True, callback=_out_dir, metavar="DIR",
              help="folder for report.md, metrics.json, details.json and the figures (created if missing)")
@click.option("--quick", is_flag=True, help="coarse sweeps, only the overview figures (a test run, < 30 s)")
@click.option("--scenario", "scenarios", multiple=True, type=click.Choice(SCENARIO_NAMES),
              help="run only these scenarios (repeatable; default all three)")
@click.option("--no-figures", is_flag=True, help="skip the PNG figures")
@click.option("--no-progress", is_flag=True, help="no progress bar")
def reproduce_command(out: Path, quick: bool, scenarios: tuple[str, ...], no_figures: bool, no_progress: bool) -> None:
    """Reproduce the IRb2000 experiments of Chiaverini, Siciliano & Egeland (1994) in simulation."""
    from tqdm import tqdm

    from dlsik.experiments.methods import Parameters
    from dlsik.experiments.runner import metrics_json, reproduce, samples_per_run
    from dlsik.experiments.sweeps import sweep_samples
    from dlsik.report import figures_for, render_report

    t0 = time.perf_counter()
    names = scenarios or SCENARIO_NAMES
    params = Parameters()
    out.mkdir(parents=True, exist_ok=True)
    total = samples_per_run(params, names) + sweep_samples(quick, params)
    bar = tqdm(total=total, unit="step", unit_scale=True, desc="simulating", disable=no_progress, file=sys.stderr,
               dynamic_ncols=True)
    res = reproduce(quick=quick, params=params, scenarios=names, progress=bar.update)
    bar.close()
    metrics = metrics_json(res)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n", encoding="utf-8")
    details = {name: {"description": r.scenario.description, "methods": r.details, "seconds": r.seconds}
               for name, r in res.scenarios.items()}
    details["sweeps"] = res.sweeps
    (out / "details.json").write_text(json.dumps(details, indent=2) + "\n", encoding="utf-8")
    figures: dict[str, list[str]] = {}
    if not no_figures:
        count = (1 if quick else 4) * len(names) + 3
        fig_bar = tqdm(total=count, unit="fig", desc="figures", disable=no_progress, file=sys.stderr)
        figures = figures_for(res, out, strip=not quick, detail=not quick, dpi=80 if quick else 110,
                              progress=lambda: fig_bar.update(1))
        fig_bar.close()
    command = "dlsik reproduce --out " + str(out) + (" --quick" if quick else "") + "".join(
        f" --scenario {s}" for s in scenarios)
    (out / "report.md").write_text(render_report(res, metrics, figures, command), encoding="utf-8")
    click.echo(f"wrote {out / 'report.md'}, {out / 'metrics.json'} and {sum(map(len, figures.values()))} figures "
               f"in {time.perf_counter() - t0:.1f} s")
