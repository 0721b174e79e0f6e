"""What one more array argument costs a compiled call (the design of the kernels' state arrays).

Usage: ``python benchmarks/kernel_args.py [--quick]``

The damped solve costs about 1.7 us per call, much of it numba's conversion of its array
arguments; docs/architecture.md ("State arrays") explains why the state is two typed arrays
(int64, float64) rather than one float64 array or one array per block. This times a trivial
kernel called from Python with 4 arrays, with 5 (one more int64 array) and with 4 arrays plus
an in-kernel ``.view(np.int64)`` of a float64 one (the way to keep integers without a fifth
argument). Figures: the minimum and the median over repeats of the mean per call (thread CPU
time), in the same process.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numba as nb
import numpy as np

from _common import add_output_args, output_path
from dlsik.bench.results import Results


@nb.njit(cache=False)
def _four(J, buf, dq, sig):  # type: ignore[no-untyped-def]  # noqa: ANN001, ANN202
    return buf[0] + J[0, 0] + dq[0] + sig[0]


@nb.njit(cache=False)
def _five(J, ints, buf, dq, sig):  # type: ignore[no-untyped-def]  # noqa: ANN001, ANN202
    return buf[0] + J[0, 0] + dq[0] + sig[0] + ints[0]


@nb.njit(cache=False)
def _four_view(J, buf, dq, sig):  # type: ignore[no-untyped-def]  # noqa: ANN001, ANN202
    ints = buf[:16].view(np.int64)
    return buf[0] + J[0, 0] + dq[0] + sig[0] + ints[1]


def _per_call_ns(fn, args: tuple, calls: int) -> float:  # type: ignore[no-untyped-def]  # noqa: ANN001
    t0 = time.thread_time()
    for _ in range(calls):
        fn(*args)
    return (time.thread_time() - t0) / calls * 1e9


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and calls")
    add_output_args(parser)
    args = parser.parse_args()
    repeats, calls = (9, 20_000) if args.quick else (25, 50_000)
    res = Results("kernel_args", args.quick)
    J, buf, dq, sig = np.ones((6, 6)), np.ones(1000), np.ones(6), np.ones(2)
    ints = np.ones(40, dtype=np.int64)
    cases = {"4 arrays": (_four, (J, buf, dq, sig)), "5 arrays (+ int64)": (_five, (J, ints, buf, dq, sig)),
             "4 arrays + .view(int64)": (_four_view, (J, buf, dq, sig))}
    for fn, fargs in cases.values():
        fn(*fargs)  # compile
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(repeats):
        for name, (fn, fargs) in cases.items():
            times[name].append(_per_call_ns(fn, fargs, calls))
    print(f"machine: {platform.platform()}, {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}; "
          f"python {platform.python_version()}, numpy {np.__version__}, numba {nb.__version__}")
    print(f"{'call':<26} {'min [ns]':>9} {'median [ns]':>12}")
    for name, t in times.items():
        print(f"{name:<26} {min(t):9.1f} {float(np.median(t)):12.1f}")
    res.figures["rows"] = [{"call": name, "min_ns": min(t), "median_ns": float(np.median(t))}
                           for name, t in times.items()]
    four = float(np.median(times["4 arrays"]))
    res.check("five_over_four", float(np.median(times["5 arrays (+ int64)"])) / four, better="lower",
              unit="time ratio", peer="4 arrays", what="a trivial kernel with one more int64 array / with 4 arrays")
    res.check("view_over_four", float(np.median(times["4 arrays + .view(int64)"])) / four, better="lower",
              unit="time ratio", peer="4 arrays", what="4 arrays + an in-kernel .view(int64) / 4 arrays")
    res.write(output_path(args, "kernel_args"))


if __name__ == "__main__":
    main()
