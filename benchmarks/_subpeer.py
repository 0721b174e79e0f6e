"""Run a peer that needs its own virtual environment (placo, EmbodiK: they pin Pinocchio 3.8) as a
subprocess of the same benchmark run, and read back its JSON.

The environment is ``.venv-peers-cpp`` at the repository's root (``make peers-venv`` creates it)
or the one ``DLSIK_PEERS_VENV`` names. The child gets its input as JSON on stdin and prints
one JSON object as its last line of stdout; it never imports dlsik (which is not installed
there): the benchmark hands it plain lists (URDF path, joint names, targets) and computes every
error and violation itself, from the q the child returns, exactly as for the in-process peers.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any

__all__ = ["SubpeerError", "venv_python", "run_script", "versions"]

ROOT = Path(__file__).resolve().parents[1]


class SubpeerError(RuntimeError):
    """The child failed: its exit code and the end of its stderr."""


def venv_python() -> Path | None:
    """The peers' interpreter, or None when the environment does not exist."""
    venv = Path(os.environ.get("DLSIK_PEERS_VENV") or ROOT / ".venv-peers-cpp")
    py = venv / "bin" / "python"
    return py if py.is_file() else None


def run_script(script: str | Path, payload: dict[str, Any], *, timeout: float = 600.0) -> dict[str, Any]:
    """Run ``script`` (a file path, or Python source) in the peers' environment with ``payload`` on
    stdin; return the JSON object it printed last. Raises :class:`SubpeerError` (no environment,
    non-zero exit, no JSON)."""
    py = venv_python()
    if py is None:
        raise SubpeerError("no .venv-peers-cpp (make peers-venv) and no DLSIK_PEERS_VENV")
    path = Path(script) if isinstance(script, Path) or str(script).endswith(".py") else None
    cmd = [str(py), str(path)] if path is not None else [str(py), "-c", str(script)]
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    env.pop("PYTHONPATH", None)  # nothing of this environment's dlsik or packages leaks in
    try:
        done = subprocess.run(cmd, input=json.dumps(payload), capture_output=True, text=True, env=env,
                              timeout=timeout)
    except subprocess.TimeoutExpired as e:
        raise SubpeerError(f"{cmd[1]}: no answer within {timeout:g} s") from e
    if done.returncode != 0:
        raise SubpeerError(f"{cmd[1]} exited {done.returncode}: {done.stderr.strip()[-2000:]}")
    lines = [ln for ln in done.stdout.splitlines() if ln.strip()]
    try:
        return json.loads(lines[-1])
    except (IndexError, json.JSONDecodeError) as e:
        raise SubpeerError(f"{cmd[1]} printed no JSON line: {done.stdout[-500:]!r}") from e


VERSIONS = """
import importlib.metadata as md, json, sys
out = {}
for d in json.load(sys.stdin)["dists"]:
    try:
        out[d] = md.version(d)
    except md.PackageNotFoundError:
        out[d] = "not installed"
print(json.dumps(out))
"""


def versions(*dists: str) -> dict[str, str]:
    """{distribution: version} inside the peers' environment."""
    return run_script(VERSIONS, {"dists": list(dists)}, timeout=60.0)
