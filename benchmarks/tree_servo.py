"""The servo step of a kinematic tree, both hands at once: dlsik against pink, mink, placo and EmbodiK.

Usage: ``python benchmarks/tree_servo.py [--quick] [--json PATH | --no-json]``

Robots: the dual-arm test URDF (tests/data/dual_panda.urdf: two Panda arms on a 2-joint torso,
16 joints; hands ``left_panda_hand_tcp``, ``right_panda_hand_tcp``) and, with
example-robot-data, Baxter (baxter_description: both arms, 14 joints; hands ``left_gripper``,
``right_gripper``, from the middle of the joint ranges); with rtb-data, the Frankie mobile
manipulator (a Panda on a base that turns and drives: 9 joints with the base's, one hand). The joints on neither hand's path (a
head, grippers' fingers) are made fixed, and visual and collision elements removed, in the copy
of the URDF the peers read. Task: both hands track straight lines at once, position and orientation, with a posture task towards the start configuration, the
URDF's position and velocity limits, dt = 1 ms:

- dlsik: ``Clik(tree, gain=1/dt, tasks=[Posture()])``: the two hands' stacked frame tasks
  (12 rows) as the main task, damped on their smallest singular value, limits by SNS, the
  posture in the null space (docs/trees.md); then q += dt dq. Gain 1/dt is the peers'
  one-step gain (FrameTask gain 1).
- pink: two ``FrameTask(cost 1, 1)`` + ``PostureTask(cost 1e-3)``, ``ConfigurationLimit`` +
  ``VelocityLimit``, ``solve_ik(..., solver="daqp")``, ``integrate_inplace``;
- mink: the same on ``mink.Configuration`` of the MuJoCo model compiled from the URDF;
- placo and EmbodiK (they pin Pinocchio 3.8: run in ``.venv-peers-cpp`` or ``DLSIK_PEERS_VENV``
  as subprocesses of this run, ``benchmarks/_servo_cpp.py`` and ``_cpp_common.py``, on the
  same URDF copy, start, lines and limits): placo's ``KinematicsSolver`` with two soft
  ``FrameTask``s (weights 1, 1) + a soft ``JointsTask`` (1e-3), joint and velocity limits;
  EmbodiK's ``KinematicsSolver`` with both frame tasks at priority 0 (weight 1/dt) and the
  posture at priority 1, position and velocity limits, then q += dt dq.

Each step is timed (target update, solve, integration); printed are the median over all steps
of all repeats and the least mean of a run, and the ratios dlsik / peer. Tracking errors
(both hands, max over the run, from dlsik's FK of the q each produced) and limit violations
are computed the same way for all. The lines: "feasible" (6 cm in 1 s per hand) and "fast"
(25 cm in 0.25 s: the speed limits bind). Target (issue 18): dlsik / pink and / mink <= 0.1
(0.05 next). The machine's load average is printed at the start and the end.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import _subpeer  # noqa: E402
import dlsik  # noqa: E402
from _common import add_output_args, output_path, spin  # noqa: E402
from dlsik.bench.results import Results  # noqa: E402

DUAL = Path(__file__).resolve().parents[1] / "tests" / "data" / "dual_panda.urdf"
TIPS = ("left_panda_hand_tcp", "right_panda_hand_tcp")
BAXTER = ("baxter_description/urdf/baxter.urdf", ("left_gripper", "right_gripper"))
FRANKIE = ("qut_frankie_description/robots/frankie_arm.urdf.xacro", "panda_link8")
CPP_PEERS = ("placo", "embodik")
CPP_SCRIPT = Path(__file__).resolve().parent / "_servo_cpp.py"
DT = 1e-3
GAIN = 1.0 / DT
ARM0 = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]
LINES = {  # per hand: offset [m] (the right hand mirrored in y), duration [s]
    "feasible": (np.array([0.06, 0.05, -0.05]), 1.0),
    "fast": (np.array([0.25, 0.2, -0.15]), 0.25),
}


def _peer_urdf(path: Path, robot: dlsik.Robot) -> Path:
    """The URDF with the joints on neither hand's path made fixed (what dlsik's tree holds) and
    no visual or collision elements (no meshes to find)."""
    tree = ET.parse(path)
    root = tree.getroot()
    for j in root.iter("joint"):
        if j.get("type") != "fixed" and j.get("name") not in robot.joint_names:
            j.set("type", "fixed")
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    out = Path(tempfile.mkdtemp(prefix="dlsik-tree-servo-")) / path.name
    tree.write(out)
    return out


def _cases() -> list[tuple[str, dlsik.Robot, np.ndarray, Path]]:
    """(name, tree, q0, URDF) of the robots measured: the dual Panda, Baxter where it installs."""
    robot = dlsik.Robot.from_urdf(DUAL, tip=TIPS)
    cases = [("dual_panda", robot, np.clip(np.array([0.0, 0.0, *ARM0, *ARM0]), robot.lower, robot.upper), DUAL)]
    from dlsik.bench.data import erd_robots

    erd = erd_robots()
    if erd is not None and (erd / BAXTER[0]).is_file():
        baxter = dlsik.Robot.from_urdf(erd / BAXTER[0], tip=BAXTER[1])
        cases.append(("baxter", baxter, baxter.mid_configuration(), erd / BAXTER[0]))
    else:
        print("  baxter: skipped (example-robot-data not installed)")
    frankie = _frankie()
    if frankie is not None:
        cases.append(frankie)
    else:
        print("  frankie: skipped (rtb-data not installed)")
    return cases


def _frankie() -> tuple[str, dlsik.Robot, np.ndarray, Path] | None:
    """The Frankie mobile manipulator of rtb-data (a Panda on a base that turns and drives: 9 joints,
    one hand), from its xacro; the peers read the expanded URDF."""
    from dlsik.bench.data import rtbdata_xacro
    from dlsik.model.xacro import expand_xacro

    root = rtbdata_xacro()
    xacro = None if root is None else root / FRANKIE[0]
    if xacro is None or not xacro.is_file():
        return None
    robot = dlsik.Robot.from_xacro(xacro, tip=FRANKIE[1])
    urdf = Path(tempfile.mkdtemp(prefix="dlsik-frankie-")) / "frankie.urdf"
    urdf.write_text(expand_xacro(xacro), encoding="utf-8")
    q0 = np.clip(np.array([0.0, 0.0, *ARM0]), robot.lower, robot.upper)
    return "frankie", robot, q0, urdf


def _targets(robot: dlsik.Robot, q0: np.ndarray, line: str) -> tuple[np.ndarray, np.ndarray]:
    """Desired poses (N, k, 4, 4) and twists (N, k, 6) of the k hands (the second mirrored in y)."""
    offset, duration = LINES[line]
    T0 = robot.fk(q0).reshape(-1, 4, 4)
    poses, twists = [], []
    for i in range(T0.shape[0]):
        goal = T0[i].copy()
        goal[:3, 3] += offset * np.array([1.0, 1.0 if i % 2 == 0 else -1.0, 1.0])
        traj = dlsik.Trajectory.line(T0[i], goal, duration)
        P, V = traj.sample(traj.times(DT))
        poses.append(P)
        twists.append(V)
    return np.ascontiguousarray(np.stack(poses, 1)), np.ascontiguousarray(np.stack(twists, 1))


def _dlsik_run(robot: dlsik.Robot, q0: np.ndarray, poses: np.ndarray, twists: np.ndarray):  # type: ignore[no-untyped-def]
    clik = dlsik.Clik(robot, gain=GAIN, tasks=[dlsik.tasks.Posture()])
    if len(robot.tips) == 1:  # a chain's step takes one pose and one twist
        poses, twists = poses[:, 0], twists[:, 0]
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


def _pink_runner(urdf: Path, robot: dlsik.Robot):  # type: ignore[no-untyped-def]
    import pinocchio as pin
    import pink
    from pink.limits import ConfigurationLimit, VelocityLimit

    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    limits = [ConfigurationLimit(model), VelocityLimit(model)]
    names = list(model.names)[1:]
    perm = np.array([names.index(j) for j in robot.joint_names])  # pink q[perm] = dlsik q

    def run(q0: np.ndarray, poses: np.ndarray):  # type: ignore[no-untyped-def]
        qp = np.empty(model.nq)
        qp[perm] = q0
        conf = pink.Configuration(model, data, qp)
        frames = [pink.FrameTask(t, position_cost=1.0, orientation_cost=1.0) for t in robot.tips]
        posture = pink.PostureTask(cost=1e-3)
        posture.set_target(qp.copy())
        Q = np.empty((poses.shape[0], q0.size))
        dt = np.empty(poses.shape[0])
        clock = time.perf_counter
        for k in range(poses.shape[0]):
            Q[k] = conf.q[perm]
            t = clock()
            nxt = poses[min(k + 1, poses.shape[0] - 1)]
            for i, f in enumerate(frames):
                f.set_target(pin.SE3(nxt[i, :3, :3], nxt[i, :3, 3]))
            v = pink.solve_ik(conf, [*frames, posture], DT, solver="daqp", limits=limits, safety_break=False)
            conf.integrate_inplace(v, DT)
            dt[k] = clock() - t
        return Q, dt

    return run


def _mink_runner(urdf: Path, robot: dlsik.Robot):  # type: ignore[no-untyped-def]
    import mink
    import mujoco

    tree = ET.parse(urdf)
    root = tree.getroot()
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(ext, "compiler", boundmass="0.01", boundinertia="0.0001", fusestatic="false",
                  discardvisual="true", autolimits="true")
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    names = [model.joint(i).name for i in range(model.njnt)]
    perm = np.array([model.jnt_qposadr[names.index(j)] for j in robot.joint_names])
    limits = [mink.ConfigurationLimit(model),
              mink.VelocityLimit(model, {nm: v for nm, v in zip(robot.joint_names, robot.velocity_limits, strict=True)})]

    def run(q0: np.ndarray, poses: np.ndarray):  # type: ignore[no-untyped-def]
        qm = np.zeros(model.nq)
        qm[perm] = q0
        conf = mink.Configuration(model, qm)
        frames = [mink.FrameTask(t, "body", position_cost=1.0, orientation_cost=1.0) for t in robot.tips]
        posture = mink.PostureTask(model, cost=1e-3)
        posture.set_target(qm.copy())
        Q = np.empty((poses.shape[0], q0.size))
        dt = np.empty(poses.shape[0])
        clock = time.perf_counter
        for k in range(poses.shape[0]):
            Q[k] = conf.q[perm]
            t = clock()
            nxt = poses[min(k + 1, poses.shape[0] - 1)]
            for i, f in enumerate(frames):
                f.set_target(mink.SE3.from_matrix(nxt[i]))
            v = mink.solve_ik(conf, [*frames, posture], DT, solver="daqp", limits=limits)
            conf.integrate_inplace(v, DT)
            dt[k] = clock() - t
        return Q, dt

    return run


def _cpp_runner(peer: str, urdf: Path, robot: dlsik.Robot):  # type: ignore[no-untyped-def]
    """A runner of ``peer`` in .venv-peers-cpp (one subprocess per line, all its repeats):
    ``run(q0, poses (N, 2, 4, 4), repeats) -> (Q of the last repeat, [step times of each repeat], version)``."""

    def run(q0: np.ndarray, poses: np.ndarray, repeats: int) -> tuple[np.ndarray, list[np.ndarray], str]:
        out = _subpeer.run_script(CPP_SCRIPT, {"peer": peer, "urdf": str(urdf), "tips": list(robot.tips),
                                               "joints": list(robot.joint_names), "q0": q0.tolist(),
                                               "poses": poses.tolist(), "dt": DT, "repeats": repeats})
        return np.array(out["q"]), [np.array(t) for t in out["times"]], f"{out['version']} (pin {out['pin']})"

    return run


def _timed(fn, repeats: int):  # type: ignore[no-untyped-def]
    """(median step, least mean step) [us] over ``repeats`` runs, and the q of the last run."""
    steps, means, Q = [], [], None
    for _ in range(repeats):
        Q, dt = fn()
        steps.append(dt)
        means.append(dt.mean())
    return float(np.median(np.concatenate(steps))) * 1e6, float(min(means)) * 1e6, Q


def _report(robot: dlsik.Robot, Q: np.ndarray, poses: np.ndarray) -> tuple[float, float, int, int]:
    """Max position error [m] and rotation error [rad] over both hands, position and speed
    violations (samples x joints)."""
    T = robot.fk(Q).reshape(poses.shape)  # (N, k, 4, 4)
    pos = float(np.linalg.norm(T[..., :3, 3] - poses[..., :3, 3], axis=-1).max())
    rot = max(float(dlsik.clik.recording.rotation_angles(np.ascontiguousarray(T[:, i]),
                                                          np.ascontiguousarray(poses[:, i])).max())
              for i in range(poses.shape[1]))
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repeat, the feasible line only")
    add_output_args(ap)
    args = ap.parse_args()
    repeats = 1 if args.quick else 5
    res = Results("tree_servo", quick=args.quick, dists=("dlsik", "numpy", "numba", "pin", "pin-pink", "mink", "mujoco",
                                                         "daqp", "example-robot-data"))
    print(f"dlsik {dlsik.__version__}, {_cpu()}, load average {os.getloadavg()[0]:.2f} at the start")
    for case, robot, q0, path in _cases():
        _run_case(case, robot, q0, path, args, repeats, res)
    print(f"\nload average {os.getloadavg()[0]:.2f} at the end")
    res.write(output_path(args, "tree_servo"))


def _run_case(case: str, robot: dlsik.Robot, q0: np.ndarray, path: Path, args, repeats: int,  # type: ignore[no-untyped-def]
              res: Results) -> None:
    """Both lines on one robot, dlsik and the peers in the same run; the dual Panda's figures keep
    their names (``feasible``, ``fast``), the others' are prefixed with the robot's."""
    urdf = _peer_urdf(path, robot)
    runners: dict = {"dlsik": None}
    for peer, make in (("pink", lambda: _pink_runner(urdf, robot)), ("mink", lambda: _mink_runner(urdf, robot))):
        try:
            runners[peer] = make()
        except ImportError as e:
            res.skip(f"{peer}: {e.name} not installed (the peers extra)")
            print(f"  {peer}: skipped ({e.name} not installed)")
    if _subpeer.venv_python() is None:
        for peer in CPP_PEERS:
            if peer not in {s.split(":")[0] for s in res.skipped}:
                res.skip(f"{peer}: no .venv-peers-cpp (make peers-venv) and no DLSIK_PEERS_VENV")
    else:
        for peer in CPP_PEERS:
            runners[peer] = _cpp_runner(peer, urdf, robot)
    lines = ["feasible"] if args.quick else list(LINES)
    prefix = "" if case == "dual_panda" else f"{case}."
    for line in lines:
        poses, twists = _targets(robot, q0, line)
        print(f"\n{robot.name} ({robot.dof} joints, tips {', '.join(robot.tips)}), line {line!r} ({poses.shape[0]} "
              f"steps), load average {os.getloadavg()[0]:.2f}")
        out = {}
        for peer, run in runners.items():
            if peer in CPP_PEERS:
                try:
                    Q, runs, version = run(q0, poses, repeats)
                except _subpeer.SubpeerError as e:
                    res.skip(f"{peer} ({robot.name}): {e}")
                    print(f"  {peer}: skipped ({str(e)[:300]})")
                    continue
                res.figures.setdefault("cpp_versions", {})[peer] = version
                med = float(np.median(np.concatenate(runs))) * 1e6
                mean = float(min(r.mean() for r in runs)) * 1e6
            else:
                fn = (lambda: _dlsik_run(robot, q0, poses, twists)) if run is None else (lambda r=run: r(q0, poses))
                fn()  # warm-up (compilation, caches)
                spin(fn)  # untimed runs back to back with the timed ones: a loop just after a wait
                med, mean, Q = _timed(fn, repeats)  # (the last peer's subprocess) starts cold
            pos, rot, qv, vv = _report(robot, Q, poses)
            out[peer] = {"median_us": med, "mean_us": mean, "max_pos_err_mm": pos * 1e3, "max_rot_err_rad": rot,
                         "position_violations": qv, "speed_violations": vv}
            print(f"  {peer:7s} median {med:8.2f} us/step, mean {mean:8.2f}  max error {pos * 1e3:8.4f} mm "
                  f"{rot:9.2e} rad  violations: position {qv}, speed {vv}")
        for peer in out:
            if peer != "dlsik":
                r_med = out["dlsik"]["median_us"] / out[peer]["median_us"]
                r_mean = out["dlsik"]["mean_us"] / out[peer]["mean_us"]
                out[peer]["ratio_median"], out[peer]["ratio_mean"] = r_med, r_mean
                target = " (target <= 0.1)" if peer in ("pink", "mink") else ""
                print(f"  ratio dlsik/{peer}: median {r_med:.3f}, mean {r_mean:.3f}{target}")
                res.check(f"{prefix}{line}.{peer}.ratio_median", r_med, better="lower", unit="time ratio",
                          what=f"dlsik / {peer} median step on {robot.name}, two hands + posture + limits, "
                               f"line {line}", peer=peer)
        if "dlsik" in out:
            d = out["dlsik"]
            res.check(f"{prefix}{line}.dlsik_violations", d["position_violations"] + d["speed_violations"],
                      better="lower", unit="steps", what=f"{robot.name}, line {line}: dlsik's limit violations (0)")
        res.figures[prefix + line] = out


if __name__ == "__main__":
    main()
