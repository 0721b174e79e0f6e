"""The robot arguments every command shares: ``ROBOT`` (a built-in name) or ``--urdf PATH --base LINK --tip LINK``.

``--tip`` may repeat: ``--tip left_tcp --tip right_tcp`` builds the kinematic tree of the
joints on the paths to both tips (a :class:`dlsik.model.TreeRobot`, docs/trees.md), with the
tips in the order given. A command that takes one chain only says so with :func:`single_tip`.

Use :func:`robot_options` on a command whose first argument is the robot, then
:func:`resolve_robot` inside it::

    @main.command("view")
    @robot_options
    def view_command(robot_name, urdf, base, tip, ...):
        robot = resolve_robot(robot_name, urdf, base, tip)

A xacro file (``--urdf arm.urdf.xacro``) takes ``--xacro-arg NAME:=VALUE`` and ``--package
NAME=PATH`` (both repeatable) and ``--trust-xacro`` (:func:`xacro_options`, part of
:func:`robot_options`; a command with its own ``--urdf`` adds them itself). They are kept in
the click context, so :func:`resolve_robot` finds them without more parameters.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Sequence
from typing import Any

import click

from dlsik.errors import DlsikError
from dlsik.model import Robot
from dlsik.model.registry import list_robots, load_robot

__all__ = ["robot_options", "xacro_options", "resolve_robot", "xacro_settings", "expanded_urdf", "did_you_mean",
           "tip_option", "tips_of", "single_tip"]

_META = "dlsik.xacro"  # ctx.meta key of the xacro options


def did_you_mean(name: str, choices: list[str] | tuple[str, ...]) -> str:
    """``"; did you mean 'a', 'b'?"`` from the close ``choices`` (difflib), or ``""``."""
    close = difflib.get_close_matches(str(name), list(choices), n=3, cutoff=0.7)
    return f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""


def _store(key: str, parse: Callable[[str, str], tuple[str, str]] | None = None) -> Callable[..., Any]:
    def callback(ctx: click.Context, param: click.Parameter, value: Any) -> Any:
        settings = ctx.meta.setdefault(_META, {"mappings": {}, "packages": {}, "trusted": False})
        if parse is None:
            settings[key] = bool(value)
        else:
            for item in value:
                name, text = parse(item, "--" + param.name.replace("_", "-"))  # type: ignore[union-attr]
                settings[key][name] = text
        return value

    return callback


def _xacro_arg(item: str, option: str) -> tuple[str, str]:
    name, sep, value = item.partition(":=")
    if not sep or not name.strip():
        raise click.BadParameter(f"expected NAME:=VALUE (a xacro argument), got {item!r}", param_hint=option)
    return name.strip(), value


def _package(item: str, option: str) -> tuple[str, str]:
    name, sep, path = item.partition("=")
    if not sep or not name.strip() or not path:
        raise click.BadParameter(f"expected NAME=PATH (a ROS package and its folder), got {item!r}", param_hint=option)
    return name.strip(), path


def xacro_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """Add ``--xacro-arg NAME:=VALUE``, ``--package NAME=PATH`` and ``--trust-xacro`` to a command."""
    command = click.option("--trust-xacro", is_flag=True, expose_value=False, callback=_store("trusted"),
                           help="With a .xacro --urdf: run full xacro (a xacro file is code: only for files you "
                                "trust). Default: untrusted, plain expressions, no environment, files only in "
                                "its folder and its packages.")(command)
    command = click.option("--package", "package", multiple=True, metavar="NAME=PATH", expose_value=False,
                           callback=_store("packages", _package),
                           help="With a .xacro --urdf: the folder of ROS package NAME for $(find NAME) "
                                "(repeatable).")(command)
    return click.option("--xacro-arg", "xacro_arg", multiple=True, metavar="NAME:=VALUE", expose_value=False,
                        callback=_store("mappings", _xacro_arg),
                        help="With a .xacro --urdf: a xacro argument, e.g. robot_name:=wx250s (repeatable).")(command)


def expanded_urdf(path: str) -> str:
    """``path``, or for a ``.xacro`` the URDF file it expands to (with the command's xacro options)
    in a new temporary folder: for readers of URDF files (the viewer's meshes, the benchmark's peers)."""
    if not str(path).endswith(".xacro"):
        return path
    import tempfile
    from pathlib import Path

    from dlsik.model.xacro import expand_xacro

    settings = xacro_settings()
    text = expand_xacro(path, mappings=settings["mappings"], packages=settings["packages"], trusted=settings["trusted"])
    name = Path(path).name.removesuffix(".xacro").removesuffix(".urdf") + ".urdf"
    out = Path(tempfile.mkdtemp(prefix="dlsik-xacro-")) / name
    out.write_text(text, encoding="utf-8")
    return str(out)


def xacro_settings() -> dict[str, Any]:
    """The xacro options of the running command: ``mappings``, ``packages``, ``trusted``."""
    ctx = click.get_current_context(silent=True)
    found = ctx.meta.get(_META) if ctx is not None else None
    return found or {"mappings": {}, "packages": {}, "trusted": False}


TIP_HELP = ("With --urdf: the tip link of the chain; repeat it for a kinematic tree with several tips "
            "(e.g. --tip left_tcp --tip right_tcp).")


def tip_option(help: str = TIP_HELP) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """The ``--tip LINK`` option, repeatable: the command gets a tuple of names (empty when not given)."""
    return click.option("--tip", "tip", multiple=True, metavar="LINK", help=help)


def tips_of(tip: str | Sequence[str] | None) -> str | tuple[str, ...] | None:
    """``--tip`` as the loaders take it: None (not given), one name, or a tuple of several."""
    if tip is None or isinstance(tip, str):
        return tip
    tips = tuple(tip)
    if not tips:
        return None
    return tips[0] if len(tips) == 1 else tips


def single_tip(tip: str | Sequence[str] | None, what: str) -> str | None:
    """``--tip`` for a command that takes one chain: a usage error (exit 2) for several tips."""
    tips = tips_of(tip)
    if isinstance(tips, tuple):
        raise click.BadParameter(f"{what} takes one chain, one --tip; got {len(tips)}: {', '.join(tips)} "
                                 "(several tips build a tree: dlsik ik, view, reach and robots take it)",
                                 param_hint="--tip")
    return tips


def robot_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """Add ``[ROBOT]``, ``--urdf PATH``, ``--base LINK``, ``--tip LINK`` (repeatable) and :func:`xacro_options`."""
    command = xacro_options(command)
    command = tip_option()(command)
    command = click.option("--base", default=None, metavar="LINK",
                           help="With --urdf: the base link of the chain (default: the URDF's root).")(command)
    command = click.option("--urdf", type=click.Path(dir_okay=False), default=None, metavar="PATH",
                           help="A URDF file instead of a built-in ROBOT (needs --tip).")(command)
    return click.argument("robot_name", metavar="[ROBOT]", required=False)(command)


def resolve_robot(robot_name: str | None, urdf: str | None, base: str | None,
                  tip: str | Sequence[str] | None) -> Robot:
    """The robot a command names: a built-in ``robot_name`` or ``urdf`` with ``tip`` (and ``base``).

    ``tip``: one link name, or several (a tuple, ``--tip`` repeated) for a kinematic tree.
    Raises click's usage errors (exit status 2) with one line saying what is wrong.
    """
    tip = tips_of(tip)
    if urdf is None:
        if base is not None or tip is not None:
            raise click.UsageError("--base and --tip go with --urdf PATH")
        if robot_name is None:
            raise click.UsageError(f"expected a ROBOT or --urdf PATH --tip LINK; robots: {', '.join(list_robots())}")
        if robot_name not in list_robots():
            raise click.BadParameter(f"unknown robot {robot_name!r}{did_you_mean(robot_name, list_robots())}; "
                                     f"robots: {', '.join(list_robots())}", param_hint="ROBOT")
        return load_robot(robot_name)
    if robot_name is not None:
        raise click.UsageError(f"give either ROBOT ({robot_name!r}) or --urdf PATH, not both")
    if tip is None:
        raise click.UsageError("--urdf needs --tip LINK (the tip link of the chain)")
    try:  # a file the system refuses to read is exit status 3, not bad input
        open(urdf, "rb").close()  # noqa: SIM115
    except (PermissionError, IsADirectoryError) as exc:
        from dlsik.cli import EXIT_OS, CommandFailure

        raise CommandFailure(f"--urdf {urdf!r} cannot be read: {exc.strerror or type(exc).__name__}", EXIT_OS) from None
    except OSError:
        pass  # missing, a bad name, ...: the loader says which (exit status 2)
    settings = xacro_settings()
    is_xacro = str(urdf).endswith(".xacro")
    if not is_xacro and (settings["mappings"] or settings["packages"] or settings["trusted"]):
        raise click.UsageError("--xacro-arg, --package and --trust-xacro go with a .xacro file as --urdf")
    extra = dict(settings) if is_xacro else {}
    try:
        return Robot.from_urdf(urdf, tip=tip, base=base, **extra)
    except DlsikError as exc:
        raise OptionError(option_message(str(exc))) from exc
    except OSError as exc:
        raise click.BadParameter(f"cannot read {urdf!r}: {exc.strerror or exc}", param_hint="--urdf") from exc


class OptionError(click.BadParameter):
    """A bad option value whose message already starts with the option's name (``--tip: ...``)."""

    def format_message(self) -> str:
        return self.message


def option_message(message: str) -> str:
    """A model error as the option it is about: ``tip: ...`` -> ``--tip: ...``, else ``--urdf: ...``."""
    for own in ("path: ", "urdf: "):  # the loader's argument is --urdf itself
        message = message.removeprefix(own)
    for field in ("tip", "base"):
        if message.startswith(field + ": "):
            return f"--{field}: {message[len(field) + 2:]}"
    return f"--urdf: {message}"
