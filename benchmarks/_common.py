"""What every benchmark script shares: its ``--json`` / ``--no-json`` options and where it writes.

A full run (no ``--quick``) writes ``benchmarks/results/NAME.json`` (the figures the docs'
tables are rendered from: ``make bench-docs``); a quick run writes only where ``--json PATH``
says (``make bench-check`` gives it a temporary file).
"""

from __future__ import annotations

import argparse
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
