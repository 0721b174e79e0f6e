"""``dlsik warmup``: compile every kernel into numba's cache, once, with a progress bar."""

from __future__ import annotations

import os

import click

from dlsik.cli import main

__all__ = ["warmup_command"]


@main.command("warmup")
@click.option("--quiet", is_flag=True, help="No progress bar; print only the summary line.")
def warmup_command(quiet: bool) -> None:
    """Compile every kernel into the cache, once (later runs load them in well under a second).

    The cache is numba's: NUMBA_CACHE_DIR if set, else the package's __pycache__ folders.
    """
    from dlsik.warmup import warmup

    report = warmup(progress=not quiet)
    where = os.environ.get("NUMBA_CACHE_DIR") or "the package's __pycache__ folders"
    state = f"compiled {report.compiled} kernels" if report.compiled else "all kernels were already cached"
    click.echo(f"dlsik warmup: {state} in {report.seconds:.1f} s (cache: {where})")
