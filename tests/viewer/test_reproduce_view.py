"""``dlsik reproduce --view``: the run's recordings served in the viewer, stopped by Ctrl-C."""

from __future__ import annotations

import socket
import subprocess
import sys
import threading
import urllib.request
from pathlib import Path

from _process import default_sigint, interrupt  # tests/viewer/_process.py

from click.testing import CliRunner

from dlsik.cli import main



def test_view_needs_the_recordings(tmp_path: Path) -> None:
    result = CliRunner().invoke(main, ["reproduce", "--out", str(tmp_path / "r"), "--view", "--no-recordings"])
    assert result.exit_code == 2
    assert "--view shows DIR/recordings: it cannot go with --no-recordings" in result.output


def test_reproduce_view_serves_the_runs_and_stops_on_interrupt(tmp_path: Path) -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    out = tmp_path / "r"
    proc = subprocess.Popen(
        [sys.executable, "-m", "dlsik.cli", "reproduce", "--quick", "--scenario", "wrist", "--no-figures",
         "--no-progress", "--out", str(out), "--view", "--port", str(port)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=default_sigint)
    watchdog = threading.Timer(600.0, proc.kill)  # bounds the blocking reads below (the quick run keeps full-length paths)
    watchdog.start()
    try:
        lines = []
        while True:
            line = proc.stdout.readline()  # type: ignore[union-attr]
            assert line, "the command ended before serving: " + "".join(lines)
            lines.append(line)
            if line.startswith("dlsik viewer of"):
                break
        assert line.strip() == f"dlsik viewer of the runs in {out / 'recordings'}: http://127.0.0.1:{port}/"
        assert any(p.name.startswith("wrist__") for p in (out / "recordings").iterdir())
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=30) as response:
            page = response.read()
        assert b"window.DLSIK" in page and b"wrist__" in page
    finally:
        watchdog.cancel()
        interrupt(proc)
    assert proc.returncode == 0
