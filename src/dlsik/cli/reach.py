"""``dlsik reach ROBOT | --urdf ... --resolution R --orientations N [--workers N | --scheduler ADDR] --out DIR``.

Writes DIR/map.zarr (resumed when it exists with the same settings), DIR/summary.json and the
figures DIR/reachability.png, DIR/sigma_min.png. Exit status: 0 when the map is complete;
2 for bad arguments (including an existing map of other settings or damaged layout, a map
another process is writing, a malformed --scheduler address); 3 when the system refuses to
write DIR or the scheduler cannot be reached; 1 when stopped by Ctrl-C (the blocks written
are kept and the same command resumes). summary.json is strict JSON: ``null`` stands for a
value that is not finite (an unbounded joint limit or reach).
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import click
import numpy as np

from dlsik.cli import EXIT_OS, CommandFailure, main
from dlsik.cli._reach_tree import tree_map_options
from dlsik.cli._obstacles import collision_of, obstacle_options
from dlsik.cli._robot import resolve_robot, robot_options
from dlsik.errors import DlsikError

__all__ = ["EXIT_STOPPED", "SCHEDULER_TIMEOUT_S", "reach_command"]

EXIT_STOPPED = 1  # as every dlsik command: interrupted (Ctrl-C); the map resumes on the next run
SCHEDULER_TIMEOUT_S = 30.0  # [s] to reach a --scheduler


def _connect(client_class: Any, scheduler: str) -> Any:
    """A client of the scheduler at ``scheduler``: exit 2 for a malformed address, 3 when it cannot be reached."""
    try:
        return client_class(scheduler, timeout=SCHEDULER_TIMEOUT_S)
    except (ValueError, TypeError) as exc:
        raise click.BadParameter(f"expected a Dask scheduler address such as tcp://HOST:PORT, got {scheduler!r} "
                                 f"({exc})", param_hint="--scheduler") from None
    except OSError as exc:
        raise CommandFailure(f"--scheduler: cannot reach the Dask scheduler at {scheduler!r} within "
                             f"{SCHEDULER_TIMEOUT_S:g} s ({exc}); is it running, and is the address right?",
                             EXIT_OS) from None


def _memory_limit(ctx: click.Context, param: click.Parameter, value: float) -> float:
    if not np.isfinite(value):
        raise click.BadParameter(f"expected a finite number of GiB > 0, got {value}")
    return value


@contextlib.contextmanager
def _client(workers: int | None, scheduler: str | None) -> Iterator[Any]:
    """No client (the embedded engine), a local cluster of ``workers`` processes, or ``scheduler``'s."""
    if workers is None and scheduler is None:
        yield None
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise click.UsageError("--workers and --scheduler need Dask: pip install 'dlsik[distributed]'") from None
    if scheduler is not None:
        with _connect(Client, scheduler) as client:
            yield client
        return
    share = max(1, (os.cpu_count() or 1) // workers)  # type: ignore[operator]
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=":0", env={"NUMBA_NUM_THREADS": str(share)}) as cluster, \
            Client(cluster) as client:
        yield client


@contextlib.contextmanager
def _reports() -> Iterator[None]:
    """Show the map's warnings (the damaged parts a resume recomputes) as one line each on stderr."""
    import logging

    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("warning: %(message)s"))
    logger = logging.getLogger("dlsik.reach")
    logger.addHandler(handler)
    try:
        yield
    finally:
        logger.removeHandler(handler)


def _summary(m: Any) -> dict[str, Any]:
    """What summary.json holds (strict JSON: a non-finite value is written as null)."""
    from dlsik.reach.layout import json_safe

    reached = m.solutions > 0
    return json_safe({
        "robot": m.attrs["robot"], "settings": m.settings.as_dict(), "grid": m.attrs["grid"],
        "voxels": int(np.prod(m.shape)), "voxels_reached": int(reached.sum()),
        "mean_reachability": float(np.mean(m.reachability)),
        "solutions": int(m.solutions.sum()), "solutions_in_band": int(m.in_band.sum()),
        "median_sigma_min": float(np.nanmedian(m.sigma_min)) if reached.any() else None,
        "run": {"blocks": m.stats.blocks, "skipped": m.stats.skipped, "targets": m.stats.targets,
                "seconds": m.stats.seconds, "targets_per_second": m.stats.throughput},
        "versions": m.attrs["versions"],
        "collision": m.attrs.get("collision", {"enabled": False}),
        "repaired": list(m.stats.repaired),
        **({"tree": m.attrs["tree"]} if "tree" in m.attrs else {}),
    })


@main.command("reach")
@robot_options
@click.option("--resolution", type=float, default=0.05, show_default=True, help="Voxel edge [m].")
@click.option("--orientations", type=int, default=None,
              help="Orientations per voxel (uniform on SO(3); about z for --task planar). Default 32, 1 for position.")
@click.option("--task", type=click.Choice(["pose", "position", "planar"]), default=None,
              help="What a target fixes: the full pose, the position, or x, y and the rotation about z. "
              "Default: pose; position for an arm of fewer than 6 joints (with a notice), unless --orientations > 1.")
@click.option("--plane", type=float, default=None, help="One-layer grid at this z [m] (planar arms).")
@click.option("--bounds", type=float, nargs=6, default=None, metavar="X0 X1 Y0 Y1 Z0 Z1",
              help="Grid bounds [m] in the base frame (default: the cube around the arm's reach).")
@click.option("--attempts", type=int, default=8, show_default=True, help="IK starts per target.")
@click.option("--eps", type=float, default=0.04, show_default=True, help="Damping band: sigma_min < eps.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of every IK start.")
@click.option("--chunk", type=int, default=16, show_default=True, help="Voxels per block edge (one task each).")
@click.option("--workers", type=click.IntRange(min=1), default=None, help="Start a local Dask cluster of N processes.")
@click.option("--scheduler", default=None, metavar="ADDR", help="Run on the Dask cluster at ADDR (tcp://host:port).")
@click.option("--memory-limit", type=click.FloatRange(min=0, min_open=True), default=8.0, show_default=True,
              callback=_memory_limit, help="Most memory the map may take at its peak [GiB].")
@click.option("--out", "out", required=True, type=click.Path(file_okay=False), metavar="DIR",
              help="Folder for map.zarr, summary.json and the figures (created if missing).")
@click.option("--no-figures", is_flag=True, help="Skip the PNG figures.")
@click.option("--map-tip", "map_tip", default=None, metavar="TIP",
              help="With several --tip (a tree): the tip mapped (default the first --tip); the others are free "
                   "unless held.")
@click.option("--hold", "hold", multiple=True, metavar="TIP[:X,Y,Z[,W,X,Y,Z]]",
              help="With several --tip: keep TIP at its pose in the start configuration (home, else mid-range), "
                   "or at the pose given, in every solve (repeatable).")
@click.option("--hold-q", "hold_q", default=None, metavar="Q",
              help="With --hold: the start configuration whose poses the held tips keep, one value per joint "
                   "(commas or spaces) [rad or m]; default home, else mid-range.")
@click.option("--no-progress", is_flag=True, help="No progress bar.")
@obstacle_options
def reach_command(robot_name: str | None, urdf: str | None, base: str | None, tip: tuple[str, ...], resolution: float,
                  orientations: int | None, task: str | None, plane: float | None, bounds: tuple[float, ...] | None,
                  attempts: int, eps: float, seed: int, chunk: int, workers: int | None, scheduler: str | None,
                  memory_limit: float, out: str, no_figures: bool, no_progress: bool, map_tip: str | None = None,
                  hold: tuple[str, ...] = (), hold_q: str | None = None, obstacles: str | None = None,
                  min_distance: float = 0.01) -> None:
    """Reachability and singularity map of an arm's workspace, stored in DIR/map.zarr.

    With --obstacles FILE only collision-free solutions count (self-collision included).
    """
    from dlsik.reach import MapAccessError, compute
    from dlsik.reach.figures import slice_figures

    robot = resolve_robot(robot_name, urdf, base, tip)
    tree_options = tree_map_options(robot, map_tip, hold, hold_q)
    collision = collision_of(obstacles, min_distance)
    if workers is not None and scheduler is not None:
        raise click.UsageError("give --workers N (a local cluster) or --scheduler ADDR, not both")
    out_dir = Path(out)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CommandFailure(f"--out: cannot create {out!r}: {exc.strerror or exc}", EXIT_OS) from exc
    box = None if not bounds else np.array(bounds).reshape(3, 2)
    with _client(workers, scheduler) as client, _reports():
        try:
            m = compute(robot, resolution=resolution, bounds=box, orientations=orientations, task=task, plane=plane,
                        attempts=attempts, eps=eps, seed=seed, chunk=chunk, out=out_dir / "map.zarr", client=client,
                        progress=not no_progress, memory_limit=int(memory_limit * 2**30), collision=collision,
                        **tree_options)
        except MapAccessError as exc:
            raise CommandFailure(str(exc), EXIT_OS) from exc
        except DlsikError as exc:
            raise click.UsageError(str(exc)) from exc
        except KeyboardInterrupt:
            click.echo(f"stopped; the blocks written are kept in {out_dir / 'map.zarr'}: run the same command "
                       "again to finish the map", err=True)
            sys.exit(EXIT_STOPPED)
    summary = _summary(m)
    try:
        (out_dir / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n",
                                              encoding="utf-8")
    except OSError as exc:
        raise CommandFailure(f"--out: cannot write {str(out_dir / 'summary.json')!r}: {exc.strerror or exc}",
                             EXIT_OS) from exc
    figures = [] if no_figures else slice_figures(m, out_dir)
    if "tree" in summary:
        held = summary["tree"]["held"]
        click.echo(f"{robot.name}: map of tip {summary['tree']['map_tip']}; held: {', '.join(held) or 'none'}; "
                   f"free: {', '.join(summary['tree']['free']) or 'none'}")
    click.echo(f"{robot.name}: {summary['voxels']} voxels x {m.settings.orientations} orientations, "
               f"{summary['voxels_reached']} voxels reached, mean reachability {summary['mean_reachability']:.3f}")
    click.echo(f"{m.stats.blocks} blocks computed, {m.stats.skipped} already stored, "
               f"{m.stats.throughput:,.0f} targets/s")
    click.echo(f"map: {out_dir / 'map.zarr'}" + "".join(f"\nfigure: {p}" for p in figures))
