"""A small local HTTP server for the viewer page, on loopback by default, that can be closed.

Routes (GET and HEAD): ``/`` (or ``/index.html``) the page; ``/run/<i>.json`` the scene of
run i when the page left it out (a folder of recordings: each is computed when first asked
for). Every request gets a status line and a one-line text body when it is not a success:

- 400: a request the server cannot read (a blank or malformed request line, method or
  version, an HTTP/0.9 request, a target that is not a path);
- 404: no such page, or no such run (``i`` outside ``0 .. count - 1``);
- 500: the scene of a run could not be built (the body names the error in one line);
- 501 for methods other than GET and HEAD, 414 and 431 for an over-long line or headers.

Nothing the server does prints a traceback: errors (including a client that goes away in the
middle of a reply) are logged as one line on stderr when ``verbose`` is set, and not at all
otherwise. An idle connection is dropped after ``REQUEST_TIMEOUT`` seconds. The server runs in
a daemon thread; :meth:`ViewerHandle.close` stops it and frees the port.
"""

from __future__ import annotations

import re
import socket
import sys
import threading
import time
from collections.abc import Callable
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, Self

from dlsik.view._check import check_port
from dlsik.view._page import to_json

__all__ = ["REQUEST_TIMEOUT", "ViewerHandle", "serve"]

REQUEST_TIMEOUT = 20.0
"""Seconds a connection may stay silent (or a reply unread) before the server drops it."""

_RUN = re.compile(r"/run/([0-9]{1,9})\.json")
"""A run's address: ASCII digits only (``str.isdigit`` also takes "²"), at most nine of them."""

_DRAIN_BYTES = 2**20
_DRAIN_SECONDS = 1.0

_TOKEN = re.compile(r"[!#$%&'*+.^_`|~0-9A-Za-z-]+")
"""A request method: an HTTP token."""

_CONTROL = {c: f"\\x{c:02x}" for c in (*range(0x20), *range(0x7F, 0xA0))}


def one_line(text: str, limit: int = 300) -> str:
    """``text`` on one line: control characters escaped, runs of spaces joined, at most ``limit`` long."""
    line = " ".join(str(text).translate(_CONTROL).split())
    return line if len(line) <= limit else line[: limit - 3] + "..."


class _Server(ThreadingHTTPServer):
    daemon_threads = True

    def __init__(self, page: bytes, run: Callable[[int], dict[str, Any]], count: int, host: str, port: int,
                 verbose: bool) -> None:
        sock = check_port(host, port)  # raises before anything else is set up
        super().__init__(sock.getsockname()[:2], _Handler, bind_and_activate=False)
        self.socket.close()
        self.socket = sock
        self.server_address = sock.getsockname()[:2]
        self.page = page
        self.run = run
        self.count = count
        self.verbose = verbose
        self._runs: dict[int, bytes] = {}
        self._lock = threading.Lock()
        self.server_activate()

    def run_json(self, index: int) -> bytes:
        """The JSON of run ``index`` (0 <= index < count), built on first use; raises what building raises."""
        with self._lock:
            if index not in self._runs:
                self._runs[index] = to_json(self.run(index)).encode()
            return self._runs[index]

    def log(self, text: str) -> None:
        """One line on stderr, when verbose."""
        if self.verbose:
            try:
                sys.stderr.write(f"dlsik viewer: {one_line(text)}\n")
                sys.stderr.flush()
            except (OSError, ValueError):
                pass  # stderr closed: nothing to tell it

    def handle_error(self, request: Any, client_address: Any) -> None:
        """A failure outside a reply (a client gone mid-reply, a socket error): one line, no traceback."""
        exc = sys.exc_info()[1]
        self.log(f"{client_address[0]}: connection ended: {type(exc).__name__}: {exc}")


class _Handler(BaseHTTPRequestHandler):
    server: _Server
    timeout = REQUEST_TIMEOUT
    default_request_version = "HTTP/1.0"  # so that even an unreadable request line gets a status line

    def parse_request(self) -> bool:
        if not super().parse_request():
            if not self.requestline.split():  # a blank request line: the base class closes without a word
                self.send_error(HTTPStatus.BAD_REQUEST, "empty request line")
            return False
        words = self.requestline.split()
        if len(words) == 2 or not words[2].startswith("HTTP/1."):  # HTTP/0.9 has no status line: refused
            self.send_error(HTTPStatus.BAD_REQUEST, "only HTTP/1.0 and 1.1 requests are served")
            return False
        if not _TOKEN.fullmatch(self.command or ""):
            self.send_error(HTTPStatus.BAD_REQUEST, "the method is not a token")
            return False
        if not self.path.startswith("/"):
            self.send_error(HTTPStatus.BAD_REQUEST, "the request target must be a path starting with '/'")
            return False
        return True

    def do_GET(self) -> None:
        self._answer(body=True)

    def do_HEAD(self) -> None:
        self._answer(body=False)

    def _answer(self, body: bool) -> None:
        path = self.path.split("?", 1)[0].split("#", 1)[0]
        if path in ("/", "/index.html"):
            self._send(HTTPStatus.OK, "text/html; charset=utf-8", self.server.page, body)
            return
        match = _RUN.fullmatch(path)
        if match is None:
            self.send_error(HTTPStatus.NOT_FOUND, "not found")
            return
        index = int(match.group(1))
        if not 0 <= index < self.server.count:
            self.send_error(HTTPStatus.NOT_FOUND, f"no such run: {index} (runs 0 to {self.server.count - 1})"
                            if self.server.count else "no such run: this page has all its runs")
            return
        try:
            data = self.server.run_json(index)
        except Exception as exc:  # noqa: BLE001 - any failure to build a scene is this request's 500
            self.send_error(HTTPStatus.INTERNAL_SERVER_ERROR,
                            f"internal error: run {index} cannot be shown: {type(exc).__name__}: {exc}")
            return
        self._send(HTTPStatus.OK, "application/json", data, body)

    def _status_line(self) -> None:
        """Every reply starts with a status line (the base class leaves it out for HTTP/0.9)."""
        if self.request_version == "HTTP/0.9":
            self.request_version = "HTTP/1.0"

    def _send(self, status: int, kind: str, data: bytes, body: bool = True) -> None:
        self._status_line()
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(data)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        if body:
            self.wfile.write(data)

    def send_error(self, code: int, message: str | None = None, explain: str | None = None) -> None:
        """A reply with status ``code`` (its standard reason phrase) and ``message`` as a one-line text body."""
        try:
            reason = self.responses[code][0]
        except KeyError:
            reason = "Error"
        text = one_line(message or reason)
        self.log_error("%d %s", int(code), text)
        data = f"{int(code)} {text}\n".encode("utf-8", "replace")
        self._status_line()
        self.send_response_only(code, reason)
        self.send_header("Server", self.version_string())
        self.send_header("Date", self.date_time_string())
        self.send_header("Connection", "close")
        if code >= 200 and code not in (HTTPStatus.NO_CONTENT, HTTPStatus.RESET_CONTENT, HTTPStatus.NOT_MODIFIED):
            self.send_header("Content-Type", "text/plain; charset=utf-8")
            self.send_header("Content-Length", str(len(data)))
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            if self.command != "HEAD":
                self.wfile.write(data)
        else:
            self.end_headers()

    def finish(self) -> None:
        """After the reply: read (and drop) what the client still sends, briefly, before closing.

        Closing a socket with unread input makes the system reset the connection, and a reset
        can destroy a reply the client has not read yet (an error answered before the whole
        request arrived). At most ``_DRAIN_BYTES`` are read, for at most ``_DRAIN_SECONDS``.
        """
        super().finish()
        try:
            self.connection.shutdown(socket.SHUT_WR)
            deadline = time.monotonic() + _DRAIN_SECONDS
            drained = 0
            while drained < _DRAIN_BYTES and (left := deadline - time.monotonic()) > 0:
                self.connection.settimeout(left)
                chunk = self.connection.recv(65536)
                if not chunk:
                    break
                drained += len(chunk)
        except OSError:
            pass  # the client is gone or silent: nothing more to protect

    def log_request(self, code: int | str = "-", size: int | str = "-") -> None:
        pass  # a viewer is not a web server's access log; errors go through log_error

    def log_error(self, format: str, *args: Any) -> None:
        self.server.log(f'{self.client_address[0]} "{getattr(self, "requestline", "")}": {format % args}')

    def log_message(self, format: str, *args: Any) -> None:
        self.server.log(format % args)


class ViewerHandle:
    """A running viewer: its ``url``; ``close()`` (or leaving a ``with`` block) stops it.

    Attributes:
        url: ``http://HOST:PORT/``, the page to open in a browser.
        host, port: where the server listens (``port`` is the chosen one when 0 was asked).
    """

    def __init__(self, server: _Server) -> None:
        self._server = server
        self.host, self.port = str(server.server_address[0]), int(server.server_address[1])
        shown = f"[{self.host}]" if ":" in self.host else self.host
        self.url = f"http://{shown}:{self.port}/"
        self._thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.1},
                                        name=f"dlsik-viewer-{self.port}", daemon=True)
        self._thread.start()
        self._closed = False

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Stop the server and free its port (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self._server.shutdown()
        self._server.server_close()
        self._thread.join(timeout=5.0)

    def wait(self) -> None:
        """Block until the server is closed (from another thread) or the user presses Ctrl-C."""
        try:
            while self._thread.is_alive():
                self._thread.join(timeout=0.5)
        except KeyboardInterrupt:
            pass
        finally:
            self.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"ViewerHandle(url={self.url!r}, closed={self._closed})"


def serve(page: str, run: Callable[[int], dict[str, Any]], host: str, port: int, *, count: int = 0,
          verbose: bool = False) -> ViewerHandle:
    """Serve ``page`` (and ``run(i)`` at ``/run/<i>.json`` for 0 <= i < ``count``) on ``host:port``.

    ``verbose``: log each failed request and each connection error as one line on stderr.
    Returns the handle of the running server.
    """
    return ViewerHandle(_Server(page.encode("utf-8"), run, int(count), host, port, bool(verbose)))
