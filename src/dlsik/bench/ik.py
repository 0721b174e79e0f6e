"""Side-by-side position-IK benchmark on the TRAC-IK protocol (docs/benchmarks.md).

Per arm: ``configs`` joint configurations drawn uniformly within the limits (fixed seed);
targets = their FK by Pinocchio; every solve starts from the middle of the joint range;
success = position error <= 1e-5 m, rotation angle <= 1e-4 rad (position only for
position-only goals) and the answer within the limits (to 1e-6), all checked with
Pinocchio, and the call returning within 5 ms. Every solver runs in this one process, so the
ratios to roboticstoolbox ``ik_LM`` are measured side by side; the absolute times vary up to
~1.7x between processes on a shared machine.

Then batch throughput: :func:`dlsik.solve_ik_batch` over many targets on all the cores
numba uses, answers checked with Pinocchio too.
"""

from __future__ import annotations

import gc
import math
import os
import platform
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numba
import numpy as np

from dlsik.bench.arms import ARMS, Arm, clean_urdf, find_urdf
from dlsik.bench.peers import TIMEOUT, Solver, make_solvers, pin_chain_model, version_of
from dlsik.ik import solve_ik_batch
from dlsik.model import Robot

__all__ = ["run", "Row", "BatchRow", "Report", "POS_TOL", "ROT_TOL"]

POS_TOL = 1e-5  # [m]
ROT_TOL = 1e-4  # [rad]
LIMIT_TOL = 1e-6  # [rad or m] slack on the joint limits in the independent check (TRAC-IK's answers
# can sit 5e-9 rad outside a limit through float rounding of the URDF's values)
REFERENCE = "rtb ik_LM"


@dataclass(frozen=True)
class Row:
    """One solver on one arm: success [%] within 5 ms and the time per call [ms]."""

    arm: str
    dof: int
    solver: str
    success_in_time: float
    success_any_time: float
    median_ms: float
    p95_ms: float
    ratio_to_reference: float | None


@dataclass(frozen=True)
class BatchRow:
    arm: str
    dof: int
    count: int
    seconds: float
    solves_per_second: float
    solves_per_cpu_second: float
    success: float
    threads: int
    # the first FIRST solves of the process's first batch after its kernel is loaded [solves/s]
    first_per_second: float | None = None


FIRST = 1_000  # the solves timed as the start of a batch (target: within 2x the steady rate)


@dataclass
class Report:
    rows: list[Row] = field(default_factory=list)
    batch: list[BatchRow] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


class _Checker:
    """Independent check of answers with Pinocchio FK on the same URDF."""

    def __init__(self, urdf: Path, arm: Arm, joint_names: tuple[str, ...]) -> None:
        import pinocchio as pin

        self.pin = pin
        self.model = pin_chain_model(urdf, joint_names)
        self.data = self.model.createData()
        self.fid = self.model.getFrameId(arm.tip, pin.BODY)
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        self.position_only = arm.position_only

    def fk(self, q: np.ndarray) -> np.ndarray:
        self.pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.fid].homogeneous.copy()

    def ok(self, q: np.ndarray | None, T: np.ndarray) -> bool:
        if q is None or q.shape != self.lower.shape or not np.all(np.isfinite(q)):
            return False
        if np.any(q < self.lower - LIMIT_TOL) or np.any(q > self.upper + LIMIT_TOL):
            return False
        M = self.fk(q)
        if np.linalg.norm(M[:3, 3] - T[:3, 3]) > POS_TOL:
            return False
        return self.position_only or np.linalg.norm(self.pin.log3(T[:3, :3] @ M[:3, :3].T)) <= ROT_TOL


def _time_solver(
    solver: Solver, targets: np.ndarray, q0: np.ndarray, check: _Checker
) -> tuple[np.ndarray, np.ndarray]:
    """(seconds (N,), verified (N,)) of one solver over the targets, from q0 each time."""
    for T in targets[:5]:  # warm-up: compilation, caches
        solver.solve(solver.prepare(T), q0.copy())
    goals = [solver.prepare(T) for T in targets]
    seconds = np.empty(len(targets))
    answers: list[np.ndarray | None] = []
    gc.disable()
    try:
        for i, goal in enumerate(goals):
            start = q0.copy()
            t = time.perf_counter()
            q = solver.solve(goal, start)
            seconds[i] = time.perf_counter() - t
            answers.append(q)
    finally:
        gc.enable()
    verified = np.array([check.ok(q, T) for q, T in zip(answers, targets, strict=True)])
    return seconds, verified


def _arm_rows(arm: Arm, robot: Robot, urdf: Path, configs: int, seed: int, echo: Callable[[str], Any]) -> list[Row]:
    check = _Checker(urdf, arm, robot.joint_names)
    if not (np.allclose(check.lower, robot.lower) and np.allclose(check.upper, robot.upper)):
        echo(f"  warning: {arm.label}: Pinocchio and dlsik read different joint limits")
    Q = robot.random_configurations(configs, seed=seed)
    targets = np.array([check.fk(q) for q in Q])
    q0 = robot.mid_configuration()
    solvers, missing = make_solvers(robot, urdf, arm)
    for name in missing:
        echo(f"  {arm.label}: {name} not available")
    results = {}
    for solver in solvers:
        seconds, verified = _time_solver(solver, targets, q0, check)
        results[solver.name] = (seconds, verified)
    ref = results.get(REFERENCE)
    ref_median = float(np.median(ref[0])) if ref is not None else None
    rows = []
    for name, (seconds, verified) in results.items():
        med = float(np.median(seconds))
        rows.append(Row(
            arm=arm.label, dof=robot.dof, solver=name,
            success_in_time=100.0 * float(np.mean(verified & (seconds <= TIMEOUT))),
            success_any_time=100.0 * float(np.mean(verified)),
            median_ms=1e3 * med, p95_ms=1e3 * float(np.percentile(seconds, 95)),
            ratio_to_reference=None if ref_median is None else med / ref_median,
        ))
    return rows


def _batch_row(arm: Arm, robot: Robot, urdf: Path, count: int, seed: int, repeats: int = 3) -> BatchRow:
    """Best of ``repeats`` wall-clock runs (a shared machine only ever slows a run down)."""
    check = _Checker(urdf, arm, robot.joint_names)
    Q = robot.random_configurations(count, seed=seed + 1)
    targets = np.array([check.fk(q) for q in Q])
    weights = arm.dlsik_weights(robot.dof)
    solve_ik_batch(robot, targets[:8], weights=weights)  # compile outside the clock
    first = min(FIRST, count)  # the first batch after loading: allocation, threads waking
    t = time.perf_counter()
    solve_ik_batch(robot, targets[:first], weights=weights)
    first_rate = first / (time.perf_counter() - t)
    best = (math.inf, math.inf)
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        res = solve_ik_batch(robot, targets, weights=weights)
        best = min(best, (time.perf_counter() - t, time.process_time() - c))
    seconds, cpu = best
    verified = np.array([bool(s) and check.ok(q, T)
                         for s, q, T in zip(res.success, res.q, targets, strict=True)])
    return BatchRow(arm.label, robot.dof, count, seconds, count / seconds, count / cpu,
                    100.0 * float(np.mean(verified)), numba.get_num_threads(), first_rate)


def machine() -> str:
    """Platform, CPU, core count and the versions of everything compared."""
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = ", ".join(f"{d} {version_of(d)}" for d in (
        "dlsik", "numpy", "numba", "pin", "roboticstoolbox-python", "pytracik", "example-robot-data", "rtb-data"))
    try:
        load = "load average at the end %.2f %.2f %.2f" % os.getloadavg()  # other processes share the cores
    except OSError:
        load = "load average unknown"
    return (f"{platform.platform()}; {cpu}; {os.cpu_count()} CPUs (numba threads {numba.get_num_threads()}); "
            f"{load}; Python {sys.version.split()[0]}; {versions}")


def run(*, configs: int = 500, batch: int = 20_000, seed: int = 0, echo: Callable[[str], Any] = print,
        arms: Sequence[Arm] = ARMS) -> Report:
    """Run the benchmark on ``arms`` (default: every installed standard arm); print and return
    the :class:`Report`."""
    report = Report()
    if hasattr(os, "getloadavg"):
        report.notes.append("load average at the start: %.2f %.2f %.2f (2 busy cores read 2.0)" % os.getloadavg())
    folder = Path(tempfile.mkdtemp(prefix="dlsik-bench-"))
    for arm in arms:
        source = find_urdf(arm)
        if source is None:
            report.notes.append(f"{arm.label}: {arm.package} not installed, skipped")
            continue
        urdf = clean_urdf(source, folder / arm.label.replace(" ", "_"), base=arm.base, tip=arm.tip)
        robot = Robot.from_urdf(urdf, tip=arm.tip, base=arm.base)
        echo(f"... {arm.label} ({robot.dof} joints, {configs} targets)")
        report.rows += _arm_rows(arm, robot, urdf, configs, seed, echo)
        if batch and not arm.position_only and robot.dof >= 6:
            report.batch.append(_batch_row(arm, robot, urdf, batch, seed))
    echo(format_report(report, configs))
    return report


def format_report(report: Report, configs: int) -> str:
    """The tables as Markdown, then the verdict on the targets and the machine."""
    lines = [
        f"Position IK, TRAC-IK protocol: {configs} targets per arm, start at mid-range, success = "
        f"|dp| <= {POS_TOL:g} m, angle <= {ROT_TOL:g} rad, within limits, checked with Pinocchio, within "
        f"{TIMEOUT * 1e3:g} ms",
        "",
        "| arm | dof | solver | success % (<= 5 ms) | success % (any time) | median ms | p95 ms | median / ik_LM |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in report.rows:
        ratio = "-" if r.ratio_to_reference is None else f"{r.ratio_to_reference:.2f}"
        lines.append(f"| {r.arm} | {r.dof} | {r.solver} | {r.success_in_time:.1f} | {r.success_any_time:.1f} | "
                     f"{r.median_ms:.4f} | {r.p95_ms:.4f} | {ratio} |")
    if report.batch:
        lines += ["", "| batch (solve_ik_batch, best of 3) | dof | targets | seconds | solves/s | solves per CPU-s "
                  f"| success % | threads | first {FIRST:,} solves/s |", "|---|---|---|---|---|---|---|---|---|"]
        for b in report.batch:
            head = "-" if b.first_per_second is None else f"{b.first_per_second:,.0f}"
            lines.append(f"| {b.arm} | {b.dof} | {b.count} | {b.seconds:.3f} | {b.solves_per_second:,.0f} | "
                         f"{b.solves_per_cpu_second:,.0f} | {b.success:.2f} | {b.threads} | {head} |")
    lines += ["", *verdict(report), "", *report.notes, f"machine: {machine()}"]
    return "\n".join(lines)


def verdict(report: Report) -> list[str]:
    """The issue's three targets, each PASS or FAIL as measured in this run."""
    ours = [r for r in report.rows if r.solver == "dlsik"]
    out = []
    if ours:
        worst = min(r.success_in_time for r in ours)
        out.append(f"target success >= 99.9 % in 5 ms on every arm: {'PASS' if worst >= 99.9 else 'FAIL'} "
                   f"(lowest {worst:.1f} %)")
        ratios = [r.ratio_to_reference for r in ours if r.ratio_to_reference is not None]
        if ratios:
            out.append(f"target median <= 0.5x ik_LM: {'PASS' if max(ratios) <= 0.5 else 'FAIL'} "
                       f"(ratios {', '.join(f'{x:.2f}' for x in ratios)})")
    six = [b for b in report.batch if b.dof == 6]
    if six:
        best = max(b.solves_per_second for b in six)
        out.append(f"target batch >= 50,000 solves/s for a 6-joint arm: {'PASS' if best >= 50_000 else 'FAIL'} "
                   f"({', '.join(f'{b.arm} {b.solves_per_second:,.0f}/s' for b in six)})")
    return out
