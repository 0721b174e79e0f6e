"""Talking to a viewer server the way a careless or hostile client would: raw bytes on a socket."""

from __future__ import annotations

import socket
import struct
import threading
import time

TIMEOUT = 15.0  # seconds any one exchange may take


def exchange(port: int, request: bytes, timeout: float = TIMEOUT) -> bytes:
    """Send ``request`` to 127.0.0.1:``port`` and return everything the server sends until it closes."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as sock:
        try:
            sock.sendall(request)
            sock.shutdown(socket.SHUT_WR)
        except OSError:
            pass  # the server may answer and close before reading everything
        chunks = []
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                chunk = sock.recv(65536)
            except ConnectionResetError:
                break
            if not chunk:
                break
            chunks.append(chunk)
        return b"".join(chunks)


def status(reply: bytes) -> tuple[int, bytes]:
    """The status code and the body of a raw HTTP reply (asserting it has a status line)."""
    head, _, body = reply.partition(b"\r\n\r\n")
    line = head.split(b"\r\n", 1)[0]
    assert line.startswith(b"HTTP/1.") and len(line.split()) >= 2, f"no status line: {reply[:120]!r}"
    return int(line.split()[1]), body


def hang_up(port: int, request: bytes, keep: int = 1000) -> None:
    """Send ``request``, read ``keep`` bytes of the answer and drop the connection with a reset."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # before connecting: a small window
    sock.settimeout(TIMEOUT)
    sock.connect(("127.0.0.1", port))
    sock.sendall(request)
    got = 0
    while got < keep:
        chunk = sock.recv(keep - got)
        if not chunk:
            break
        got += len(chunk)
    time.sleep(0.2)  # the server is now blocked writing the rest
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))  # close = RST
    sock.close()


def wait_handlers_done(timeout: float = TIMEOUT) -> None:
    """Wait until no request-handling thread of any server in this process is running."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not any("process_request_thread" in t.name for t in threading.enumerate()):
            return
        time.sleep(0.05)
    raise AssertionError("a request handler is still running")
