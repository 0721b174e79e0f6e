"""Collision avoidance in the servo step: dlsik against mink, pink, placo and EmbodiK on the same shapes.

Usage: ``python benchmarks/collision.py [--quick] [--json PATH | --no-json]``

The Panda and the UR5 of example-robot-data (their URDFs, collision meshes included), read by
``dlsik.Robot.from_urdf``: each collision mesh becomes dlsik's enclosing capsules
(``robot.collision``). Each arm tracks a line that passes through a 5 cm ball above a table
plane, dt = 1 ms, with self-collision on, the URDF's position and velocity limits, the tip
frame (position and orientation) and a posture task towards the start:

- dlsik: ``Clik(robot, gain=1/dt, tasks=[Posture()], collision=Collision(scene, min_distance=1 cm,
  influence=10 cm))``, and the same step without ``collision`` (the issue's <= 3x);
- mink: the MJCF written here from ``robot.collision`` (the chain compiled by MuJoCo from the
  kinematics-only URDF, each capsule, ball and box a geom of its link's body, the ball and the
  table plane geoms of the world), ``FrameTask`` + ``PostureTask``, ``ConfigurationLimit``,
  ``VelocityLimit`` and ``CollisionAvoidanceLimit`` on dlsik's pairs (min 1 cm, detection 10 cm),
  ``solve_ik(..., solver="daqp")``;
- pink: the same shapes as a Pinocchio ``GeometryModel`` (coal capsules, spheres, boxes, the table
  a coal ``Halfspace``), dlsik's shape pairs, ``SelfCollisionBarrier`` over all of them
  (d_min 1 cm, gain 1/dt: its continuous-time dh/dt >= -gain h is dlsik's damper with xi = 1) with ``ConfigurationLimit`` + ``VelocityLimit``, daqp;
- placo and EmbodiK, in ``.venv-peers-cpp`` (they pin Pinocchio 3.8; ``make peers-venv``) as
  subprocesses of this run (``benchmarks/_collision_cpp.py``): a URDF written here with the same
  shapes as ``<collision>`` elements and the obstacles as links fixed to the base (URDF has no
  capsule and no plane: placo's cylinders are replaced by coal capsules after loading; EmbodiK's
  capsule is a cylinder and two balls, their union; the table is a 4 m x 4 m x 0.2 m box whose
  top is the plane), the same pairs;
- ``pinocchio.computeDistances`` once per configuration on the URDF's own meshes and the ball.

Printed per arm and peer: the median time per step, dlsik's ratio to it (issue target <= 0.1x,
aim 0.05x; the runs in rounds, each peer's right after one of dlsik's: see ``_arm``), the smallest distance over the run by dlsik's model (the same shapes for every
peer), the samples below min_distance - 1e-5 m, the largest tracking error on the first quarter
of the line (free of the ball) and over the whole line, and the samples outside the position
and velocity limits. A peer not installed is skipped and said so.
"""

from __future__ import annotations

import argparse
import os
import platform
import site
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import _subpeer  # noqa: E402
import dlsik  # noqa: E402
from _common import add_output_args, output_path, rounds  # noqa: E402
from dlsik.bench.arms import clean_urdf  # noqa: E402
from dlsik.bench.results import Results, versions  # noqa: E402
from dlsik.geometry import Box, Capsule, Plane, Sphere  # noqa: E402
from dlsik.geometry.shapes import Shape, shape_from_row  # noqa: E402

DT = 1e-3
GAIN = 1.0 / DT
MIN_DISTANCE = 0.01
INFLUENCE = 0.1
TOL = 1e-5
CPP_PEERS = ("placo", "embodik")
CPP_SCRIPT = Path(__file__).resolve().parent / "_collision_cpp.py"
SHARE = "cmeel.prefix/share"
# each URDF's SRDF (beside it, as MoveIt users load them) removes the pairs it disables: with the
# fitted mesh model, the Panda's link 5 and link 7 stay 4 to 5 mm apart whatever q (its SRDF
# disables them), so without it every start would lie inside min_distance
SRDF = {"panda": "example-robot-data/robots/panda_description/srdf/panda.srdf",
        "ur5": "example-robot-data/robots/ur_description/srdf/ur5.srdf"}
ARMS = {  # URDF under SHARE, base, tip, start, line [m], duration [s], table height [m]
    "panda": ("example-robot-data/robots/panda_description/urdf/panda.urdf", "panda_link0", "panda_hand",
              [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8], [0.3, 0.0, 0.0], 1.0, 0.0),
    "ur5": ("example-robot-data/robots/ur_description/urdf/ur5_robot.urdf", "base_link", "tool0",
            [0.0, -1.2, 1.5, -1.9, -1.57, 0.0], [0.0, 0.3, 0.0], 1.0, -0.1),
}


# --- the arm, its shapes and pairs --------------------------------------------------------

class Arm:
    """One arm: dlsik's robot, the chain-only URDF, the shapes in their chain links' frames, the pairs."""

    def __init__(self, name: str, rel: str, base: str, tip: str, q0: list[float], line: list[float],
                 table: float) -> None:
        self.name, self.base, self.tip = name, base, tip
        self.source, self.share = _find(rel)
        self.robot = dlsik.Robot.from_urdf(self.source, base=base, tip=tip, srdf=self.share / SRDF[name])
        self.urdf = clean_urdf(self.source, base=base, tip=tip)
        self.q0 = np.asarray(q0, dtype=np.float64)
        self.line = np.asarray(line, dtype=np.float64)
        p = self.robot.fk(self.q0)[:3, 3]
        self.ball = Sphere(p + 0.5 * self.line + np.array([0.0, 0.0, 0.02]), 0.05)
        self.table = table
        self.scene = dlsik.Scene({"ball": self.ball, "table": Plane([0.0, 0.0, table], [0.0, 0.0, 1.0])})
        self.links = self._chain_links()
        self.shapes = self._shapes()  # [(geom name, dlsik link, chain link, shape in the chain link's frame)]
        self.pairs, self.shape_pairs = self._pairs()

    def _chain_links(self) -> list[str]:
        """Body k's frame: the base link (k = 0), then the child link of each joint of the chain."""
        root = ET.parse(self.urdf).getroot()
        child = {j.get("name"): j.find("child").get("link") for j in root.findall("joint")}  # type: ignore[union-attr]
        return [self.base] + [child[j] for j in self.robot.joint_names]

    def _shapes(self) -> list[tuple[str, str, str, Shape]]:
        model = self.robot.collision
        fix = self.robot._frame_fix  # the body frames of the model -> robot.frames (see dlsik.view._collision)
        out, count = [], {}
        for s in range(model.shapes.kinds.shape[0]):
            body = int(model.shapes.body[s])
            link = model.links[int(model.shape_link[s])].link
            offset = np.linalg.inv(self.robot.base) if body == 0 else np.linalg.inv(fix[body - 1])
            shape = shape_from_row(int(model.shapes.kinds[s]), model.shapes.local[s]).placed(offset)
            i = count[link] = count.get(link, -1) + 1
            out.append((f"{link}_{i}", link, self.links[body], shape))
        return out

    def _pairs(self) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
        """dlsik's checked pairs (names) and the shape pairs behind them (geometry names)."""
        model = self.robot.collision
        names = list(model.self_pairs)
        for lc in model.links:
            if lc.shapes and lc.body > 0:
                names += [(lc.link, "ball"), (lc.link, "table")]
        geoms: dict[str, list[str]] = {}
        for g, link, _, _ in self.shapes:
            geoms.setdefault(link, []).append(g)
        geoms["ball"], geoms["table"] = ["ball"], ["table"]
        return names, [(x, y) for a, b in names for x in geoms[a] for y in geoms[b]]

    def checked(self, Q: np.ndarray) -> np.ndarray:
        """The smallest distance (N,) [m] of dlsik's checked pairs at each q of Q (N, n)."""
        d = self.robot.distances(Q, self.scene)
        keep = [i for i, p in enumerate(d.pairs) if p in set(self.pairs)]
        return d.distance[:, keep].min(axis=1)


def _find(rel: str) -> tuple[Path, Path]:
    for d in site.getsitepackages():
        p = Path(d) / SHARE / rel
        if p.is_file():
            return p, Path(d) / SHARE
    raise FileNotFoundError(rel)


def _capsule_pose(c: Capsule) -> np.ndarray:
    """The pose (4, 4) whose z axis runs along the capsule's segment, at its middle."""
    T = np.eye(4)
    d = c.b - c.a
    L = float(np.linalg.norm(d))
    T[:3, 3] = 0.5 * (c.a + c.b)
    if L > 1e-12:
        z = d / L
        x = np.cross(z, [0.0, 0.0, 1.0]) if abs(z[2]) < 0.9 else np.cross(z, [1.0, 0.0, 0.0])
        x /= np.linalg.norm(x)
        T[:3, 0], T[:3, 1], T[:3, 2] = x, np.cross(z, x), z
    return T


def _quat_wxyz(R: np.ndarray) -> list[float]:
    return dlsik.spatial.quat_from_matrix(R).tolist()


# --- the runs -----------------------------------------------------------------------------

def _poses(arm: Arm, duration: float) -> tuple[np.ndarray, np.ndarray]:
    T0 = arm.robot.fk(arm.q0)
    T1 = T0.copy()
    T1[:3, 3] += arm.line
    traj = dlsik.Trajectory.line(T0, T1, duration=duration)
    return traj.sample(traj.times(DT))


def _dlsik_runner(arm: Arm, collision: bool):  # type: ignore[no-untyped-def]
    col = dlsik.Collision(arm.scene, min_distance=MIN_DISTANCE, influence=INFLUENCE) if collision else None
    clik = dlsik.Clik(arm.robot, gain=GAIN, tasks=[dlsik.tasks.Posture()], collision=col)

    def run(q0: np.ndarray, poses: np.ndarray, twists: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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

    return run


def write_mjcf(arm: Arm, folder: Path) -> Path:
    """The MJCF of the arm with dlsik's collision shapes as geoms and the ball and the table."""
    import mujoco

    root = ET.parse(arm.urdf).getroot()
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(ext, "compiler", boundmass="0.01", boundinertia="0.0001", fusestatic="false",
                  discardvisual="true", autolimits="true")
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    bodies = {b.name: b for b in spec.bodies}
    for g, _, link, shape in arm.shapes:
        body = bodies.get(link, spec.worldbody)
        if isinstance(shape, Capsule):
            body.add_geom(name=g, type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[shape.radius, 0, 0],
                          fromto=np.concatenate([shape.a, shape.b]))
        elif isinstance(shape, Sphere):
            body.add_geom(name=g, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[shape.radius, 0, 0], pos=shape.center)
        else:
            body.add_geom(name=g, type=mujoco.mjtGeom.mjGEOM_BOX, size=0.5 * shape.size, pos=shape.pose[:3, 3],
                          quat=_quat_wxyz(shape.pose[:3, :3]))
    spec.worldbody.add_geom(name="ball", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[arm.ball.radius, 0, 0],
                            pos=arm.ball.center)
    spec.worldbody.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2.0, 2.0, 0.01],
                            pos=[0.0, 0.0, arm.table])
    for geom in spec.geoms:  # every geom may collide (mink filters pairs by contype/conaffinity)
        geom.contype, geom.conaffinity = 1, 1
    path = folder / f"{arm.name}_collision.xml"
    spec.compile()
    path.write_text(spec.to_xml(), encoding="utf-8")
    return path


def _mink_runner(arm: Arm, folder: Path):  # type: ignore[no-untyped-def]
    import mink
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(write_mjcf(arm, folder)))
    groups: dict[str, list[str]] = {}
    for g, link, _, _ in arm.shapes:
        groups.setdefault(link, []).append(g)
    groups["ball"], groups["table"] = ["ball"], ["table"]
    pairs = [(groups[a], groups[b]) for a, b in arm.pairs]
    names = arm.robot.joint_names
    limits = [mink.ConfigurationLimit(model),
              mink.VelocityLimit(model, {nm: v for nm, v in zip(names, arm.robot.velocity_limits, strict=True)}),
              mink.CollisionAvoidanceLimit(model, pairs, minimum_distance_from_collisions=MIN_DISTANCE,
                                           collision_detection_distance=INFLUENCE)]

    def run(q0: np.ndarray, poses: np.ndarray, twists: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        conf = mink.Configuration(model, q0.copy())
        frame = mink.FrameTask(arm.tip, "body", position_cost=1.0, orientation_cost=1.0)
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


def _coal(shape: Shape):  # type: ignore[no-untyped-def]
    import coal

    if isinstance(shape, Capsule):
        # coal.Capsule(radius, lz): lz the segment's whole length (its halfLength is lz / 2)
        return coal.Capsule(shape.radius, float(np.linalg.norm(shape.b - shape.a))), _capsule_pose(shape)
    if isinstance(shape, Sphere):
        T = np.eye(4)
        T[:3, 3] = shape.center
        return coal.Sphere(shape.radius), T
    return coal.Box(*shape.size), np.array(shape.pose)


def _pink_runner(arm: Arm):  # type: ignore[no-untyped-def]
    import coal
    import pinocchio as pin
    import pink
    from pink.barriers import SelfCollisionBarrier
    from pink.limits import ConfigurationLimit, VelocityLimit

    model = pin.buildModelFromUrdf(str(arm.urdf))
    data = model.createData()
    geom = pin.GeometryModel()
    ids = {}
    for g, _, link, shape in arm.shapes:
        fid = model.getFrameId(link)
        frame = model.frames[fid]
        obj, T = _coal(shape)
        placement = frame.placement * pin.SE3(T[:3, :3], T[:3, 3])
        ids[g] = geom.addGeometryObject(pin.GeometryObject(g, frame.parentJoint, fid, placement, obj))
    ball = pin.SE3(np.eye(3), arm.ball.center)
    ids["ball"] = geom.addGeometryObject(pin.GeometryObject("ball", 0, 0, ball, coal.Sphere(arm.ball.radius)))
    ids["table"] = geom.addGeometryObject(pin.GeometryObject("table", 0, 0, pin.SE3.Identity(),
                                                             coal.Halfspace(np.array([0.0, 0.0, 1.0]), arm.table)))
    for x, y in arm.shape_pairs:
        geom.addCollisionPair(pin.CollisionPair(ids[x], ids[y]))
    limits = [ConfigurationLimit(model), VelocityLimit(model)]

    def run(q0: np.ndarray, poses: np.ndarray, twists: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        gdata = geom.createData()
        conf = pink.Configuration(model, data, q0.copy(), collision_model=geom, collision_data=gdata)
        frame = pink.FrameTask(arm.tip, position_cost=1.0, orientation_cost=1.0)
        posture = pink.PostureTask(cost=1e-3)
        posture.set_target(q0.copy())
        # pink's barrier is continuous-time (dh/dt >= -gain h): gain 1/dt is dlsik's xi = 1 per sample
        barrier = SelfCollisionBarrier(n_collision_pairs=len(arm.shape_pairs), gain=GAIN,
                                       safe_displacement_gain=1.0, d_min=MIN_DISTANCE)
        Q = np.empty((poses.shape[0], q0.size))
        dt = np.empty(poses.shape[0])
        clock = time.perf_counter
        for k in range(poses.shape[0]):
            Q[k] = conf.q
            t = clock()
            nxt = poses[min(k + 1, poses.shape[0] - 1)]
            frame.set_target(pin.SE3(nxt[:3, :3], nxt[:3, 3]))
            v = pink.solve_ik(conf, [frame, posture], DT, solver="daqp", limits=limits, barriers=[barrier],
                              safety_break=False)
            conf.integrate_inplace(v, DT)
            dt[k] = clock() - t
        return Q, dt

    return run


def write_urdf(arm: Arm, folder: Path, *, union: bool) -> tuple[Path, dict[str, list[float]], list[tuple[str, str]]]:
    """The chain's URDF with the shapes as ``<collision>`` elements and the obstacles as links fixed
    to the base: (path, {cylinder geometry name: [radius, length]} standing for capsules,
    geometry pairs). ``union``: a capsule as a cylinder and two balls instead (EmbodiK)."""
    tree = ET.parse(arm.urdf)
    root = tree.getroot()
    links = {el.get("name"): el for el in root.findall("link")}
    count: dict[str, int] = {}
    capsules: dict[str, list[float]] = {}
    parts: dict[str, list[str]] = {}

    def element(link: str, T: np.ndarray, kind: str, **attrs: str) -> str:
        el = links[link]
        col = ET.SubElement(el, "collision")
        rpy = _rpy(T[:3, :3])
        ET.SubElement(col, "origin", xyz=" ".join(f"{v:.12g}" for v in T[:3, 3]),
                      rpy=" ".join(f"{v:.12g}" for v in rpy))
        ET.SubElement(ET.SubElement(col, "geometry"), kind, **attrs)
        i = count[link] = count.get(link, -1) + 1
        return f"{link}_{i}"

    for g, _, link, shape in arm.shapes:
        if isinstance(shape, Capsule):
            T = _capsule_pose(shape)
            L = float(np.linalg.norm(shape.b - shape.a))
            names = [element(link, T, "cylinder", radius=f"{shape.radius:.12g}", length=f"{max(L, 1e-9):.12g}")]
            if union:
                for end in (shape.a, shape.b):
                    E = np.eye(4)
                    E[:3, 3] = end
                    names.append(element(link, E, "sphere", radius=f"{shape.radius:.12g}"))
            else:
                capsules[names[0]] = [shape.radius, L]
        elif isinstance(shape, Sphere):
            E = np.eye(4)
            E[:3, 3] = shape.center
            names = [element(link, E, "sphere", radius=f"{shape.radius:.12g}")]
        else:
            names = [element(link, np.array(shape.pose), "box", size=" ".join(f"{v:.12g}" for v in shape.size))]
        parts[g] = names
    for obstacle, T, kind, attrs in (
            ("ball", _at(arm.ball.center), "sphere", {"radius": f"{arm.ball.radius:.12g}"}),
            ("table", _at([0.0, 0.0, arm.table - 0.1]), "box", {"size": "4 4 0.2"})):
        el = ET.SubElement(root, "link", name=f"obstacle_{obstacle}")
        links[el.get("name")] = el
        parts[obstacle] = [element(el.get("name"), T, kind, **attrs)]
        joint = ET.SubElement(root, "joint", name=f"obstacle_{obstacle}_fixed", type="fixed")
        ET.SubElement(joint, "parent", link=arm.base)
        ET.SubElement(joint, "child", link=el.get("name"))
    pairs = [(x, y) for a, b in arm.shape_pairs for x in parts[a] for y in parts[b]]
    path = folder / f"{arm.name}_{'union' if union else 'capsules'}.urdf"
    tree.write(path, encoding="unicode")
    return path, capsules, pairs


def _at(p: Any) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _rpy(R: np.ndarray) -> list[float]:
    """Roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's convention)."""
    pitch = float(np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)))
    if abs(R[2, 0]) < 1.0 - 1e-12:
        return [float(np.arctan2(R[2, 1], R[2, 2])), pitch, float(np.arctan2(R[1, 0], R[0, 0]))]
    return [float(np.arctan2(-R[1, 2], R[1, 1])), pitch, 0.0]


def _cpp_runner(peer: str, arm: Arm, folder: Path):  # type: ignore[no-untyped-def]
    urdf, capsules, pairs = write_urdf(arm, folder, union=peer == "embodik")

    def run(q0: np.ndarray, poses: np.ndarray, repeats: int) -> tuple[np.ndarray, list[np.ndarray], str, int]:
        out = _subpeer.run_script(CPP_SCRIPT, {
            "peer": peer, "urdf": str(urdf), "capsules": capsules, "pairs": pairs, "tip": arm.tip,
            "joints": list(arm.robot.joint_names), "q0": q0.tolist(), "poses": poses.tolist(), "dt": DT,
            "repeats": repeats, "min_distance": MIN_DISTANCE, "influence": INFLUENCE})
        return (np.array(out["q"]), [np.array(t) for t in out["times"]], f"{out['version']} (pin {out['pin']})",
                int(out["pairs"]))

    return run


def _mesh_distances(arm: Arm, repeats: int) -> dict[str, Any]:
    """One pinocchio.computeDistances on the URDF's collision meshes and the ball, per configuration."""
    import coal
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(arm.source))
    geom = pin.buildGeomFromUrdf(model, str(arm.source), pin.COLLISION, package_dirs=[str(arm.share)])
    ball = geom.addGeometryObject(pin.GeometryObject("ball", 0, 0, pin.SE3(np.eye(3), arm.ball.center),
                                                     coal.Sphere(arm.ball.radius)))
    rng = np.random.default_rng(0)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    qs = lo + rng.random((64, model.nq)) * (hi - lo)
    data = model.createData()
    out: dict[str, Any] = {"geometries": len(geom.geometryObjects)}
    for what in ("ball", "all"):  # every link's mesh against the ball; then every pair of geometries
        geom.removeAllCollisionPairs()
        if what == "ball":
            for i in range(len(geom.geometryObjects)):
                if i != ball:
                    geom.addCollisionPair(pin.CollisionPair(i, ball))
        else:
            geom.addAllCollisionPairs()
        gdata = geom.createData()
        times = []
        for _ in range(repeats):
            for q in qs:
                t = time.perf_counter()
                pin.computeDistances(model, data, geom, gdata, q)
                times.append(time.perf_counter() - t)
        out[what] = {"median_us": float(np.median(times)) * 1e6, "pairs": len(geom.collisionPairs)}
    return out


def _report(arm: Arm, Q: np.ndarray, poses: np.ndarray) -> dict[str, Any]:
    robot = arm.robot
    T = robot.fk(Q)
    err = np.linalg.norm(T[:, :3, 3] - poses[:, :3, 3], axis=1)
    free = np.arange(len(Q)) < len(Q) // 4
    d = arm.checked(Q)
    dq = np.diff(Q, axis=0) / DT
    return {"min_distance_mm": float(d.min()) * 1e3, "penetrations": int((d < MIN_DISTANCE - TOL).sum()),
            "free_error_mm": float(err[free].max()) * 1e3, "max_error_mm": float(err.max()) * 1e3,
            "position_violations": int(np.sum((Q < robot.lower - 1e-9) | (Q > robot.upper + 1e-9))),
            "speed_violations": int(np.sum(np.abs(dq) > robot.velocity_limits * (1 + 1e-9) + 1e-9))}


def _runners(arm: Arm, folder: Path, res: Results) -> dict[str, Any]:
    runners: dict[str, Any] = {"dlsik": _dlsik_runner(arm, True), "dlsik_free": _dlsik_runner(arm, False)}
    for peer, make in (("mink", lambda: _mink_runner(arm, folder)), ("pink", lambda: _pink_runner(arm))):
        try:
            runners[peer] = make()
        except ImportError as e:
            res.skip(f"{peer}: {e.name} not installed (the peers extra)")
    if _subpeer.venv_python() is None:
        for peer in CPP_PEERS:
            res.skip(f"{peer}: no .venv-peers-cpp (make peers-venv)")
    else:
        for peer in CPP_PEERS:
            runners[peer] = _cpp_runner(peer, arm, folder)
    return runners


def _cpp_once(peer: str, run, arm: Arm, poses: np.ndarray, res: Results):  # type: ignore[no-untyped-def]
    """One timed run of a C++ peer's subprocess: (q, step times, its geometry pairs); its version recorded."""
    Q, times, version, pairs = run(arm.q0, poses, 1)
    res.figures.setdefault("cpp_versions", {})[peer] = version
    return Q, np.concatenate(times), pairs


def _arm(arm: Arm, runners: dict[str, Any], duration: float, repeats: int, res: Results) -> dict[str, Any]:
    """Every solver on the arm's line, ``repeats`` rounds (:func:`_common.rounds`). In each round
    every peer runs once, each right after a run of dlsik's (itself after 0.3 s of untimed ones: a
    loop just after a wait starts cold), so that every solver's runs are spread over the whole
    benchmark (a slow phase of the host, a few seconds long on shared vCPUs, then decides no
    figure alone): ``median_us`` pools
    all of a solver's runs and the ratios are those of the medians. ``paired_ratio`` (with its
    range) is the median over the rounds of the ratio of the two runs side by side, printed as a
    check of the noise."""
    poses, twists = _poses(arm, duration)
    out: dict[str, Any] = {}
    dlsik = runners.get("dlsik")
    if dlsik is None:
        return out
    dlsik(arm.q0, poses, twists)  # warm-up (compilation, caches)
    peers = {}
    for peer, run in runners.items():
        if peer == "dlsik":
            continue
        if peer in CPP_PEERS:
            peers[peer] = lambda p=peer, r=run: _cpp_once(p, r, arm, poses, res)
        else:
            run(arm.q0, poses, twists)  # warm-up
            peers[peer] = lambda r=run: (*r(arm.q0, poses, twists), None)

    def failed(peer: str, e: Exception) -> None:
        res.skip(f"{peer} ({arm.name}): {e}")
        print(f"  {peer:10s} skipped: {str(e)[:300]}")

    got = rounds(lambda: dlsik(arm.q0, poses, twists), peers, repeats, failed, (_subpeer.SubpeerError,))
    for peer, (Q, pairs) in [("dlsik", (got.q_mine, None)), *got.last.items()]:
        med = float(np.median(np.concatenate(got.mine if peer == "dlsik" else got.runs[peer]))) * 1e6
        row = {"median_us": med, **_report(arm, Q, poses)}
        if peer != "dlsik":
            row["paired_ratio"] = float(np.median(got.paired[peer]))
            row["paired_ratio_range"] = [min(got.paired[peer]), max(got.paired[peer])]
        if pairs is not None:
            row["geometry_pairs"] = pairs
        out[peer] = row
        print(f"  {peer:10s} {med:9.2f} us/step  min distance {row['min_distance_mm']:8.3f} mm, below "
              f"{MIN_DISTANCE - TOL:g} m: {row['penetrations']:4d} samples; error free part "
              f"{row['free_error_mm']:8.4f} mm, whole line {row['max_error_mm']:8.3f} mm; violations: position "
              f"{row['position_violations']}, speed {row['speed_violations']}")
    for peer, row in out.items():
        if peer != "dlsik":
            r = out["dlsik"]["median_us"] / row["median_us"]
            lo, hi = row["paired_ratio_range"]
            print(f"  ratio dlsik (with collision) / {peer}: {r:.3f} (per round {row['paired_ratio']:.3f}, "
                  f"{lo:.3f} to {hi:.3f})")
            res.check(f"{arm.name}.over_{peer}", r, better="lower", unit="time ratio",
                      peer=None if peer == "dlsik_free" else peer,
                      what=f"{arm.name}: Clik.step with limits, Posture, self-collision and 2 obstacles / "
                           f"{'the same step without collision' if peer == 'dlsik_free' else peer + ' with its collision constraints'}, "
                           "medians over the rounds' runs")
    res.check(f"{arm.name}.dlsik_penetrations", out["dlsik"]["penetrations"], better="lower", unit="samples",
              what=f"{arm.name}: dlsik's samples below min_distance - 1e-5 m (0)")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one arm (the Panda), one repeat of a 0.5 s line")
    add_output_args(ap)
    args = ap.parse_args()
    duration_scale, repeats = (0.5, 1) if args.quick else (1.0, 3)
    res = Results("collision", args.quick, dists=("dlsik", "numba", "numpy", "pin", "coal", "pin-pink", "mink",
                                                  "mujoco", "daqp", "example-robot-data", "trimesh"))
    res.figures = {"dt": DT, "repeats": repeats, "min_distance": MIN_DISTANCE, "influence": INFLUENCE, "arms": {}}
    print(f"machine: {platform.machine()} {os.cpu_count()} cpus, python {platform.python_version()}, "
          f"load {tuple(round(x, 2) for x in os.getloadavg())}")
    print("versions: " + ", ".join(f"{d} {v}" for d, v in versions(*res.dists).items()))
    folder = Path(tempfile.mkdtemp(prefix="dlsik-collision-bench-"))
    for name, (rel, base, tip, q0, line, duration, table) in list(ARMS.items())[: 1 if args.quick else None]:
        try:
            arm = Arm(name, rel, base, tip, q0, line, table)
        except (FileNotFoundError, ImportError) as e:
            res.skip(f"{name}: {e} (example-robot-data and trimesh are in the test and peers extras)")
            continue
        print(f"\n{name}: {len(arm.shapes)} shapes, {len(arm.pairs)} named pairs ({len(arm.robot.collision.self_pairs)} "
              f"self), {len(arm.shape_pairs)} shape pairs; line {np.linalg.norm(arm.line) * 100:.0f} cm in "
              f"{duration * duration_scale:g} s through a 5 cm ball, table at z = {table:g} m")
        runners = _runners(arm, folder, res)
        rows = _arm(arm, runners, duration * duration_scale, repeats, res)
        try:
            mesh = _mesh_distances(arm, repeats)
            print(f"  pinocchio.computeDistances on the URDF's meshes ({mesh['geometries']} geometries incl. the "
                  f"ball), per configuration: {mesh['ball']['median_us']:.1f} us for the {mesh['ball']['pairs']} "
                  f"mesh-ball pairs, {mesh['all']['median_us']:.1f} us for all {mesh['all']['pairs']} pairs")
            rows["pinocchio_mesh_distances"] = mesh
        except ImportError as e:
            res.skip(f"pinocchio mesh distances: {e.name} not installed")
        res.figures["arms"][name] = rows
    print(f"\nload after: {tuple(round(x, 2) for x in os.getloadavg())}")
    res.figures["mjcf_and_urdf_folder"] = str(folder)
    res.write(output_path(args, "collision"))


if __name__ == "__main__":
    main()
