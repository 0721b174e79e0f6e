"""Position IK side by side with the peers, TRAC-IK protocol (see dlsik.bench.ik).

    python benchmarks/ik.py [--quick] [--configs N] [--batch N] [--seed N] [--json PATH | --no-json]

Same as ``dlsik bench``, and writes the results (benchmarks/results/ik.json for a full run).
"""

from __future__ import annotations

import argparse
from dataclasses import asdict

from _common import add_output_args, output_path
from dlsik.bench.ik import FIRST, REFERENCE, Report, run
from dlsik.bench.results import Results

DISTS = ("dlsik", "numpy", "numba", "pin", "roboticstoolbox-python", "pytracik", "example-robot-data", "rtb-data")


def results(report: Report, quick: bool, configs: int, res: Results) -> Results:
    """The report as figures and checks: per arm dlsik's median / ik_LM and its success in 5 ms,
    the batch throughput per arm."""
    res.figures = {"configs": configs, "reference": REFERENCE, "rows": [asdict(r) for r in report.rows],
                   "batch": [asdict(b) for b in report.batch], "notes": report.notes}
    res.skipped += [n for n in report.notes if "skipped" in n]
    key = {"panda": "panda", "ur5": "ur5", "irb140": "irb140", "so100 pose": "so100_pose",
           "so100 position": "so100_position"}
    for r in report.rows:
        if r.solver != "dlsik":
            continue
        arm = key.get(r.arm, r.arm.replace(" ", "_"))
        if r.ratio_to_reference is None:
            res.skip(f"{r.arm}: median / ik_LM, roboticstoolbox-python not installed")
        else:
            res.check(f"{arm}.median_over_ik_LM", r.ratio_to_reference, better="lower", unit="time ratio",
                      peer=REFERENCE, what=f"{r.arm}: solve_ik median / roboticstoolbox ik_LM median")
        res.check(f"{arm}.success_in_5ms", r.success_in_time, better="higher", unit="%",
                  what=f"{r.arm}: solve_ik success within 5 ms, checked with Pinocchio")
    for b in report.batch:
        arm = key.get(b.arm, b.arm.replace(" ", "_"))
        res.check(f"{arm}.batch_solves_per_s", b.solves_per_second, better="higher", unit="solves/s",
                  what=f"{b.arm}: solve_ik_batch of {b.count} targets, {b.threads} threads, wall clock")
        if b.first_per_second is not None:
            res.check(f"{arm}.batch_first_over_steady", b.first_per_second / b.solves_per_second, better="higher",
                      unit="rate ratio", what=f"{b.arm}: rate of the first batch of {FIRST:,} after loading / the "
                      f"steady rate (target >= 0.5)")
    return res


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="100 targets per arm, 5,000 in the batch")
    parser.add_argument("--configs", type=int, default=None, help="targets per arm (default 500)")
    parser.add_argument("--batch", type=int, default=None, help="targets in the batch run (default 20,000)")
    parser.add_argument("--seed", type=int, default=0)
    add_output_args(parser)
    args = parser.parse_args()
    configs = args.configs or (100 if args.quick else 500)
    batch = args.batch if args.batch is not None else (5_000 if args.quick else 20_000)
    res = Results("ik", args.quick, dists=DISTS)
    try:
        import pinocchio  # noqa: F401  (the independent check of every answer)
    except ImportError:
        res.skip("the whole IK benchmark: pin (Pinocchio, the independent check) not installed")
        res.write(output_path(args, "ik"))
        return
    report = run(configs=configs, batch=batch, seed=args.seed)
    results(report, args.quick, configs, res).write(output_path(args, "ik"))


if __name__ == "__main__":
    main()
