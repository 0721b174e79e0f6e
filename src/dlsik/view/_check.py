"""Checks at the viewer's boundary: the recording belongs to the robot, the port is free."""

from __future__ import annotations

import errno
import socket
from pathlib import Path
from typing import Any

import numpy as np

from dlsik.clik import Recording
from dlsik.errors import InputError
from dlsik.model import Robot

__all__ = ["PortError", "check_eps_band", "check_port", "check_recording", "load_recording"]


class PortError(InputError):
    """The viewer cannot listen on the port asked for (in use, or refused by the system)."""


def load_recording(recording: Recording | str | Path, name: str = "recording") -> Recording:
    """``recording`` itself, or the :class:`Recording` saved at that path."""
    if isinstance(recording, Recording):
        return recording
    if isinstance(recording, (str, Path)):
        return Recording.load(recording)
    raise InputError(f"{name}: expected a dlsik.Recording or the path of a saved one (.npz), "
                     f"got {type(recording).__name__}")


def check_recording(robot: Robot, rec: Recording, name: str = "recording") -> None:
    """Raise :class:`InputError` unless ``rec`` was made on a chain like ``robot``'s.

    The joint count must match; so must the robot's name and the joint names when the
    recording has them (a recording saved before they were recorded is checked by count only).
    Joint positions must be finite (a diverged run cannot be drawn).
    """
    if rec.q.ndim != 2 or rec.q.shape[0] == 0:
        raise InputError(f"{name}: expected joint positions q of shape (N, {robot.dof}) with N >= 1, got {rec.q.shape}")
    who = f" ({rec.robot_name!r})" if rec.robot_name else ""
    if rec.q.shape[1] != robot.dof:
        raise InputError(f"{name}: the recording{who} has {rec.q.shape[1]} joints, but robot {robot.name!r} "
                         f"has {robot.dof} ({', '.join(robot.joint_names)})")
    if rec.robot_name and rec.robot_name != robot.name:
        raise InputError(f"{name}: the recording was made on robot {rec.robot_name!r}, not on {robot.name!r}; "
                         f"view it with the robot it was made on")
    if rec.joint_names and tuple(rec.joint_names) != tuple(robot.joint_names):
        raise InputError(f"{name}: the recording{who} has joints {', '.join(rec.joint_names)}, but robot "
                         f"{robot.name!r} has {', '.join(robot.joint_names)}")
    if not np.all(np.isfinite(rec.q)):
        bad = int(np.argmax(~np.all(np.isfinite(rec.q), axis=1)))
        raise InputError(f"{name}: joint positions must be finite, got NaN or inf from sample {bad} "
                         f"(t = {float(rec.t[bad]):.6g} s)")


def check_eps_band(eps_band: Any) -> float | None:
    """The damping band eps (> 0, finite) as a float; None stays None (the run's own, or the default)."""
    if eps_band is None:
        return None
    try:
        eps = float(eps_band)
    except (TypeError, ValueError):
        raise InputError(f"eps_band: expected a positive number, got {eps_band!r}") from None
    if not (np.isfinite(eps) and eps > 0.0):
        raise InputError(f"eps_band: expected a positive finite number, got {eps_band!r}")
    return eps


def check_port(host: str, port: Any) -> socket.socket:
    """A socket bound to ``(host, port)`` (port 0: a free one), ready for ``listen``.

    Raises:
        InputError: the port is not an integer in 0..65535.
        PortError: it is in use on ``host``, or the system refuses to listen there.
    """
    if isinstance(port, bool) or not isinstance(port, (int, np.integer)) or not 0 <= int(port) <= 65535:
        raise InputError(f"port: expected an integer in 0..65535 (0: any free port), got {port!r}")
    sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # a listener still refuses; TIME_WAIT does not
    try:
        sock.bind((host, int(port)))
    except OSError as exc:
        sock.close()
        if exc.errno == errno.EADDRINUSE:
            raise PortError(f"port: {port} on {host} is in use; choose another port, or 0 for any free one") from None
        raise PortError(f"port: cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    return sock
