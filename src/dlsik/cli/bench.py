"""``dlsik bench [--quick]``: position IK side by side with the installed peers (dlsik.bench.ik)."""

from __future__ import annotations

import click

from dlsik.cli import main

__all__ = ["bench_command"]


@main.command("bench")
@click.option("--quick", is_flag=True, help="100 targets per arm and 5,000 in the batch (well under a minute).")
@click.option("--configs", type=click.IntRange(min=10), default=None,
              help="Targets per arm (default 500; 100 with --quick).")
@click.option("--batch", type=click.IntRange(min=0), default=None,
              help="Targets in the batch-throughput run (default 20,000; 5,000 with --quick; 0 skips it).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seed of the configurations.")
def bench_command(quick: bool, configs: int | None, batch: int | None, seed: int) -> None:
    """Success and time against roboticstoolbox ik_LM, TRAC-IK and a Pinocchio loop, as ratios."""
    from dlsik.bench.ik import run  # heavy peers are imported only when benchmarking

    run(configs=configs or (100 if quick else 500),
        batch=batch if batch is not None else (5_000 if quick else 20_000), seed=seed, echo=click.echo)
