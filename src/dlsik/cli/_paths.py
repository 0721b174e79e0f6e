"""Output paths of the commands, checked before anything runs.

A name that cannot be a path (not valid UTF-8, an existing file where a folder is asked for,
a folder where a file is asked for) is bad input (exit status 2); a path the operating system
refuses to create or write (a permission, a read-only place such as ``/sys`` or ``/proc``, a
file in the middle of the path, a name too long) exits with 3. Each is one line that names
the option.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from dlsik.cli import EXIT_OS, EXIT_USAGE, CommandFailure

__all__ = ["writable_folder", "writable_file"]

_PROBE = ".dlsik-write-probe"


def _utf8(value: str, option: str) -> None:
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise CommandFailure(f"{option} {value.encode('utf-8', 'surrogateescape')!r}: the name is not valid "
                             "UTF-8; give a name in UTF-8", EXIT_USAGE) from None


def _refused(option: str, value: str, exc: OSError, what: str) -> CommandFailure:
    reason = exc.strerror or type(exc).__name__
    return CommandFailure(f"{option} {value!r} cannot be written: {reason}; give {what} you can write", EXIT_OS)


def writable_folder(value: str, option: str = "--out") -> Path:
    """The folder ``value``, created and proven writable (a probe file is written and removed)."""
    _utf8(value, option)
    path = Path(value)
    try:
        if path.exists() and not path.is_dir():
            raise CommandFailure(f"{option} {value!r} exists and is not a folder; give a folder for the results",
                                 EXIT_USAGE)
        path.mkdir(parents=True, exist_ok=True)
        probe = path / _PROBE
        probe.write_text("", encoding="utf-8")
        probe.unlink()
    except OSError as exc:
        raise _refused(option, value, exc, "a folder") from None
    return path


def writable_file(value: str, option: str) -> Path:
    """The file ``value`` to be written: its folder created and proven writable, the file not
    touched (an existing file is replaced only when the command writes it)."""
    _utf8(value, option)
    path = Path(value)
    try:
        if path.is_dir():
            raise CommandFailure(f"{option} {value!r} is a folder; give a file name", EXIT_USAGE)
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.exists() and not os.access(path, os.W_OK):
            raise PermissionError(13, "Permission denied", str(path))
        fd, probe = tempfile.mkstemp(prefix=_PROBE, dir=path.parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        if isinstance(exc, FileExistsError):  # mkdir of a parent that is a file
            exc = NotADirectoryError(20, os.strerror(20))
        raise _refused(option, value, exc, "a file") from None
    return path
