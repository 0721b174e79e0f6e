"""``dlsik bench [--quick] [--urdf PATH --base LINK --tip LINK]``: position IK side by side with
the installed peers (dlsik.bench.ik), on the standard arms or on the chain of a URDF file."""

from __future__ import annotations

import click

from dlsik.cli import main
from dlsik.cli._robot import expanded_urdf, resolve_robot, single_tip, tip_option, xacro_options

__all__ = ["bench_command"]


@main.command("bench")
@click.option("--quick", is_flag=True, help="100 targets per arm and 5,000 in the batch (well under a minute).")
@click.option("--configs", type=click.IntRange(min=10), default=None,
              help="Targets per arm (default 500; 100 with --quick).")
@click.option("--batch", type=click.IntRange(min=0), default=None,
              help="Targets in the batch-throughput run (default 20,000; 5,000 with --quick; 0 skips it).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seed of the configurations.")
@click.option("--urdf", type=click.Path(exists=True, dir_okay=False), default=None, metavar="PATH",
              help="Benchmark the chain of this URDF file instead of the standard arms (needs --tip).")
@click.option("--base", default=None, metavar="LINK", help="With --urdf: the base link (default: the URDF's root).")
@tip_option("With --urdf: the tip link of the chain (one: the peers take a chain).")
@click.option("--position-only", is_flag=True, help="With --urdf: position-only goals (for arms with < 6 joints).")
@xacro_options
def bench_command(quick: bool, configs: int | None, batch: int | None, seed: int, urdf: str | None,
                  base: str | None, tip: tuple[str, ...], position_only: bool) -> None:
    """Success and time against roboticstoolbox ik_LM, TRAC-IK and a Pinocchio loop, as ratios."""
    from dlsik.bench.arms import ARMS, user_arm
    from dlsik.bench.ik import run  # heavy peers are imported only when benchmarking

    arms = ARMS
    tip = single_tip(tip, "dlsik bench")
    if urdf is not None:
        robot = resolve_robot(None, urdf, base, tip)  # the shared checks and messages (tip, links, file)
        if urdf.endswith(".xacro"):  # the peers read URDF: give them the expanded text
            urdf = expanded_urdf(urdf)
        tip = robot.frame_names[-1]  # a prefixed tip (robot_name/...) as the model found it
        arms = (user_arm(urdf, tip, base, position_only=position_only),)
    elif base is not None or tip is not None or position_only:
        raise click.UsageError("--base, --tip and --position-only go with --urdf PATH")
    run(configs=configs or (100 if quick else 500),
        batch=batch if batch is not None else (5_000 if quick else 20_000), seed=seed, echo=click.echo, arms=arms)
