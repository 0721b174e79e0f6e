"""``dlsik robots``: the built-in robot models."""

from __future__ import annotations

import click

from dlsik.cli import main


@main.command("robots")
def robots_command() -> None:
    """List the built-in robot models."""
    click.echo("built-in robots: (registry not built yet)")
