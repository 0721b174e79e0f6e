"""Fuzz the viewer's server: any request bytes get a reply that starts with a status line and a
known status, nothing is printed to stderr (no traceback), and the server stops when closed.

One server of a folder of two recordings runs on 127.0.0.1 (port 0) for the module; each
example is one raw request on a fresh connection, the client's side shut after sending so that
no case waits for a timeout. Deterministic in CI (``derandomize=True``, a fixed number of
examples); ``DLSIK_FUZZ=long`` (``make fuzz``) runs many more with fresh random seeds.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dlsik.view import ViewerHandle, view_folder

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "viewer"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
from recording_files import small_recording  # noqa: E402
from server_client import exchange, status, wait_handlers_done  # noqa: E402

import dlsik  # noqa: E402

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(
    max_examples=3000 if LONG else 120,
    derandomize=not LONG,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
)
STATUSES = {200, 400, 404, 414, 431, 501, 505}
CLOSE_WITHIN = 10.0  # seconds


def _arm() -> dlsik.Robot:
    """A 3-joint arm whose names match small_recording()'s."""
    rows = [(0.0, 1.5707963, 0.3, 0.0), (0.4, 0.0, 0.0, 0.0), (0.3, 0.0, 0.0, 0.0)]  # (a, alpha, d, offset)
    return dlsik.Robot.from_dh(rows, name="arm", joint_names=("j0", "j1", "j2"))


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ViewerHandle]:
    folder = tmp_path_factory.mktemp("runs")
    small_recording().save(folder / "a.npz")
    small_recording().save(folder / "b.npz")
    handle = view_folder(_arm(), folder, port=0)
    assert handle.host == "127.0.0.1"
    try:
        yield handle
    finally:
        start = time.monotonic()
        handle.close()
        assert time.monotonic() - start < CLOSE_WITHIN
        assert handle.closed


METHODS = st.one_of(st.sampled_from(["GET", "HEAD", "POST", "PUT", "DELETE", "OPTIONS", "get", "CONNECT", ""]),
                    st.text(st.characters(min_codepoint=33, max_codepoint=126), min_size=1, max_size=12),
                    st.binary(min_size=1, max_size=8).map(lambda b: b.decode("latin-1")))
PATHS = st.one_of(
    st.sampled_from(["/", "/index.html", "/run/0.json", "/run/1.json", "/run/2.json", "/run/\u00b2.json",
                     "/run/" + "9" * 5000 + ".json", "/run/-0.json", "/run/0.json?x", "//run/0.json", "*",
                     "http://127.0.0.1/", "/../../etc/passwd", "/%00", "/run/\uff10.json"]),
    st.builds(lambda d: f"/run/{d}.json", st.text("0123456789\u00b2\u0663", max_size=12)),
    st.text(max_size=200).map(lambda s: "/" + s),
    st.text(max_size=40),
)
VERSIONS = st.one_of(st.sampled_from(["HTTP/1.1", "HTTP/1.0", "HTTP/0.9", "HTTP/2.0", "HTTP/1.1.1", "HTTP/x", "",
                                      "HTTP/01.1", "HTTP/" + "1" * 20 + ".1"]), st.text(max_size=12))
HEADER = st.tuples(st.text(max_size=30), st.text(max_size=80)).map(lambda kv: f"{kv[0]}: {kv[1]}")


@st.composite
def requests(draw: st.DrawFn) -> bytes:
    """A request: mostly well formed with odd parts, sometimes raw bytes."""
    if draw(st.integers(0, 9)) == 0:
        return draw(st.binary(min_size=1, max_size=512))
    line = " ".join(p for p in (draw(METHODS), draw(PATHS), draw(VERSIONS)) if p or draw(st.booleans()))
    headers = draw(st.lists(HEADER, max_size=6))
    if draw(st.integers(0, 19)) == 0:
        headers += ["X: y"] * draw(st.integers(100, 150))  # too many headers
    if draw(st.integers(0, 19)) == 0:
        headers.append("X-Long: " + "a" * 70_000)  # a header line over the limit
    end = draw(st.sampled_from(["\r\n", "\n", "\r"]))
    text = end.join([line, *headers]) + end + end
    return text.encode(draw(st.sampled_from(["utf-8", "latin-1"])), "replace") + draw(st.binary(max_size=64))


def _has_status_line(reply: bytes) -> int:
    return status(reply)[0]


@FUZZ
@given(request=requests())
def test_every_request_gets_a_status_line(server: ViewerHandle, capfd: pytest.CaptureFixture[str],
                                          request: bytes) -> None:
    reply = exchange(server.port, request)
    code = _has_status_line(reply)
    assert code in STATUSES, reply[:200]
    if code != 200:
        head, _, body = reply.partition(b"\r\n\r\n")
        assert body == b"" or body.count(b"\n") == 1, body[:200]
    wait_handlers_done()
    assert capfd.readouterr().err == ""


def test_a_long_request_line_is_414(server: ViewerHandle) -> None:
    assert _has_status_line(exchange(server.port, b"GET /" + b"a" * 70_000 + b" HTTP/1.1\r\n\r\n")) == 414
