"""A small local HTTP server for the viewer page, on loopback by default, that can be closed.

Routes: ``/`` the page; ``/run/<i>.json`` the scene of run i when the page left it out (a
folder of recordings: each is computed when first asked for). Everything else is 404. The
server runs in a daemon thread; :meth:`ViewerHandle.close` stops it and frees the port.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, Self

from dlsik.view._check import check_port
from dlsik.view._page import to_json

__all__ = ["ViewerHandle", "serve"]


class _Server(ThreadingHTTPServer):
    daemon_threads = True

    def __init__(self, page: bytes, run: Callable[[int], dict[str, Any]], host: str, port: int) -> None:
        sock = check_port(host, port)  # raises before anything else is set up
        super().__init__(sock.getsockname()[:2], _Handler, bind_and_activate=False)
        self.socket.close()
        self.socket = sock
        self.server_address = sock.getsockname()[:2]
        self.page = page
        self.run = run
        self._runs: dict[int, bytes] = {}
        self._lock = threading.Lock()
        self.server_activate()

    def run_json(self, index: int) -> bytes:
        with self._lock:
            if index not in self._runs:
                self._runs[index] = to_json(self.run(index)).encode()
            return self._runs[index]


class _Handler(BaseHTTPRequestHandler):
    server: _Server

    def do_GET(self) -> None:
        path = self.path.split("?", 1)[0]
        if path in ("/", "/index.html"):
            self._send(200, "text/html; charset=utf-8", self.server.page)
            return
        if path.startswith("/run/") and path.endswith(".json") and path[5:-5].isdigit():
            try:
                body = self.server.run_json(int(path[5:-5]))
            except IndexError:
                self._send(404, "text/plain", b"no such run")
                return
            self._send(200, "application/json", body)
            return
        self._send(404, "text/plain", b"not found")

    def _send(self, status: int, kind: str, body: bytes) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, format: str, *args: Any) -> None:
        pass  # a viewer is not a web server's access log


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


def serve(page: str, run: Callable[[int], dict[str, Any]], host: str, port: int) -> ViewerHandle:
    """Serve ``page`` (and ``run(i)`` at ``/run/<i>.json``) on ``host:port``; the handle of the server."""
    return ViewerHandle(_Server(page.encode("utf-8"), run, host, port))
