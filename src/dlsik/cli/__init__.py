"""The ``dlsik`` command line: the only place that wires experiments to files and plots."""

from __future__ import annotations

import click

from dlsik import __version__

__all__ = ["main"]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="dlsik")
def main() -> None:
    """Singularity-robust inverse kinematics by damped least squares."""


def _register() -> None:
    # each sub-command lives in its own module; importing it adds it to ``main``
    from dlsik.cli import robots  # noqa: F401
    from dlsik.cli import ik  # noqa: F401
    from dlsik.cli import bench  # noqa: F401
    from dlsik.cli import reproduce  # noqa: F401
    from dlsik.cli import reach  # noqa: F401


_register()
