"""``dlsik warmup``: compile every kernel into numba's cache, once, with a progress bar."""

from __future__ import annotations

import os

import click

from dlsik.cli import main

__all__ = ["warmup_command"]


@main.command("warmup")
@click.option("--quiet", is_flag=True, help="No progress bar; print only the summary line.")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Worker processes compiling a share of the kernels each (default: DLSIK_WARMUP_WORKERS, "
                   "else the cores, at most 4; 1 compiles in this process).")
def warmup_command(quiet: bool, workers: int | None) -> None:
    """Compile every kernel into the cache, once (later runs load them in well under a second).

    The cache is numba's: NUMBA_CACHE_DIR if set, else the package's __pycache__ folders.
    """
    from dlsik.warmup import default_workers, warmup

    report = warmup(progress=not quiet, workers=workers or default_workers())
    where = os.environ.get("NUMBA_CACHE_DIR") or "the package's __pycache__ folders"
    state = f"compiled {report.compiled} kernels" if report.compiled else "all kernels were already cached"
    click.echo(f"dlsik warmup: {state} in {report.seconds:.1f} s (cache: {where})")
