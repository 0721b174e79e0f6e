"""The benchmarks' results as JSON: the machine, the versions, the load and every figure.

Every script in ``benchmarks/`` builds one :class:`Results`, adds its figures (free-form,
JSON-serialisable: the tables of the docs are rendered from them, :mod:`dlsik.bench.render`)
and its checks (named numbers that ``make bench-check`` compares with the floors in
``benchmarks/floors.toml``), and writes it with :meth:`Results.write`. A check says which way
is better: ``"lower"`` for a time or a time ratio (ours / the peer's, or ours / a reference
of our own), ``"higher"`` for a throughput.

The file is plain JSON::

    {"benchmark": "clik", "quick": false, "date": "2026-12-17T21:40:00+00:00",
     "machine": {...}, "versions": {...}, "load": {"start": [1m, 5m, 15m], "end": [...]},
     "figures": {...}, "checks": {"online_over_pin": {"value": 0.16, "better": "lower", ...}},
     "skipped": ["mink: not installed"]}
"""

from __future__ import annotations

import datetime as _dt
import importlib.metadata as md
import json
import os
import platform
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Results", "machine", "load_average", "versions", "cpu_model"]

BETTER = ("lower", "higher")


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo, else what :mod:`platform` says."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown CPU"


def machine() -> dict[str, Any]:
    """Platform, CPU model, core count and Python of this machine."""
    return {"platform": platform.platform(), "cpu": cpu_model(), "cpus": os.cpu_count(),
            "python": sys.version.split()[0]}


def load_average() -> list[float]:
    """The 1, 5 and 15 minute load averages (2 busy cores read 2.0); NaNs where unknown."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return [float("nan")] * 3


def versions(*dists: str) -> dict[str, str]:
    """{distribution: installed version or "not installed"}."""
    out = {}
    for d in dists:
        try:
            out[d] = md.version(d)
        except md.PackageNotFoundError:
            out[d] = "not installed"
    return out


@dataclass
class Results:
    """One benchmark run: figures and checks, written as JSON at the end."""

    benchmark: str
    quick: bool
    dists: tuple[str, ...] = ("dlsik", "numpy", "numba")
    figures: dict[str, Any] = field(default_factory=dict)
    checks: dict[str, dict[str, Any]] = field(default_factory=dict)
    skipped: list[str] = field(default_factory=list)
    date: str = field(default_factory=lambda: _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"))
    load_start: list[float] = field(default_factory=load_average)

    def check(self, key: str, value: float, *, better: str, unit: str, what: str, peer: str | None = None) -> None:
        """Record a checked number: ``better`` "lower" (times, time ratios) or "higher" (rates)."""
        if better not in BETTER:
            raise ValueError(f"better: expected one of {BETTER}, got {better!r}")
        self.checks[key] = {"value": float(value), "better": better, "unit": unit, "what": what, "peer": peer}

    def skip(self, why: str) -> None:
        """Say that a part did not run (a peer not installed, ...)."""
        self.skipped.append(why)
        print(f"skipped: {why}")

    def as_dict(self) -> dict[str, Any]:
        return {"benchmark": self.benchmark, "quick": self.quick, "date": self.date, "machine": machine(),
                "versions": versions(*self.dists),
                "load": {"start": self.load_start, "end": load_average()},
                "figures": self.figures, "checks": self.checks, "skipped": self.skipped}

    def write(self, path: str | Path | None) -> Path | None:
        """Write the JSON to ``path`` (folders created); None writes nothing."""
        if path is None:
            return None
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.as_dict(), indent=1, sort_keys=False, allow_nan=True) + "\n")
        print(f"results: {path}")
        return path
