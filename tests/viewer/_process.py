"""Stopping a server process that a test started: Ctrl-C, then a bounded wait, then kill."""

from __future__ import annotations

import signal
import subprocess


def interrupt(proc: subprocess.Popen, timeout: float = 30.0) -> None:
    """Send SIGINT and wait up to ``timeout`` s; kill the process if it has not ended by then."""
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)
