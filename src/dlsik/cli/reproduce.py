"""``dlsik reproduce``: the reference experiments on any 6R arm -> DIR/report.md, DIR/metrics.json, figures.

Exit status: 0 done; 2 bad arguments; 3 an ``--out`` the system refuses to create or write
(checked before anything runs, one line on stderr); 1 the arm has none of the scenarios.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import click

from dlsik.cli import main
from dlsik.cli._robot import xacro_options

SCENARIO_NAMES = ("wrist", "shoulder", "wrist-shoulder", "elbow", "wrist-end", "wrist-stay")
EXIT_BAD_OUT = 3  # an --out the system refuses (dlsik.cli.EXIT_OS)
EXIT_NO_SCENARIO = 1


def _fail(message: str, status: int) -> None:
    click.echo(f"Error: {message}", err=True)
    sys.exit(status)


def check_out_dir(value: str) -> Path:
    """The --out folder, created and proven writable, before the run (:func:`dlsik.cli._paths.writable_folder`):
    a name that is not valid UTF-8 or an existing file exits with 2; a folder the system refuses
    to create or write (a permission, /proc, a file in the path, a name too long) with 3."""
    from dlsik.cli._paths import writable_folder

    return writable_folder(value, "--out")


def _robot(
    robot_name: str | None, urdf: str | None, base: str | None, tip: str | tuple[str, ...] | None, qd_max: tuple[float, ...]
) -> Any:
    import numpy as np

    from dlsik.cli._robot import resolve_robot, single_tip
    from dlsik.experiments.geometry import with_speed_limits

    tip = single_tip(tip, "dlsik reproduce")
    robot = resolve_robot(robot_name if robot_name or urdf else "irb2000", urdf, base, tip)
    if qd_max:
        if len(qd_max) not in (1, robot.dof):
            raise click.BadParameter(
                f"expected 1 or {robot.dof} values [rad/s], got {len(qd_max)}", param_hint="--qd-max"
            )
        robot = with_speed_limits(robot, np.array(qd_max))
    elif not np.all(np.isfinite(robot.velocity_limits)):
        missing = [
            n for n, v in zip(robot.joint_names, robot.velocity_limits, strict=True) if not np.isfinite(v)
        ]
        raise click.UsageError(
            f"robot {robot.name!r} has no speed limit for joints {', '.join(missing)}: give "
            "them with --qd-max RAD_PER_S (one value for every joint, or one per joint)"
        )
    if robot.dof not in (6, 7):
        raise click.UsageError(f"the scenarios need a 6- or 7-joint arm; {robot.name!r} has {robot.dof} joints")
    return robot


def _command(params: dict[str, Any]) -> str:
    """The command line that reproduces this run (the options given, in a fixed order)."""
    words = ["dlsik reproduce"]
    for key, value in params.items():
        if key == "port" and not params.get("view_runs"):
            continue
        flag = "--" + key.replace("_", "-").replace("robot-name", "robot").replace("view-runs", "view")
        if value is True:
            words.append(flag)
        elif key == "start" and value:
            words.append("--start " + " ".join(format(v, "g") for v in value))
        elif isinstance(value, tuple):
            words += [f"{'--scenario' if key == 'scenarios' else flag} {v}" for v in value]
        elif value not in (None, False):
            words.append(f"{flag} {value}")
    return " ".join(words)


def _warm_up(robot: Any, scenarios: dict[str, Any], params: Any) -> float:
    """Run every method for a few samples so that the kernels compile (or load from the cache)."""
    from dataclasses import replace

    from dlsik.experiments.methods import METHODS, Run
    from dlsik.experiments.runner import run_track
    from dlsik.trajectory import Trajectory

    t0 = time.perf_counter()
    sc = next(iter(scenarios.values()))
    T = sc.trajectory.pose(0.0)
    short = replace(sc, trajectory=Trajectory.waypoints([T, T], [5 * params.dt], "quintic"))
    for m in METHODS:
        for limited in (False, True):
            run = Run(m, True, limited)
            run_track(short, m.build(params, short), params, feedback=run.feedback, limited=limited)
    return time.perf_counter() - t0


@main.command("reproduce")
@click.option(
    "--out",
    "out",
    required=True,
    metavar="DIR",
    help="folder for report.md, metrics.json, details.json, recordings/ and the figures (created if missing)",
)
@click.option(
    "--robot",
    "robot_name",
    default=None,
    metavar="NAME",
    help="a built-in arm (default irb2000; see `dlsik robots`)",
)
@click.option(
    "--urdf", type=click.Path(dir_okay=False), default=None, metavar="PATH", help="a URDF instead of --robot"
)
@click.option(
    "--base", default=None, metavar="LINK", help="with --urdf: the chain's base link (default the root)"
)
@click.option("--tip", "tip", multiple=True, metavar="LINK", help="with --urdf: the chain's tip link (one)")
@xacro_options
@click.option(
    "--qd-max",
    "qd_max",
    type=float,
    multiple=True,
    metavar="RAD_PER_S",
    help="joint speed limits [rad/s] for an arm without them (repeat once per joint, or give one for all)",
)
@click.option(
    "--quick",
    is_flag=True,
    help="the same paths, speeds and gains; fewer methods and sweep points (rows it cannot decide: not judged)",
)
@click.option(
    "--hardware",
    is_flag=True,
    help="also the hardware effects: 4-16 ms, a command delay, encoder quantisation, noise, saturation",
)
@click.option(
    "--start",
    "start",
    type=float,
    nargs=7,
    default=None,
    metavar="Q1 .. Q7",
    help="7-joint arms: the seed configuration [rad] of the search for the singular configuration",
)
@click.option(
    "--scenario",
    "scenarios",
    multiple=True,
    type=click.Choice(SCENARIO_NAMES),
    help="run only these scenarios (repeatable; default all the arm has)",
)
@click.option("--no-figures", is_flag=True, help="skip the PNG figures")
@click.option("--no-recordings", is_flag=True, help="skip DIR/recordings/*.npz (one file per run)")
@click.option("--no-progress", is_flag=True, help="no progress (a bar on a terminal, else one line per scenario)")
@click.option("--view", "view_runs", is_flag=True,
              help="then serve DIR/recordings in the 3D web viewer on 127.0.0.1 until Ctrl-C (dlsik[viewer])")
@click.option("--port", type=click.IntRange(0, 65535), default=8765, show_default=True,
              help="with --view: the viewer's port (0: any free port)")
def reproduce_command(
    out: str,
    robot_name: str | None,
    urdf: str | None,
    base: str | None,
    tip: tuple[str, ...],
    qd_max: tuple[float, ...],
    quick: bool,
    hardware: bool,
    start: tuple[float, ...] | None,
    scenarios: tuple[str, ...],
    no_figures: bool,
    no_recordings: bool,
    no_progress: bool,
    view_runs: bool,
    port: int,
) -> None:
    """Reconstruct the experiments of Chiaverini, Siciliano & Egeland (1994) in simulation.

    A reconstruction, not a rerun: the paths, the estimator's details and every parameter are
    the project's own; the report flags each departure from the paper where it applies.

    Exit status: 0 done; 1 the arm has none of the scenarios; 2 bad arguments, an arm without
    speed limits (give --qd-max) or an --out that is an existing file; 3 an --out the system
    refuses to create or write (both checked before the run).
    """
    t_start = time.perf_counter()
    if view_runs and no_recordings:
        raise click.UsageError("--view shows DIR/recordings: it cannot go with --no-recordings")
    robot = _robot(robot_name, urdf, base, tip, qd_max)
    if start and robot.dof != 7:
        raise click.UsageError(f"--start is for 7-joint arms; {robot.name!r} has {robot.dof} joints")
    if robot.dof == 7 and scenarios:
        raise click.UsageError(
            f"--scenario: {robot.name!r} has 7 joints and runs its own scenario (redundant); leave --scenario out"
        )
    folder = check_out_dir(out)
    _run(
        robot,
        folder,
        quick,
        scenarios or SCENARIO_NAMES,
        (no_figures, no_recordings),
        no_progress,
        t_start,
        _command(click.get_current_context().params),
        start,
        hardware,
    )
    if view_runs:
        from dlsik.cli.view import serve_runs

        serve_runs(robot, folder / "recordings", port=port, base=base)


def _run(
    robot: Any,
    out: Path,
    quick: bool,
    names: tuple[str, ...],
    skip: tuple[bool, bool],
    no_progress: bool,
    t_start: float,
    command: str,
    start: tuple[float, ...] | None = None,
    hardware: bool = False,
) -> None:
    from dataclasses import replace

    from dlsik.experiments.reproduction import arm_parameters, plan, reproduce
    from dlsik.report import figure_count, figures_for, metrics_json, render_report
    from dlsik.report.document import json_ready

    if robot.dof == 7:
        _run_redundant(robot, out, quick, skip, no_progress, t_start, command, start)
        return
    params = arm_parameters(robot)
    built, missing, total = plan(robot, quick=quick, params=params, names=names, hardware=hardware)
    if not built:
        _fail(
            f"robot {robot.name!r} has none of the scenarios: " + "; ".join(missing.values()),
            EXIT_NO_SCENARIO,
        )
    if not no_progress:
        click.echo("compiling (first run only; later runs load the cached kernels) ...", err=True)
    for name, why in missing.items():
        if not no_progress:
            click.echo(f"not applicable: {name}: {why}", err=True)
    t_compile = _warm_up(robot, built, params)
    bar = _progress(total, "simulating", "step", no_progress, count=len(built))
    res = replace(
        reproduce(
            robot,
            quick=quick,
            params=params,
            names=tuple(built),
            progress=bar.update,
            hardware=hardware,
            on_scenario=bar.scenario,
        ),
        missing=missing,
    )
    bar.close()
    t_fig = time.perf_counter()
    doc = metrics_json(res)
    figures: dict[str, list[str]] = {}
    no_figures, no_recordings = skip
    if not no_figures:
        fig_bar = _progress(figure_count(res, detail=not quick), "figures", "fig", no_progress)
        figures = figures_for(
            res,
            doc,
            out,
            strip=not quick,
            detail=not quick,
            dpi=80 if quick else 110,
            progress=lambda: fig_bar.update(1),
        )
        fig_bar.close(f"{len({f for files in figures.values() for f in files})} written")
    t_rec = time.perf_counter()
    if not no_recordings:
        _write_recordings(res, out)
    seconds = {
        "compile_or_load": t_compile,
        "figures": t_rec - t_fig,
        "recordings": time.perf_counter() - t_rec,
        "command": time.perf_counter() - t_start,
    }
    doc["seconds"].update(seconds)
    (out / "metrics.json").write_text(json.dumps(doc, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    details = {
        name: {"description": r.scenario.description, "methods": r.details, "seconds": r.seconds}
        for name, r in res.scenarios.items()
    }
    details["sweeps"] = res.sweeps
    (out / "details.json").write_text(
        json.dumps(json_ready(details), indent=2, allow_nan=False) + "\n", encoding="utf-8"
    )
    (out / "report.md").write_text(render_report(res, doc, figures, command), encoding="utf-8")
    n_fig = len({f for files in figures.values() for f in files})
    n_rec = 0 if no_recordings else sum(len(r.recordings) for r in res.scenarios.values())
    click.echo(
        f"wrote {out / 'report.md'}, {out / 'metrics.json'}, {_count(n_fig, 'figure')} and "
        f"{_count(n_rec, 'recording')} in {time.perf_counter() - t_start:.1f} s"
    )


def _run_redundant(
    robot: Any,
    out: Path,
    quick: bool,
    skip: tuple[bool, bool],
    no_progress: bool,
    t_start: float,
    command: str,
    start: tuple[float, ...] | None = None,
) -> None:
    """The 7-joint scenario (dlsik.experiments.redundant) -> the same files as the 6R reproduction.

    ``start``: the seed of the search for the singular configuration (default the arm's own seed
    or its mid configuration); a scenario that cannot be built is reported, exit status 1.
    """
    import numpy as np

    from dlsik.errors import DlsikError
    from dlsik.experiments.redundant import redundant_samples, run_redundant
    from dlsik.experiments.reproduction import QUICK_TIME_SCALE, arm_parameters
    from dlsik.experiments.runner import versions
    from dlsik.report.document import json_ready, robot_json
    from dlsik.report.redundant import redundant_figure, redundant_json, redundant_markdown

    params, scale = arm_parameters(robot), QUICK_TIME_SCALE if quick else 1.0
    if not no_progress:
        click.echo("compiling (first run only; later runs load the cached kernels) ...", err=True)
    bar = _progress(redundant_samples(robot, params, scale), "simulating", "step", no_progress, count=1)
    seed = None if start is None else np.array(start, dtype=np.float64)
    try:
        t_sim = time.perf_counter()
        res = run_redundant(robot, params, time_scale=scale, progress=bar.update, seed=seed)
        bar.scenario(res.scenario.name, time.perf_counter() - t_sim)
    except DlsikError as exc:
        bar.close()
        _fail(
            f"the 7-joint scenario is not applicable on {robot.name!r}: {exc}; give another seed with "
            "--start Q1 .. Q7 [rad]",
            EXIT_NO_SCENARIO,
        )
    bar.close()
    missing = {n: "the 6R scenarios need a 6-joint arm; this one has 7 and runs the redundant scenario"
               for n in SCENARIO_NAMES}
    figure = None if skip[0] else redundant_figure(res, params.eps_band, out / "redundant.png").name
    if not skip[1]:
        folder = out / "recordings"
        folder.mkdir(exist_ok=True)
        for method, rec in res.recordings.items():
            rec.save(folder / f"{res.scenario.name}__{method}.npz")
    doc = redundant_json(res, params, robot_json(robot), versions(), missing,
                         {"command": time.perf_counter() - t_start})
    (out / "metrics.json").write_text(json.dumps(doc, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    details = {res.scenario.name: {"description": res.scenario.description, "methods": res.details,
                                   "seconds": res.seconds}}
    (out / "details.json").write_text(
        json.dumps(json_ready(details), indent=2, allow_nan=False) + "\n", encoding="utf-8"
    )
    (out / "report.md").write_text(redundant_markdown(doc, figure, command), encoding="utf-8")
    n_rec = 0 if skip[1] else len(res.recordings)
    click.echo(f"wrote {out / 'report.md'}, {out / 'metrics.json'}, {_count(0 if figure is None else 1, 'figure')} "
               f"and {_count(n_rec, 'recording')} in {time.perf_counter() - t_start:.1f} s")


class _Lines:
    """Progress without a terminal: no bar and no carriage returns, one line per scenario when
    it is done (:meth:`scenario`), one line per other phase (:meth:`close` with ``summary``)."""

    def __init__(self, total: int, desc: str, count: int = 0) -> None:
        self.desc, self.count, self.done = desc, count, 0

    def update(self, n: int = 1) -> None:
        pass

    def scenario(self, name: str, seconds: float) -> None:
        self.done += 1
        of = f" of {self.count}" if self.count else ""
        click.echo(f"{self.desc}: {name} done ({self.done}{of}, {seconds:.0f} s)", err=True)

    def close(self, summary: str | None = None) -> None:
        if summary is not None:
            click.echo(f"{self.desc}: {summary}", err=True)


class _Bar:
    """A tqdm bar on a terminal (updated per sample); a scenario done is shown in its postfix."""

    def __init__(self, total: int, desc: str, unit: str, off: bool) -> None:
        from tqdm import tqdm

        self.bar = tqdm(
            total=total, unit=unit, unit_scale=True, desc=desc, disable=off, file=sys.stderr, dynamic_ncols=True
        )
        self.update = self.bar.update

    def scenario(self, name: str, seconds: float) -> None:
        self.bar.set_postfix_str(f"{name} done", refresh=False)

    def close(self, summary: str | None = None) -> None:
        self.bar.close()


def _progress(total: int, desc: str, unit: str, off: bool, count: int = 0) -> Any:
    """A tqdm bar on a terminal; else one line per scenario (``count`` of them) and none per sample;
    nothing with ``off``."""
    if not off and not sys.stderr.isatty():
        return _Lines(total, desc, count)
    return _Bar(total, desc, unit, off)


def _count(n: int, noun: str) -> str:
    """'1 figure', '2 figures'."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _write_recordings(res: Any, out: Path) -> None:
    folder = out / "recordings"
    folder.mkdir(exist_ok=True)
    for name, r in res.scenarios.items():
        for method, rec in r.recordings.items():
            rec.save(folder / f"{name}__{method}.npz")


__all__ = ["EXIT_BAD_OUT", "EXIT_NO_SCENARIO", "SCENARIO_NAMES", "check_out_dir", "reproduce_command"]
