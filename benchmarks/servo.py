"""The servo step with limits and a posture task: dlsik against mink, pink, placo and EmbodiK.

Usage: ``python benchmarks/servo.py [--quick] [--json PATH | --no-json]``

Same robot (one kinematics-only URDF read by all three: the iiwa14 of rtb-data and the Panda of
example-robot-data), same tasks (the tip frame, position and orientation, plus a posture task
towards the start configuration), same position and velocity limits (the URDF's), same lines,
dt = 1 ms:

- dlsik: ``Clik(robot, gain=1/dt, limits="robot", tasks=[Posture()])`` (SNS on the damped
  inverse, the posture in the null space), then q += dt dq; gain 1/dt is the peers' one-step
  gain (FrameTask gain 1);
- pink: ``FrameTask(cost 1, 1)`` + ``PostureTask(cost 1e-3)``, ``ConfigurationLimit`` +
  ``VelocityLimit``, ``solve_ik(..., solver="daqp")``, ``integrate_inplace``;
- mink: the same names on ``mink.Configuration`` of the MuJoCo model compiled from the URDF;
- placo (C++ QP on Pinocchio) and EmbodiK (C++ SNS with task priority): they pin Pinocchio 3.8,
  so they run in ``.venv-peers-cpp`` (``make peers-venv``) as subprocesses of the same run
  (``benchmarks/_servo_cpp.py`` says how each is set up), on the same URDF copy, targets and
  q0; their q come back and are checked here like the others'.

A peer that is not installed (or, for placo and EmbodiK, no ``.venv-peers-cpp``) is skipped
and said so.

Each step is timed (target update, solve, integration); printed are the median over all steps
of all runs and the least mean of a run. The runs go in rounds: in each, every peer runs once,
each right after a run of dlsik's (itself after 0.3 s of untimed ones back to back with it), so that
every solver's runs are spread over the whole benchmark; the ratios printed and checked are
those of the medians, and the median of the per-round ratios is printed beside them, with its
range, as a measure of the noise. Errors and limit
violations are computed for all of them the same way, with dlsik's FK of the q each produced,
against the desired pose at the same sample time.
Targets: dlsik / pink and / mink <= 0.05, / placo <= 0.5 and / EmbodiK <= 0.1; no worse
tracking on the feasible line; 0 violations for dlsik. The checks are those ratios (time
ratios, lower is better).
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import xml.etree.ElementTree as ET
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import _subpeer  # noqa: E402
import dlsik  # noqa: E402
from _common import add_output_args, output_path, rounds  # noqa: E402
from dlsik.bench.arms import clean_urdf  # noqa: E402
from dlsik.bench.results import Results, versions  # noqa: E402

CPP_PEERS = ("placo", "embodik")
CPP_SCRIPT = Path(__file__).resolve().parent / "_servo_cpp.py"

DT = 1e-3
# the task gain of all three: the peers' FrameTask gain 1 reaches the next target in one step,
# which for CLIK (e_{k+1} = (1 - k dt) e_k) is k = 1 / dt
GAIN = 1.0 / DT
ARMS = {  # URDF inside its package, base, tip, a well-conditioned start inside the limits
    "iiwa14": ("rtbdata/xacro/kuka_description/kuka_lbr_iiwa/urdf/lbr_iiwa_14_r820.urdf", "base_link", "tool0",
               [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]),
    "panda": ("cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf", "panda_link0",
              "panda_link8", [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]),
}
LINES = {"feasible": (np.array([0.06, 0.05, -0.05]), 1.0), "fast": (np.array([0.25, -0.2, -0.15]), 0.25)}


def _urdf(rel: str, base: str, tip: str) -> Path | None:
    import site

    for d in site.getsitepackages():
        p = Path(d) / rel
        if p.is_file():
            return clean_urdf(p, base=base, tip=tip)
    return None


def _dlsik_run(robot: dlsik.Robot, q0: np.ndarray, poses: np.ndarray, twists: np.ndarray) -> np.ndarray:
    clik = dlsik.Clik(robot, gain=GAIN, tasks=[dlsik.tasks.Posture()])
    q = q0.copy()
    Q = np.empty((poses.shape[0], q0.size))
    dt = np.empty(poses.shape[0])
    step = clik.step
    clock = time.perf_counter
    for k in range(poses.shape[0]):
        Q[k] = q
        t = clock()
        q = q + DT * step(q, poses[k], twists[k]).dq
        dt[k] = clock() - t
    return Q, dt


def _pink_runner(urdf: Path, tip: str):  # type: ignore[no-untyped-def]
    import pinocchio as pin
    import pink
    from pink.limits import ConfigurationLimit, VelocityLimit

    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    limits = [ConfigurationLimit(model), VelocityLimit(model)]

    def run(q0: np.ndarray, poses: np.ndarray) -> np.ndarray:
        conf = pink.Configuration(model, data, q0.copy())
        frame = pink.FrameTask(tip, position_cost=1.0, orientation_cost=1.0)
        posture = pink.PostureTask(cost=1e-3)
        posture.set_target(q0.copy())
        Q = np.empty((poses.shape[0], q0.size))
        dt = np.empty(poses.shape[0])
        clock = time.perf_counter
        for k in range(poses.shape[0]):
            Q[k] = conf.q
            t = clock()
            nxt = poses[min(k + 1, poses.shape[0] - 1)]
            frame.set_target(pin.SE3(nxt[:3, :3], nxt[:3, 3]))
            v = pink.solve_ik(conf, [frame, posture], DT, solver="daqp", limits=limits, safety_break=False)
            conf.integrate_inplace(v, DT)
            dt[k] = clock() - t
        return Q, dt

    return run


def _mujoco_model(urdf: Path):  # type: ignore[no-untyped-def]
    import mujoco

    tree = ET.parse(urdf)
    root = tree.getroot()
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(ext, "compiler", boundmass="0.01", boundinertia="0.0001", fusestatic="false",
                  discardvisual="true", autolimits="true")
    return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))


def _mink_runner(urdf: Path, tip: str, robot: dlsik.Robot):  # type: ignore[no-untyped-def]
    import mink

    model = _mujoco_model(urdf)
    names = robot.joint_names
    limits = [mink.ConfigurationLimit(model),
              mink.VelocityLimit(model, {nm: v for nm, v in zip(names, robot.velocity_limits, strict=True)})]

    def run(q0: np.ndarray, poses: np.ndarray) -> np.ndarray:
        conf = mink.Configuration(model, q0.copy())
        frame = mink.FrameTask(tip, "body", position_cost=1.0, orientation_cost=1.0)
        posture = mink.PostureTask(model, cost=1e-3)
        posture.set_target(q0.copy())
        Q = np.empty((poses.shape[0], q0.size))
        dt = np.empty(poses.shape[0])
        clock = time.perf_counter
        for k in range(poses.shape[0]):
            Q[k] = conf.q
            t = clock()
            frame.set_target(mink.SE3.from_matrix(poses[min(k + 1, poses.shape[0] - 1)]))
            v = mink.solve_ik(conf, [frame, posture], DT, solver="daqp", limits=limits)
            conf.integrate_inplace(v, DT)
            dt[k] = clock() - t
        return Q, dt

    return run


def _report(robot: dlsik.Robot, Q: np.ndarray, poses: np.ndarray) -> tuple[float, float, int, int]:
    T = robot.fk(Q)
    pos = float(np.linalg.norm(T[:, :3, 3] - poses[:, :3, 3], axis=1).max())
    rot = float(dlsik.clik.recording.rotation_angles(T, poses).max())
    qv = int(np.sum((Q < robot.lower - 1e-9) | (Q > robot.upper + 1e-9)))
    dq = np.diff(Q, axis=0) / DT
    vv = int(np.sum(np.abs(dq) > robot.velocity_limits * (1 + 1e-9) + 1e-9))
    return pos, rot, qv, vv


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown cpu"


def _cpp_runner(peer: str, urdf: Path, tip: str, robot: dlsik.Robot):  # type: ignore[no-untyped-def]
    """A runner of ``peer`` in .venv-peers-cpp: one subprocess per (line, repeats) call."""

    def run(q0: np.ndarray, poses: np.ndarray, repeats: int) -> tuple[np.ndarray, list[np.ndarray], str]:
        out = _subpeer.run_script(CPP_SCRIPT, {"peer": peer, "urdf": str(urdf), "tip": tip,
                                               "joints": list(robot.joint_names), "q0": q0.tolist(),
                                               "poses": poses.tolist(), "dt": DT, "repeats": repeats})
        return np.array(out["q"]), [np.array(t) for t in out["times"]], f"{out['version']} (pin {out['pin']})"

    return run


def _runners(urdf: Path, tip: str, robot: dlsik.Robot, res: Results) -> dict:
    """{peer: runner or None (dlsik)} of the installed peers; the others are skipped, said so."""
    runners: dict = {"dlsik": None}
    for peer, make in (("pink", lambda: _pink_runner(urdf, tip)), ("mink", lambda: _mink_runner(urdf, tip, robot))):
        try:
            runners[peer] = make()
        except ImportError as e:
            if peer not in {s.split(":")[0] for s in res.skipped}:
                res.skip(f"{peer}: {e.name} not installed (the peers extra)")
    if _subpeer.venv_python() is None:
        for peer in CPP_PEERS:
            if peer not in {s.split(":")[0] for s in res.skipped}:
                res.skip(f"{peer}: no .venv-peers-cpp (make peers-venv)")
    else:
        for peer in CPP_PEERS:
            runners[peer] = _cpp_runner(peer, urdf, tip, robot)
    return runners


def _cpp_once(peer: str, run, q0: np.ndarray, poses: np.ndarray, res: Results):  # type: ignore[no-untyped-def]
    """One timed run of a C++ peer's subprocess: (q, step times, None); its version recorded."""
    Q, times, version = run(q0, poses, 1)
    res.figures.setdefault("cpp_versions", {})[peer] = version
    return Q, np.concatenate(times), None


def _line(robot: dlsik.Robot, runners: dict, q0: np.ndarray, poses: np.ndarray, twists: np.ndarray,
          repeats: int, res: Results) -> dict:
    """{peer: {median_us, mean_us, errors, violations, paired_ratio}} on one line, ``repeats``
    rounds. In each round every peer runs once, each right after a run of dlsik's, so that dlsik's
    runs are spread over the whole benchmark like the peers' (a burst of load or a slow phase of
    the host, a few seconds long on shared vCPUs, then decides no solver's figure alone):
    ``median_us`` is the median step over all of a solver's runs, ``mean_us`` the least mean of a
    run, and the ratios are those of the medians. ``paired_ratio`` (with its range) is the median
    over the rounds of the ratio of the two runs side by side, printed as a check of the noise."""
    mine_fn = lambda: _dlsik_run(robot, q0, poses, twists)  # noqa: E731
    mine_fn()  # warm-up (compilation, caches)
    peers = {}
    for peer, run in runners.items():
        if run is None:
            continue
        if peer in CPP_PEERS:
            peers[peer] = lambda p=peer, r=run: _cpp_once(p, r, q0, poses, res)
        else:
            run(q0, poses)  # warm-up
            peers[peer] = lambda r=run: (*r(q0, poses), None)
    got = rounds(mine_fn, peers, repeats, lambda peer, e: res.skip(f"{peer}: {e}"), (_subpeer.SubpeerError,))
    out = {}
    for peer, (Q, _) in [("dlsik", (got.q_mine, None)), *got.last.items()]:
        steps = got.mine if peer == "dlsik" else got.runs[peer]
        med, mean = float(np.median(np.concatenate(steps))) * 1e6, float(min(r.mean() for r in steps)) * 1e6
        pos, rot, qv, vv = _report(robot, Q, poses)
        out[peer] = {"median_us": med, "mean_us": mean, "max_pos_err_mm": pos * 1e3, "max_rot_err_rad": rot,
                     "position_violations": qv, "speed_violations": vv}
        if peer != "dlsik":
            out[peer]["paired_ratio"] = float(np.median(got.paired[peer]))
            out[peer]["paired_ratio_range"] = [min(got.paired[peer]), max(got.paired[peer])]
        print(f"  {peer:7s} median {med:7.2f} us/step, mean {mean:7.2f}  max error "
              f"{pos * 1e3:8.4f} mm {rot:9.2e} rad  violations: position {qv}, speed {vv}")
    for peer in out:
        if peer != "dlsik":
            lo, hi = out[peer]["paired_ratio_range"]
            print(f"  ratio dlsik/{peer}: median {out['dlsik']['median_us'] / out[peer]['median_us']:.3f}, mean "
                  f"{out['dlsik']['mean_us'] / out[peer]['mean_us']:.3f} (per round {out[peer]['paired_ratio']:.3f}, "
                  f"{lo:.3f} to {hi:.3f})")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repeat, one arm")
    add_output_args(ap)
    args = ap.parse_args()
    repeats = 1 if args.quick else 5
    res = Results("servo", args.quick, dists=("dlsik", "numba", "numpy", "pin", "pin-pink", "mink", "mujoco", "daqp",
                                              "rtb-data", "example-robot-data"))
    res.figures = {"dt": DT, "repeats": repeats, "rows": []}
    print(f"machine: {_cpu()}, {platform.machine()}, {os.cpu_count()} cpus, python {platform.python_version()}, "
          f"load {tuple(round(x, 2) for x in os.getloadavg())}")
    print("versions: " + ", ".join(f"{d} {v}" for d, v in versions(*res.dists).items()))
    for name, (rel, base, tip, q0) in list(ARMS.items())[: 1 if args.quick else None]:
        urdf = _urdf(rel, base, tip)
        if urdf is None:
            res.skip(f"{name}: URDF not installed")
            continue
        robot = dlsik.Robot.from_urdf(urdf, tip=tip, base=base)
        q0 = np.asarray(q0, dtype=np.float64)
        runners = _runners(urdf, tip, robot, res)
        for line, (dp, duration) in LINES.items():
            T0 = robot.fk(q0)
            T1 = T0.copy()
            T1[:3, 3] += dp
            traj = dlsik.Trajectory.line(T0, T1, duration=duration)
            poses, twists = traj.sample(traj.times(DT))
            N = poses.shape[0]
            label = f"{np.linalg.norm(dp) * 100:.0f} cm in {duration:g} s"
            print(f"\n{name}, {line} line ({label}, {N} steps)")
            peers = _line(robot, runners, q0, poses, twists, repeats, res)
            res.figures["rows"].append({"arm": name, "line": line, "what": label, "steps": N, "peers": peers})
            for peer, row in peers.items():
                if peer != "dlsik" and "dlsik" in peers:
                    res.check(f"{name}.{line}.over_{peer}", peers["dlsik"]["median_us"] / row["median_us"],
                              better="lower", unit="time ratio", peer=peer,
                              what=f"{name}, {line} line: Clik.step with limits + Posture / {peer}'s step, medians "
                                   "over the rounds' runs")
            if "dlsik" in peers:
                d = peers["dlsik"]
                res.check(f"{name}.{line}.dlsik_violations", d["position_violations"] + d["speed_violations"],
                          better="lower", unit="steps", what=f"{name}, {line} line: dlsik's limit violations (0)")
    print(f"\nload after: {tuple(round(x, 2) for x in os.getloadavg())}")
    res.write(output_path(args, "servo"))


if __name__ == "__main__":
    main()
