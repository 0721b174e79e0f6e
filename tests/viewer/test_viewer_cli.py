"""``dlsik view``: the export writes a page and exits; bad input exits with one clear line."""

from __future__ import annotations

import socket
import subprocess
import sys
import threading
import urllib.request
from pathlib import Path

from _process import interrupt  # tests/viewer/_process.py

import numpy as np
import pytest
from click.testing import CliRunner

import dlsik
from dlsik.cli import main

from dlsik.cli.view import serve_runs


def _run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(main, ["view", *args])
    return result.exit_code, result.output


def test_export_writes_the_page_and_exits(wrist_run: dlsik.Recording, tmp_path: Path) -> None:
    wrist_run.save(tmp_path / "run.npz")
    code, out = _run("--recording", str(tmp_path / "run.npz"), "--export", str(tmp_path / "run.html"))
    assert code == 0, out
    assert f"wrote {tmp_path / 'run.html'}" in out
    assert "window.DLSIK" in (tmp_path / "run.html").read_text(encoding="utf-8")


def test_a_recording_of_another_robot_exits_2(wrist_run: dlsik.Recording, tmp_path: Path) -> None:
    wrist_run.save(tmp_path / "run.npz")
    code, out = _run("ur5", "--recording", str(tmp_path / "run.npz"), "--export", str(tmp_path / "x.html"))
    assert code == 2  # bad input
    assert "Error: --recording: the recording was made on robot 'irb2000', not on 'ur5'" in out
    assert not (tmp_path / "x.html").exists()


def test_a_port_in_use_exits_2() -> None:
    busy = socket.socket()
    try:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        code, out = _run("irb2000", "--port", str(port))
    finally:
        busy.close()
    assert code == 2
    assert f"Error: --port: {port} on 127.0.0.1 is in use" in out


def test_no_robot_is_a_usage_error() -> None:
    code, out = _run()
    assert code == 2
    assert "expected a ROBOT or --urdf PATH --tip LINK" in out


def test_the_server_prints_its_url_and_stops_on_interrupt(tmp_path: Path) -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-m", "dlsik.cli", "view", "puma560", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    watchdog = threading.Timer(120.0, proc.kill)  # bounds the blocking read below
    watchdog.start()
    try:
        line = proc.stdout.readline()  # type: ignore[union-attr]
        assert line.strip() == f"dlsik viewer of puma560: http://127.0.0.1:{port}/"
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=30) as response:
            assert b"window.DLSIK" in response.read()
    finally:
        watchdog.cancel()
        interrupt(proc)
    assert proc.returncode == 0


def test_serve_runs_of_an_empty_folder_is_a_dlsik_error(tmp_path: Path) -> None:
    """A DlsikError, which the CLI shows in one line with exit status 2 (bad input)."""
    with pytest.raises(dlsik.DlsikError, match=r"robot: the recordings in .* do not name a built-in robot"):
        serve_runs(None, tmp_path, port=0)
    with pytest.raises(dlsik.DlsikError, match=r"folder: no recordings \(\*\.npz\) in"):
        serve_runs(dlsik.load_robot("irb2000"), tmp_path, port=0)


def test_targets_are_solved_and_shown_by_success(irb2000: dlsik.Robot, tmp_path: Path) -> None:
    poses = irb2000.fk(irb2000.random_configurations(2, seed=5))
    poses[1, :3, 3] = (0.0, 0.0, 8.0)  # beyond the arm's reach
    np.save(tmp_path / "targets.npy", poses)
    code, out = _run("irb2000", "--targets", str(tmp_path / "targets.npy"), "--export", str(tmp_path / "ik.html"))
    assert code == 0, out
    page = (tmp_path / "ik.html").read_text(encoding="utf-8")
    assert '"success":true' in page and '"success":false' in page


def test_targets_of_a_bad_shape_are_refused(tmp_path: Path) -> None:
    np.save(tmp_path / "targets.npy", np.zeros((2, 3, 3)))
    code, out = _run("irb2000", "--targets", str(tmp_path / "targets.npy"), "--export", str(tmp_path / "ik.html"))
    assert code == 2
    assert "targets: expected shape" in out
