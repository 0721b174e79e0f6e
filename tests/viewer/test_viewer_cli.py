"""``dlsik view``: the export writes a page and exits; bad input exits with one clear line."""

from __future__ import annotations

import socket
import subprocess
import sys
import threading
import urllib.request
from pathlib import Path

from _process import default_sigint, interrupt  # tests/viewer/_process.py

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
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=default_sigint)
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


def _crafted(tmp_path: Path, wrist_run: dlsik.Recording) -> dict[str, Path]:
    """Files that are not recordings, or recordings that do not add up."""
    good = wrist_run.save(tmp_path / "good.npz")
    np.save(tmp_path / "array.npy", np.zeros(3))
    (tmp_path / "empty.npz").write_bytes(b"")
    (tmp_path / "text.npz").write_text("t q1 q2\n0 0.1 0.2\n", encoding="utf-8")
    with np.load(good) as z:
        arrays = {k: z[k] for k in z.files}
    np.savez(tmp_path / "short_t.npz", **{**arrays, "t": arrays["t"][:-1]})
    np.savez(tmp_path / "complex_q.npz", **{**arrays, "q": arrays["q"].astype(complex)})
    meta = str(arrays["__meta__"])
    np.savez(tmp_path / "text_gain.npz", **{**arrays, "__meta__": np.array(meta.replace('"gain": [100.0, 100.0]',
                                                                                          '"gain": ["fast", 1]'))})
    return {"array.npy": tmp_path / "array.npy", "empty": tmp_path / "empty.npz", "text": tmp_path / "text.npz",
            "short t": tmp_path / "short_t.npz", "complex q": tmp_path / "complex_q.npz",
            "text gain": tmp_path / "text_gain.npz"}


EXPECTED = {"array.npy": "is a single .npy array", "empty": "is empty, not a .npz archive",
            "text": "is not a .npz archive (a zip of .npy arrays)", "short t": "q: expected shape (N, n) with N = 300",
            "complex q": "member 'q.npy': expected an array of real numbers, booleans or text, got dtype complex128",
            "text gain": "gain: expected two finite numbers >= 0 (k_p, k_o) [1/s], got ['fast', 1]"}


@pytest.mark.parametrize("robot", [[], ["irb2000"]], ids=["named-by-the-file", "given"])
def test_a_crafted_recording_exits_2_with_one_line(wrist_run: dlsik.Recording, tmp_path: Path, robot: list) -> None:
    for what, path in _crafted(tmp_path, wrist_run).items():
        code, out = _run(*robot, "--recording", str(path), "--export", str(tmp_path / "x.html"))
        assert code == 2, (what, out)
        assert EXPECTED[what] in out, (what, out)
        assert "pickle" not in out and "Traceback" not in out and out.count("\n") == 1, (what, out)
    assert not (tmp_path / "x.html").exists()


def test_targets_that_are_text_exit_2_without_numpy_s_pickle_message(tmp_path: Path) -> None:
    (tmp_path / "targets.npy").write_text("1 0 0 0\n", encoding="utf-8")
    code, out = _run("irb2000", "--targets", str(tmp_path / "targets.npy"), "--export", str(tmp_path / "ik.html"))
    assert code == 2
    assert "targets: " in out and "not a .npy array" in out and "pickle" not in out


def test_a_bad_eps_band_exits_2() -> None:
    code, out = _run("irb2000", "--eps-band", "nan", "--export", "unused.html")
    assert code == 2
    assert "--eps-band: expected a positive finite number, got nan" in out
