"""Stopping a server process that a test started: Ctrl-C, then a bounded wait, then kill."""

from __future__ import annotations

import signal
import subprocess


def default_sigint() -> None:
    """``preexec_fn`` of a server a test interrupts: SIGINT at its default in the child, so that
    Python installs its KeyboardInterrupt handler even where the test runs with SIGINT ignored
    (a job started with ``&`` by a shell without job control inherits that, and a server started
    from it would never see the test's Ctrl-C)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def interrupt(proc: subprocess.Popen, timeout: float = 30.0) -> None:
    """Send SIGINT and wait up to ``timeout`` s; kill the process if it has not ended by then."""
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)
