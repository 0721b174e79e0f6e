"""What every benchmark script shares: its ``--json`` / ``--no-json`` options and where it writes;
:func:`spin`, the untimed runs before a timed one.

A full run (no ``--quick``) writes ``benchmarks/results/NAME.json`` (the figures the docs'
tables are rendered from: ``make bench-docs``); a quick run writes only where ``--json PATH``
says (``make bench-check`` gives it a temporary file).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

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
