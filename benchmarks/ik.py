"""Position IK side by side with the peers, TRAC-IK protocol (see dlsik.bench.ik).

    python benchmarks/ik.py [--quick] [--configs N] [--batch N] [--seed N]

Same as ``dlsik bench``.
"""

from __future__ import annotations

import argparse

from dlsik.bench.ik import run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="100 targets per arm, 5,000 in the batch")
    parser.add_argument("--configs", type=int, default=None, help="targets per arm (default 500)")
    parser.add_argument("--batch", type=int, default=None, help="targets in the batch run (default 20,000)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    configs = args.configs or (100 if args.quick else 500)
    batch = args.batch if args.batch is not None else (5_000 if args.quick else 20_000)
    run(configs=configs, batch=batch, seed=args.seed)


if __name__ == "__main__":
    main()
