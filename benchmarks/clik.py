"""One CLIK cycle: dlsik's ``Clik.step`` against the same step written on Pinocchio + NumPy.

Usage: ``python benchmarks/clik.py [--quick]``

The step (docs/theory.md section 5) on the IRb2000, built in both libraries from the same DH table:
FK + Jacobian at the tool point, the quaternion pose error, v = v_d + K e, the smallest singular
value, the band damping lam^2 and the damped solve dq = J^T (J J^T + lam^2 I)^-1 v.

- dlsik: ``Clik.step`` with ``DampedInverse(SigmaBand(0.04, 0.04), InverseIteration(count=2))``
  (and with ``ExactSVD``, the same estimate the NumPy version computes);
- Pinocchio + NumPy: ``forwardKinematics`` + ``computeJointJacobians`` + ``updateFramePlacement``
  + ``getFrameJacobian(LOCAL_WORLD_ALIGNED)``, the error from ``pin.Quaternion`` (scalar algebra),
  s_min from ``np.linalg.eigvalsh(J J^T)`` (cheaper than an SVD), ``np.linalg.solve`` for the
  damped system; and the same without the estimate (the floor: FK, J, error, solve).

Each figure is the minimum over repeats of the mean over a loop of calls on configurations
along the wrist scenario's path (the minimum filters out other processes on shared vCPUs).
Target (issue 4): dlsik / Pinocchio <= 0.5.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

# one BLAS thread: faster for the 6x6 NumPy calls of the peer (the default threads only add overhead)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import dlsik  # noqa: E402
from dlsik import damping  # noqa: E402
from dlsik.clik import Clik  # noqa: E402
from dlsik.inverse import DampedInverse  # noqa: E402
from dlsik.bench.results import Results  # noqa: E402
from dlsik.singular import ExactSVD, InverseIteration  # noqa: E402

from _common import add_output_args, output_path  # noqa: E402


def _pin_model(robot: dlsik.Robot):  # type: ignore[no-untyped-def]
    import pinocchio as pin

    model = pin.Model()
    parent = 0
    for j in robot.joints:
        c, s = np.cos(j.offset), np.sin(j.offset)
        rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
        M = j.origin @ rz
        parent = model.addJoint(parent, pin.JointModelRZ(), pin.SE3(M[:3, :3], M[:3, 3]), j.name)
    tool = robot.tool
    model.addFrame(pin.Frame("tool", parent, 0, pin.SE3(tool[:3, :3], tool[:3, 3]), pin.FrameType.OP_FRAME))
    return model


def _pin_step_factory(model, eps: float, lam_max: float, k: float, estimate: bool = True):  # type: ignore[no-untyped-def]
    """The step on Pinocchio + NumPy, written lean: scalar quaternion algebra, one 6x6 product
    A = J J^T reused by the estimate (eigvalsh, cheaper than an SVD) and the solve."""
    import pinocchio as pin

    data = model.createData()
    fid = model.getFrameId("tool")
    eye = np.eye(6)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    e = np.empty(6)

    def step(q: np.ndarray, T_des: np.ndarray, v_des: np.ndarray) -> np.ndarray:
        pin.forwardKinematics(model, data, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacement(model, data, fid)
        J = pin.getFrameJacobian(model, data, fid, lwa)
        M = data.oMf[fid]
        Q = pin.Quaternion(M.rotation)
        Qd = pin.Quaternion(T_des[:3, :3])
        w, x, y, z = Q.w, Q.x, Q.y, Q.z
        wd, xd, yd, zd = Qd.w, Qd.x, Qd.y, Qd.z
        if w * wd + x * xd + y * yd + z * zd < 0.0:
            wd, xd, yd, zd = -wd, -xd, -yd, -zd
        e[:3] = T_des[:3, 3] - M.translation
        e[3] = w * xd - wd * x - (yd * z - zd * y)
        e[4] = w * yd - wd * y - (zd * x - xd * z)
        e[5] = w * zd - wd * z - (xd * y - yd * x)
        v = v_des + k * e
        A = J @ J.T
        lam2 = 0.0
        if estimate:
            s_min = float(np.sqrt(max(np.linalg.eigvalsh(A)[0], 0.0)))
            lam2 = 0.0 if s_min >= eps else (1.0 - (s_min / eps) ** 2) * lam_max**2
        return J.T @ np.linalg.solve(A + lam2 * eye, v)

    return step


def _best(fns: dict, args: list, repeats: int, clock=time.perf_counter) -> dict:  # noqa: ANN001
    best = {key: float("inf") for key in fns}
    for _ in range(repeats):
        for key, fn in fns.items():
            t0 = clock()
            for a in args:
                fn(*a)
            best[key] = min(best[key], (clock() - t0) / len(args))
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    add_output_args(parser)
    args = parser.parse_args()
    res = Results("clik", args.quick, dists=("dlsik", "numpy", "numba", "pin"))
    try:
        import pinocchio as pin
    except ImportError:
        res.skip("pinocchio+numpy: pin not installed (the peers extra)")
        res.write(output_path(args, "clik"))
        sys.exit(0)

    from dlsik.experiments.scenarios import build_scenario

    robot = dlsik.load_robot("irb2000")
    sc = build_scenario("wrist", robot)
    times = np.linspace(0.0, sc.trajectory.duration, 400)
    poses, twists = sc.trajectory.sample(times)
    qs = [sc.q0 + 0.01 * np.sin(np.arange(6) + t) for t in times]
    cases = [(q, np.ascontiguousarray(T), np.ascontiguousarray(v)) for q, T, v in zip(qs, poses, twists, strict=True)]

    model = _pin_model(robot)
    data = model.createData()
    fid = model.getFrameId("tool")
    pin.framesForwardKinematics(model, data, qs[7])
    agree = np.abs(data.oMf[fid].homogeneous - robot.fk(qs[7])).max()
    k = 100.0
    pin_step = _pin_step_factory(model, 0.04, 0.04, k)
    pin_floor = _pin_step_factory(model, 0.04, 0.04, k, estimate=False)
    band = damping.SigmaBand(eps=0.04, lam_max=0.04)
    online = Clik(robot, DampedInverse(band, InverseIteration(count=2)), gain=(k, k), dt=1e-3, limits=None)
    exact = Clik(robot, DampedInverse(band, ExactSVD()), gain=(k, k), dt=1e-3, limits=None)
    # both compute the same dq (same law, same exact s_min for ExactSVD)
    q, T, v = cases[100]
    diff = np.abs(exact.step(q, T, v).dq - pin_step(q, T, v)).max()
    fns = {"pinocchio+numpy": pin_step, "pinocchio+numpy, no estimate": pin_floor, "dlsik online": online.step,
           "dlsik exact": exact.step}
    # wall clock, and this thread's CPU time: on a loaded machine a loop of slow calls is
    # preempted in every repeat and its wall time inflates, its CPU time much less
    best = _best(fns, cases, 5 if args.quick else 25)
    cpu = _best(fns, cases, 5 if args.quick else 25, clock=time.thread_time)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"load average {load:.1f}")
    print(f"versions: python {platform.python_version()}, dlsik {dlsik.__version__}, numpy {np.__version__}, "
          f"pinocchio {pin.__version__}")
    print(f"check: FK agreement {agree:.1e} m, dq agreement (exact SVD) {diff:.1e} rad/s")
    ref = best["pinocchio+numpy"]
    cref = cpu["pinocchio+numpy"]
    print(f"{'one CLIK step, IRb2000':32s} {'us':>8s} {'ratio to pin':>13s} {'CPU us':>8s} {'CPU ratio':>10s}")
    for key, t in best.items():
        print(f"{key:32s} {t * 1e6:8.2f} {t / ref:13.3f} {cpu[key] * 1e6:8.2f} {cpu[key] / cref:10.3f}")
    print(f"target: dlsik online / pinocchio+numpy <= 0.5 -> {'met' if best['dlsik online'] / ref <= 0.5 else 'NOT met'}")
    res.figures = {"robot": "irb2000", "fk_agreement_m": float(agree), "dq_agreement": float(diff),
                   "rows": [{"case": key, "us": t * 1e6, "ratio": t / ref, "cpu_us": cpu[key] * 1e6,
                             "cpu_ratio": cpu[key] / cref} for key, t in best.items()]}
    for key, name in (("dlsik online", "online_over_pin"), ("dlsik exact", "exact_over_pin")):
        res.check(name, cpu[key] / cref, better="lower", unit="time ratio", peer="pinocchio+numpy",
                  what=f"one CLIK step, IRb2000: {key} / Pinocchio + NumPy (thread CPU time)")
    res.write(output_path(args, "clik"))


if __name__ == "__main__":
    main()
