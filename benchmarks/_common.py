"""What every benchmark script shares: its ``--json`` / ``--no-json`` options and where it writes;
:func:`spin`, the untimed runs before a timed one; :func:`rounds`, the servo benchmarks' turns.

A full run (no ``--quick``) writes ``benchmarks/results/NAME.json`` (the figures the docs'
tables are rendered from: ``make bench-docs``); a quick run writes only where ``--json PATH``
says (``make bench-check`` gives it a temporary file).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results"


def add_output_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", metavar="PATH", default=None,
                        help="write the results here (default: benchmarks/results/NAME.json for a full run, "
                             "nowhere for --quick)")
    parser.add_argument("--no-json", action="store_true", help="write no results file")


def output_path(args: argparse.Namespace, name: str) -> Path | None:
    if args.no_json:
        return None
    if args.json is not None:
        return Path(args.json)
    return None if getattr(args, "quick", False) else RESULTS / f"{name}.json"


WARM_S = 0.3  # the untimed runs before a timed run (docs/benchmarks.md section 1)


def spin(fn: Callable[[], object], seconds: float = WARM_S) -> None:
    """Run ``fn`` untimed for ``seconds``: on a shared vCPU a loop that starts just after the
    process waited (on a peer's subprocess, say) runs at up to twice its time for tens of ms."""
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        fn()


@dataclass
class Rounds:
    """What :func:`rounds` measured: dlsik's runs' step times and its last q, each peer's step
    times and last (q, extra), and per peer the ratio of each round's two runs side by side."""

    mine: list = field(default_factory=list)
    q_mine: Any = None
    runs: dict = field(default_factory=dict)
    last: dict = field(default_factory=dict)
    paired: dict = field(default_factory=dict)


def rounds(mine: Callable[[], tuple[Any, Any]], peers: dict[str, Callable[[], tuple[Any, Any, Any]]], repeats: int,
           failed: Callable[[str, Exception], None], errors: tuple[type[Exception], ...] = ()) -> Rounds:
    """``repeats`` rounds; in each, every peer's run (``peers[name]() -> (q, step times, extra)``)
    comes right after a timed run of dlsik's (``mine() -> (q, step times)``), itself after
    :func:`spin`: every solver's runs are spread over the whole benchmark, so that a slow phase of
    the host (a few seconds on shared vCPUs) decides no figure alone. A peer whose run raises one
    of ``errors`` is reported to ``failed`` and left out of the later rounds."""
    out = Rounds()
    live = dict(peers)
    for _ in range(repeats):
        for name, run in list(live.items()):
            spin(mine)
            out.q_mine, dt = mine()
            out.mine.append(dt)
            try:
                q, dt_peer, extra = run()
            except errors as e:
                failed(name, e)
                del live[name]
                continue
            out.last[name] = (q, extra)
            out.runs.setdefault(name, []).append(dt_peer)
            out.paired.setdefault(name, []).append(float(np.median(dt) / np.median(dt_peer)))
    return out
