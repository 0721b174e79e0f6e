"""The viewer's server: a status line for every request, one-line bodies, no traceback, ever.

Servers run in this process on 127.0.0.1 (port 0) and are closed by each test; the CLI test
runs ``dlsik view --verbose`` in a subprocess, stopped with Ctrl-C within a bounded time.
"""

from __future__ import annotations

import socket
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
from _process import default_sigint, interrupt  # tests/viewer/_process.py
from server_client import exchange, hang_up, status, wait_handlers_done

import dlsik
from dlsik.view import _content, _server, view, view_folder


@pytest.fixture(scope="module")
def big_arm(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A one-joint URDF arm with a 10 MB STL mesh: its page (14 MB) outgrows the socket buffers."""
    folder = tmp_path_factory.mktemp("big_arm")
    triangles = 200_000
    (folder / "big.stl").write_bytes(b"big".ljust(80) + np.uint32(triangles).tobytes() + bytes(50 * triangles))
    (folder / "arm.urdf").write_text(
        '<robot name="big"><link name="base"><visual><geometry><mesh filename="big.stl"/></geometry></visual></link>'
        '<link name="l1"/><joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>', encoding="utf-8")
    return folder / "arm.urdf"


@pytest.fixture()
def server(irb2000: dlsik.Robot):
    with view(irb2000, port=0) as handle:
        yield handle
    assert handle.closed


def _quiet(capfd: pytest.CaptureFixture[str]) -> str:
    wait_handlers_done()
    err = capfd.readouterr().err
    assert "Traceback" not in err
    return err


@pytest.mark.parametrize("path", ["/run/\u00b2.json", "/run/" + "9" * 5000 + ".json", "/run/0.json", "/run/-1.json",
                                  "/run/1e3.json", "/nothing", "/run/", "/%2e%2e/etc/passwd"])
def test_a_path_that_is_no_page_is_404_with_one_line(server, capfd: pytest.CaptureFixture[str], path: str) -> None:
    code, body = status(exchange(server.port, f"GET {path} HTTP/1.1\r\nHost: x\r\n\r\n".encode()))
    assert code == 404
    assert body.startswith(b"404 ") and body.count(b"\n") == 1
    assert _quiet(capfd) == ""


@pytest.mark.parametrize("request_bytes", [b"GARBAGE\r\n\r\n", b"\r\n", b" \t\r\n", b"GET /\r\n\r\n", b"GET / HTTP/0.9\r\n\r\n",
                                           b"GET http://elsewhere/ HTTP/1.1\r\n\r\n", b"GET / HTTP/x.y\r\n\r\n",
                                           b"GET / HTTP/1.1 extra\r\n\r\n", b"\xff\xfe / HTTP/1.1\r\n\r\n"])
def test_a_request_that_cannot_be_read_is_400(server, capfd: pytest.CaptureFixture[str], request_bytes: bytes) -> None:
    code, body = status(exchange(server.port, request_bytes))
    assert code == 400
    assert body.startswith(b"400 ") and body.count(b"\n") == 1
    assert _quiet(capfd) == ""


def test_other_methods_are_501_and_head_has_no_body(server) -> None:
    code, _ = status(exchange(server.port, b"POST / HTTP/1.1\r\nContent-Length: 0\r\n\r\n"))
    assert code == 501
    code, body = status(exchange(server.port, b"HEAD / HTTP/1.1\r\n\r\n"))
    assert (code, body) == (200, b"")
    code, body = status(exchange(server.port, b"GET /?x=1 HTTP/1.0\r\n\r\n"))
    assert code == 200 and b"window.DLSIK" in body


def test_a_client_that_hangs_up_mid_page_leaves_no_traceback(big_arm: Path, capfd: pytest.CaptureFixture[str]) -> None:
    with view(dlsik.Robot.from_urdf(big_arm, tip="l1"), port=0) as handle:
        for _ in range(2):
            hang_up(handle.port, b"GET / HTTP/1.1\r\n\r\n")
        assert _quiet(capfd) == ""
        code, _ = status(exchange(handle.port, b"HEAD / HTTP/1.1\r\n\r\n"))
        assert code == 200  # still serving


def test_a_silent_connection_is_dropped(irb2000: dlsik.Robot, monkeypatch: pytest.MonkeyPatch) -> None:
    assert _server._Handler.timeout == _server.REQUEST_TIMEOUT <= 60.0  # by default: after 20 s
    monkeypatch.setattr(_server._Handler, "timeout", 0.5)
    with view(irb2000, port=0) as handle, socket.create_connection(("127.0.0.1", handle.port), timeout=10) as sock:
        sock.sendall(b"GET / HT")  # and then nothing
        assert sock.recv(100) == b""  # the server gave up on it, well before the client's 10 s


@pytest.fixture()
def two_runs(wrist_run: dlsik.Recording, tmp_path: Path) -> Path:
    wrist_run.save(tmp_path / "a.npz")
    wrist_run.save(tmp_path / "b.npz")
    return tmp_path


@pytest.mark.parametrize("error", [IndexError("list index out of range"), RuntimeError("no memory\nat all")])
def test_a_run_that_cannot_be_built_is_500_not_404(irb2000: dlsik.Robot, two_runs: Path, error: Exception,
                                                   monkeypatch: pytest.MonkeyPatch,
                                                   capfd: pytest.CaptureFixture[str]) -> None:
    with view_folder(irb2000, two_runs, port=0) as handle:
        assert status(exchange(handle.port, b"GET /run/0.json HTTP/1.1\r\n\r\n"))[0] == 200  # built and kept

        def broken(*args: object, **kwargs: object) -> dict:
            raise error

        monkeypatch.setattr(_content, "recording_scene", broken)
        code, body = status(exchange(handle.port, b"GET /run/1.json HTTP/1.1\r\n\r\n"))
        assert code == 500
        assert body.count(b"\n") == 1
        assert body.startswith(f"500 internal error: run 1 cannot be shown: {type(error).__name__}: ".encode())
        code, _ = status(exchange(handle.port, b"GET /run/2.json HTTP/1.1\r\n\r\n"))
        assert code == 404
        assert status(exchange(handle.port, b"GET /run/0.json HTTP/1.1\r\n\r\n"))[0] == 200
    assert _quiet(capfd) == ""


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.mark.parametrize("verbose", [False, True])
def test_the_cli_logs_one_line_per_refused_request_only_when_verbose(big_arm: Path, verbose: bool) -> None:
    port = _free_port()
    args = [sys.executable, "-m", "dlsik.cli", "view", "--urdf", str(big_arm), "--tip", "l1", "--port", str(port)]
    args += ["--verbose"] if verbose else []
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, encoding="utf-8",
                            preexec_fn=default_sigint)
    watchdog = threading.Timer(180.0, proc.kill)  # bounds the blocking reads below
    watchdog.start()
    try:
        assert proc.stdout.readline().strip() == f"dlsik viewer of big: http://127.0.0.1:{port}/"  # type: ignore[union-attr]
        assert status(exchange(port, "GET /run/\u00b2.json HTTP/1.1\r\n\r\n".encode()))[0] == 404
        assert status(exchange(port, b"BREW / HTTP/1.1\r\n\r\n"))[0] == 501
        hang_up(port, b"GET / HTTP/1.1\r\n\r\n")
        assert status(exchange(port, b"HEAD / HTTP/1.1\r\n\r\n"))[0] == 200
    finally:
        watchdog.cancel()
        interrupt(proc)
    err = proc.stderr.read()  # type: ignore[union-attr]
    assert proc.returncode == 0
    assert "Traceback" not in err
    logged = [line for line in err.splitlines() if line.startswith("dlsik viewer:")]
    if not verbose:
        assert logged == []
        return
    assert len(logged) == 3, err
    assert logged[0].endswith('"GET /run/\u00c2\u00b2.json HTTP/1.1": 404 not found')
    assert logged[1].endswith('"BREW / HTTP/1.1": 501 Unsupported method (\'BREW\')')
    assert logged[2].startswith("dlsik viewer: 127.0.0.1: connection ended: ")
