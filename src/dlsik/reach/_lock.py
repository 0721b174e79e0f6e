"""One writer per map: an exclusive lock on the file ``<map>.lock`` beside the map's folder.

The lock is the operating system's (``flock``), so it dies with its process, even one killed
with SIGKILL: a lock file left by a dead writer is stale by construction and the next run
takes it. The file records the holder's pid, host and start time, for the message that
refuses a second writer. A clean release deletes the file; a taker checks that the file it
locked is still the one at the path (a release may have deleted it meanwhile), else retries.
"""

from __future__ import annotations

import json
import os
import socket
import time
from pathlib import Path

from dlsik.reach.errors import MapAccessError, MapBusyError

__all__ = ["WriterLock", "lock_path"]


def lock_path(path: str | Path) -> Path:
    """The lock file of the map at ``path``: ``<path>.lock`` in the same folder."""
    p = Path(path)
    return p.with_name(p.name + ".lock")


def _holder(fd: int) -> str:
    try:
        info = json.loads(os.pread(fd, 4096, 0).decode("utf-8"))
        return f"pid {int(info['pid'])} on host {info['host']!r}, since {info['started']}"
    except (OSError, ValueError, KeyError, TypeError):
        return "a process that has not yet written its name"


class WriterLock:
    """The exclusive right to write the map at ``path`` (see the module docstring)."""

    def __init__(self, path: str | Path) -> None:
        import fcntl

        self.file = lock_path(path)
        self._fd = -1
        for _ in range(20):  # a release between our open and our lock deletes the file: retry
            try:
                fd = os.open(self.file, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise MapAccessError(f"out: cannot create the lock file {str(self.file)!r}: "
                                     f"{exc.strerror or exc}") from exc
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _holder(fd)
                os.close(fd)
                raise MapBusyError(f"out: the map at {str(path)!r} is being written by another live process "
                                   f"({holder}; lock {str(self.file)!r}); wait for it to finish or stop it") from None
            except OSError as exc:
                os.close(fd)
                raise MapAccessError(f"out: cannot lock {str(self.file)!r} (the file system refused a lock: "
                                     f"{exc.strerror or exc})") from exc
            if self._same_file(fd):
                self._fd = fd
                self._sign()
                return
            os.close(fd)
        raise MapBusyError(f"out: could not take the lock {str(self.file)!r}: other processes keep replacing it")

    def _same_file(self, fd: int) -> bool:
        try:
            return os.stat(self.file).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            return False

    def _sign(self) -> None:
        me = {"pid": os.getpid(), "host": socket.gethostname(),
              "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        data = json.dumps(me).encode("utf-8")
        os.ftruncate(self._fd, 0)
        os.pwrite(self._fd, data, 0)

    def release(self) -> None:
        """Delete the lock file and let go of the lock (idempotent)."""
        if self._fd < 0:
            return
        try:
            os.unlink(self.file)
        except OSError:
            pass  # already gone, or a read-only folder: the lock itself still ends below
        os.close(self._fd)
        self._fd = -1
