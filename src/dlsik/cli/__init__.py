"""The ``dlsik`` command line: the only place that wires experiments to files and plots.

No traceback reaches a user: :class:`DlsikGroup` turns every failure of a command into one
line on stderr and one of the exit codes below (they are listed in ``dlsik --help`` too).
"""

from __future__ import annotations

import errno
import warnings
from typing import Any

import click

from dlsik import __version__, _compile
from dlsik.errors import DlsikError

__all__ = ["main", "DlsikGroup", "EXIT_OK", "EXIT_FAILED", "EXIT_USAGE", "EXIT_OS", "EXIT_INTERNAL"]

EXIT_OK = 0  # the command did what was asked
EXIT_FAILED = 1  # it ran but did not succeed (``dlsik ik``: no solution found); also click's "Aborted!"
EXIT_USAGE = 2  # bad arguments or bad input: click's usage errors, every dlsik.DlsikError, and a missing
# optional extra (an ImportError: the message says which ``pip install 'dlsik[...]'``)
EXIT_OS = 3  # the operating system refused to read or write a file or folder (an input file that
# is missing or malformed is bad input, EXIT_USAGE)
EXIT_INTERNAL = 4  # anything else is a bug in dlsik: one line, "internal error: ...; please report"

EXIT_CODES_HELP = f"""Exit status: {EXIT_OK} success; {EXIT_FAILED} the command ran but did not succeed
(dlsik ik: no solution) or was interrupted; {EXIT_USAGE} bad arguments or bad input (including
a missing or malformed URDF); {EXIT_OS} the system refused to read or write a file or folder;
{EXIT_INTERNAL} an internal error (a bug: please report it). A missing optional extra is {EXIT_USAGE},
with the pip command. Every failure is one line on stderr, naming the option it is about."""


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                  file: Any = None, line: str | None = None) -> None:
    """A warning on the command line: ``warning: <one line>`` on stderr."""
    click.echo(f"warning: {_one_line(str(message))}", err=True)


class CommandFailure(click.ClickException):
    """A failure of a command, shown as ``Error: <one line>`` on stderr with ``exit_code``."""

    def __init__(self, message: str, exit_code: int) -> None:
        super().__init__(_one_line(message))
        self.exit_code = exit_code


def _os_message(exc: OSError) -> str:
    what = exc.strerror or type(exc).__name__
    where = f": {exc.filename!r}" if exc.filename is not None else ""
    return f"{what}{where}"


def _usage_line(exc: click.UsageError) -> str:
    hint = f"; try '{exc.ctx.command_path} --help'" if exc.ctx is not None else ""
    message = _with_option(exc.format_message(), exc.ctx.command if exc.ctx is not None else None)
    return message.rstrip(".") + hint


# the optional extra that installs a module (``pip install 'dlsik[EXTRA]'``)
_EXTRAS = {"meshcat": "viewer", "dask": "distributed", "distributed": "distributed", "zarr": "distributed",
           "mujoco": "mjcf", "robot_descriptions": "descriptions", "pinocchio": "peers", "roboticstoolbox": "peers",
           "pytracik": "peers", "xacro": None}


def _missing_module(exc: ImportError) -> str:
    name = (exc.name or str(exc)).split(".")[0]
    extra = _EXTRAS.get(name, None)
    how = f"pip install 'dlsik[{extra}]'" if extra else f"pip install {name}"
    return f"this needs the optional package {name!r}, which is not installed: {how}"


def _with_option(message: str, command: click.Command | None) -> str:
    """``"eps_band: ..."`` -> ``"--eps-band: ..."`` when ``eps_band`` is an option of ``command``."""
    field, sep, rest = message.partition(": ")
    if command is None or not sep or not field.isidentifier():
        return message
    for param in command.params:
        if isinstance(param, click.Option) and param.name == field:
            return f"{max(param.opts, key=len)}: {rest}"
    return message


def _as_failure(exc: Exception, command: click.Command | None = None) -> Exception:
    """The one-line failure that stands for ``exc``, or ``exc`` itself when click shows it well."""
    if isinstance(exc, getattr(click.exceptions, "NoArgsIsHelpError", ())):
        return exc  # ``dlsik ik`` alone prints its help
    if isinstance(exc, click.UsageError):
        return CommandFailure(_usage_line(exc), exc.exit_code)
    if isinstance(exc, (click.exceptions.ClickException, click.exceptions.Exit, click.exceptions.Abort)):
        return exc
    if isinstance(exc, DlsikError):
        return CommandFailure(_with_option(str(exc), command), EXIT_USAGE)
    if isinstance(exc, ModuleNotFoundError) and not (exc.name or "dlsik").startswith("dlsik"):
        # an optional extra that is not installed: the same code for every command
        return CommandFailure(_missing_module(exc), EXIT_USAGE)
    if isinstance(exc, OSError):
        return exc if exc.errno == errno.EPIPE else CommandFailure(_os_message(exc), EXIT_OS)
    return CommandFailure(f"internal error: {type(exc).__name__}: {exc}; please report", EXIT_INTERNAL)


def _set_quiet(ctx: click.Context, param: click.Parameter, value: bool) -> None:
    if value:
        _compile.quiet(True)  # restored when the command ends (DlsikGroup.invoke)


def _quiet_option() -> click.Option:
    """``--quiet`` of every command: no "compiling kernels (first use)" line on stderr."""
    return click.Option(["--quiet"], is_flag=True, expose_value=False, is_eager=True, callback=_set_quiet,
                        help="No \"dlsik: compiling kernels (first use only) ...\" line on stderr.")


class DlsikGroup(click.Group):
    """A click group whose commands never end in a traceback, and fail in one line.

    A usage error keeps click's exit code (2) but is one line with a ``--help`` hint; a
    :class:`~dlsik.errors.DlsikError` exits with ``EXIT_USAGE``, an :class:`OSError` with
    ``EXIT_OS``, any other exception with ``EXIT_INTERNAL``; ``sys.exit`` keeps its code. A
    closed pipe (``dlsik robots | head``) is left to click, which exits quietly.
    """

    def add_command(self, cmd: click.Command, name: str | None = None) -> None:
        """Add ``cmd`` with a ``--quiet`` option unless it has its own (``dlsik warmup``)."""
        if not any(p.name == "quiet" for p in cmd.params):
            cmd.params.append(_quiet_option())
        super().add_command(cmd, name)

    def make_context(self, info_name: str | None, args: list[str], parent: click.Context | None = None,
                     **extra: Any) -> click.Context:
        try:
            return super().make_context(info_name, args, parent, **extra)
        except Exception as exc:  # noqa: BLE001 - see _as_failure
            failure = _as_failure(exc)
            if failure is exc:
                raise
            raise failure from exc

    def invoke(self, ctx: click.Context) -> Any:
        try:
            # the first-use compile notice is shown whatever stderr is (--quiet: not at all)
            with warnings.catch_warnings(), _compile.announce():
                warnings.showwarning = _show_warning  # one line each, without Python's source line
                return super().invoke(ctx)
        except Exception as exc:  # noqa: BLE001 - the one place that turns any failure into one line
            name = ctx.invoked_subcommand
            failure = _as_failure(exc, self.get_command(ctx, name) if name else None)
            if failure is exc:
                raise
            raise failure from exc


@click.group(cls=DlsikGroup, context_settings={"help_option_names": ["-h", "--help"]}, epilog=EXIT_CODES_HELP)
@click.version_option(__version__, prog_name="dlsik")
def main() -> None:
    """Singularity-robust inverse kinematics by damped least squares.

    Angles are in radians and lengths in metres everywhere; commands that print or read
    joint values take --deg for degrees.
    """


def _register() -> None:
    # each sub-command lives in its own module; importing it adds it to ``main``
    from dlsik.cli import robots  # noqa: F401
    from dlsik.cli import ik  # noqa: F401
    from dlsik.cli import bench  # noqa: F401
    from dlsik.cli import reproduce  # noqa: F401
    from dlsik.cli import view  # noqa: F401
    from dlsik.cli import warmup  # noqa: F401
    from dlsik.cli import reach  # noqa: F401


_register()

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
