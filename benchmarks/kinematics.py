"""FK + geometric Jacobian: one Python call of dlsik against Pinocchio, and batched throughput.

Usage: ``python benchmarks/kinematics.py [--quick]``

Per call: ``robot.fk_jacobian(q)`` (fresh T (4, 4) and J (6, n)) and
``robot.fk_jacobian(q, out=(T, J))`` (written into the caller's arrays, as a loop that reuses
them does) against Pinocchio's ``computeJointJacobians`` + ``updateFramePlacement`` +
``getFrameJacobian(LOCAL_WORLD_ALIGNED)`` (which writes into its Data and returns J), both on the
same URDF (example-robot-data Panda ``panda_link8``, UR5 ``tool0``) in this process. Each figure
is the minimum over repeats of the mean over a loop of calls (the minimum filters out the other
processes on shared vCPUs). Batched: ``robot.fk_jacobian(Q)`` for Q (B, n), all cores,
configurations per second. Targets: per-call ratio dlsik / Pinocchio <= 0.5 for the plain call;
batch >= 2e6 /s on 2 cores. The machine's load average is printed at the
start and the end: other processes on shared cores slow both sides, not their ratio alone.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

import dlsik
from _common import add_output_args, output_path
from dlsik.bench.data import erd_robots
from dlsik.bench.results import Results
from dlsik.model import _kernels as K

CASES = [("panda", "panda_description/urdf/panda.urdf", "panda_link8"), ("ur5", "ur_description/urdf/ur5_robot.urdf", "tool0")]


def _best(fns: dict, qs: list, repeats: int, clock=time.perf_counter) -> dict:
    """Minimum over repeats of the mean time per call [s] over qs, for each function.

    The functions take turns within each repeat, so a burst of load from other processes
    hits all of them alike.
    """
    best = {k: float("inf") for k in fns}
    for _ in range(repeats):
        for key, fn in fns.items():
            t0 = clock()
            for q in qs:
                fn(q)
            best[key] = min(best[key], (clock() - t0) / len(qs))
    return best


def _pin_call(pin, model, data, fid):
    def call(q: np.ndarray):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacement(model, data, fid)
        return pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)

    return call


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    add_output_args(parser)
    args = parser.parse_args()
    res = Results("kinematics", args.quick, dists=("dlsik", "numpy", "numba", "pin", "example-robot-data"))
    res.figures = {"per_call": [], "batch": []}
    repeats, loop, batch = (10, 500, 20_000) if args.quick else (60, 1000, 200_000)

    import numba

    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, numba threads {numba.get_num_threads()}")
    versions = f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, dlsik {dlsik.__version__}"
    try:
        import pinocchio as pin

        versions += f", pinocchio {pin.__version__}"
    except ImportError:
        pin = None
        res.skip("Pinocchio: pin not installed (the peers extra); no per-call ratios")
    print("versions:", versions)
    print("load average (1, 5, 15 min) at start: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    erd = erd_robots()
    print()
    print("per call, min over repeats of the mean over a loop; 'raw kernel' = fk_jac through numba's dispatcher")
    print("into preallocated arrays; 'first version' = validate + np.empty + dispatcher (the method before tuning)")
    print("(wall: perf_counter; cpu: this thread's CPU time, less sensitive to other processes)")
    print(f"{'robot':12s} {'dlsik fk_jacobian [us]':>20s} {'out= [us]':>10s} {'pinocchio [us]':>16s} {'ratio':>7s} "
          f"{'out= ratio':>10s} {'raw kernel [us]':>16s} {'first version [us]':>18s} {'ratio':>7s}")
    for name, rel, tip in CASES:
        if erd is not None and (erd / rel).is_file():
            robot = dlsik.Robot.from_urdf(erd / rel, tip=tip)
        else:
            robot = dlsik.load_robot(name)
        qs = robot.random_configurations(loop, seed=0)
        qs = [np.ascontiguousarray(q) for q in qs]
        F, jtype = robot.chain

        T, J, off = np.empty((4, 4)), np.empty((6, robot.dof)), np.zeros(3)
        def before(q: np.ndarray, robot=robot, F=F, jtype=jtype, off=off):
            """The method as first written: validate, np.empty, numba's dispatcher (6 arrays)."""
            qa = robot._check_q(q)
            T1, J1 = np.empty((4, 4)), np.empty((6, robot.dof))
            K.fk_jac(F, jtype, qa, off, T1, J1)
            return T1, J1

        out = (np.empty((4, 4)), np.empty((6, robot.dof)))
        fns = {"raw": lambda q: K.fk_jac(F, jtype, q, off, T, J), "dlsik": robot.fk_jacobian, "before": before,
               "out": lambda q, fkj=robot.fk_jacobian, out=out: fkj(q, out=out)}
        if pin is not None and erd is not None and (erd / rel).is_file():
            model = pin.buildModelFromUrdf(str(erd / rel))
            lock = [i for i in range(1, model.njoints) if model.names[i] not in robot.joint_names]
            if lock:
                model = pin.buildReducedModel(model, lock, pin.neutral(model))
            data = model.createData()
            fid = model.getFrameId(tip)
            call = _pin_call(pin, model, data, fid)
            assert np.abs(call(qs[1]) - robot.fk_jacobian(qs[1])[1]).max() < 1e-10
            assert np.abs(call(qs[2]) - robot.fk_jacobian(qs[2], out=out)[1]).max() < 1e-10
            fns["pin"] = call
        for fn in fns.values():
            fn(qs[0])
        for label, clock in (("wall", time.perf_counter), ("cpu", time.thread_time)):
            t = _best(fns, qs, repeats, clock)
            t_raw, t_dl, t_pin = t["raw"], t["dlsik"], t.get("pin", float("nan"))
            res.figures["per_call"].append({
                "robot": name, "clock": label, "dlsik_us": t_dl * 1e6, "out_us": t["out"] * 1e6,
                "pin_us": t_pin * 1e6, "ratio": t_dl / t_pin, "out_ratio": t["out"] / t_pin,
                "raw_us": t_raw * 1e6, "first_version_us": t["before"] * 1e6})
            if label == "cpu" and "pin" in t:  # CPU time: less inflated by other processes than wall
                res.check(f"{name}.fk_jacobian_over_pin", t_dl / t_pin, better="lower", unit="time ratio",
                          peer="pinocchio", what=f"{name}: robot.fk_jacobian(q) / Pinocchio's three calls (CPU)")
                res.check(f"{name}.out_over_pin", t["out"] / t_pin, better="lower", unit="time ratio",
                          peer="pinocchio", what=f"{name}: robot.fk_jacobian(q, out=) / Pinocchio's three calls")
            print(f"{name + ' ' + label:12s} {t_dl * 1e6:20.3f} {t['out'] * 1e6:10.3f} {t_pin * 1e6:16.3f} "
                  f"{t_dl / t_pin:7.3f} {t['out'] / t_pin:10.3f} {t_raw * 1e6:16.3f} {t['before'] * 1e6:18.3f} "
                  f"{t['before'] / t_pin:7.3f}")
    print()
    print("batched: wall = min wall time per batch; cpu = min process CPU time (all threads), whose")
    print("2 x B / cpu is what two otherwise idle cores would give at perfect scaling")
    for name in ("ur5", "panda"):
        robot = dlsik.load_robot(name)
        Q = robot.random_configurations(batch, seed=1)
        robot.fk_jacobian(Q[:10])
        wall = cpu = float("inf")
        for _ in range(min(repeats, 10)):
            t0, c0 = time.perf_counter(), time.process_time()
            robot.fk_jacobian(Q)
            wall = min(wall, time.perf_counter() - t0)
            cpu = min(cpu, time.process_time() - c0)
        print(f"batched fk_jacobian {name:6s} B={batch}: wall {batch / wall / 1e6:.2f} million configurations/s "
              f"({wall * 1e3:.1f} ms); cpu {batch / cpu / 1e6:.2f} million/s per core, "
              f"x2 cores = {2 * batch / cpu / 1e6:.2f} million/s")
        res.figures["batch"].append({"robot": name, "B": batch, "wall_per_s": batch / wall,
                                     "cpu_per_s": batch / cpu, "wall_ms": wall * 1e3})
        res.check(f"{name}.batch_per_s", batch / wall, better="higher", unit="configurations/s",
                  what=f"{name}: batched fk_jacobian(Q), B={batch}, all cores, wall clock")

    print("load average (1, 5, 15 min) at end: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    res.write(output_path(args, "kinematics"))


if __name__ == "__main__":
    main()
