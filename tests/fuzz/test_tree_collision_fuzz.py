"""Fuzz collision avoidance on kinematic trees: random URDF trees whose links carry random
collision spheres and capsules (sometimes a negative radius), random scenes (sometimes a bad
shape), random ``dlsik.Collision`` settings (sometimes min_distance > influence, NaN, a gain
out of range), and random ``{tip: pose}`` targets for the servo step and for ``solve_ik``.
Every construction, step and solve either raises from the DlsikError tree or answers: a
finite step within the limits that keeps every checked pair at least min_distance - 1e-5 m
apart from a start that was, and an IK answer whose success means every pair at least
min_distance apart.

Deterministic in CI (``derandomize=True``, few examples; marked ``boundscheck``: also run with
numba's bounds checking on). ``DLSIK_FUZZ=long`` runs many more examples with fresh seeds.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import DlsikError
from dlsik import geometry as g
from dlsik.ik._collision import FreeCheck

pytestmark = pytest.mark.boundscheck

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(max_examples=800 if LONG else 12, derandomize=not LONG, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
CYCLES = 60 if LONG else 20
TOL = 1e-5
LIM = 1e-9
DT = 1e-3


def _num(x: float) -> str:
    return repr(float(x))


def _collision(rng: np.random.Generator) -> str:
    r = rng.uniform(0.02, 0.08) * (-1.0 if rng.uniform() < 0.05 else 1.0)
    xyz = " ".join(_num(v) for v in rng.uniform(-0.05, 0.05, 3))
    if rng.uniform() < 0.5:
        geom = f'<sphere radius="{_num(r)}"/>'
    else:
        geom = f'<capsule radius="{_num(r)}" length="{_num(rng.uniform(0.02, 0.2))}"/>'
    return f'<collision><origin xyz="{xyz}"/><geometry>{geom}</geometry></collision>'


def _xml(rng: np.random.Generator, m: int) -> tuple[str, list[str]]:
    """A random tree of m links (link 0 the root), most links with a collision shape, and its leaves."""
    parent = [None] + [int(rng.integers(0, i)) for i in range(1, m)]
    out = ['<robot name="fuzz">']
    for i in range(m):
        body = _collision(rng) if rng.uniform() < 0.8 else ""
        out.append(f'<link name="l{i}">{body}</link>')
    for i in range(1, m):
        kind = "prismatic" if rng.uniform() < 0.15 else "revolute"
        xyz = " ".join(_num(x) for x in rng.uniform(-0.3, 0.3, 3))
        rpy = " ".join(_num(x) for x in rng.uniform(-3.1, 3.1, 3))
        axis = " ".join(_num(x) for x in rng.normal(size=3))
        w = rng.uniform(0.05, 2.0)
        out.append(f'<joint name="j{i}" type="{kind}"><parent link="l{parent[i]}"/><child link="l{i}"/>'
                   f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>'
                   f'<limit lower="{-w}" upper="{w}" velocity="{rng.uniform(0.2, 3.0)}"/></joint>')
    leaves = [f"l{i}" for i in range(m) if i not in parent]
    return "\n".join(out + ["</robot>"]), leaves


def _make(fn: Any) -> Any:
    try:
        return fn()
    except DlsikError:
        return None


def _scene(rng: np.random.Generator, points: np.ndarray) -> Any:
    shapes: dict[str, Any] = {}
    for k in range(int(rng.integers(0, 4))):
        c = points[int(rng.integers(0, len(points)))] + rng.normal(size=3) * 0.2
        r = float(rng.uniform(0.02, 0.15))
        kind = int(rng.integers(0, 4))
        if rng.uniform() < 0.05:
            r = -r if rng.uniform() < 0.5 else float("nan")
        if kind == 0:
            shapes[f"s{k}"] = lambda c=c, r=r: g.Sphere(c, r)
        elif kind == 1:
            shapes[f"s{k}"] = lambda c=c, r=r: g.Capsule(c, c + rng.normal(size=3) * 0.2, r)
        elif kind == 2:
            pose = np.eye(4)
            pose[:3, 3] = c
            shapes[f"s{k}"] = lambda pose=pose, r=r: g.Box(pose, [2.0 * r, 0.1, 0.2])
        else:
            shapes[f"s{k}"] = lambda c=c: g.Plane(c - (0.0, 0.0, 0.3), rng.normal(size=3) * (rng.uniform() > 0.05))
    built = {}
    for name, make in shapes.items():
        s = _make(make)
        if s is None:
            return "bad"
        built[name] = s
    return dlsik.Scene(built) if built else None


@FUZZ
@given(m=st.integers(3, 10), seed=st.integers(0, 2**32 - 1), data=st.data())
@pytest.mark.filterwarnings("ignore::dlsik.errors.ReducedTaskWarning")
def test_tree_collision_step_and_ik_answer_or_raise(m: int, seed: int, data: st.DataObject) -> None:
    rng = np.random.default_rng(seed)
    xml, leaves = _xml(rng, m)
    tips = tuple(data.draw(st.lists(st.sampled_from(leaves), min_size=1, max_size=3, unique=True)))
    robot = _make(lambda: dlsik.Robot.from_urdf_string(xml, tip=tips if len(tips) > 1 else tips[0]))
    if robot is None or _make(lambda: robot.collision) is None:
        return
    q0 = robot.lower + (robot.upper - robot.lower) * rng.uniform(0, 1, robot.dof)
    T = {t: robot.fk(q0, frame=t) for t in robot.tips}
    scene = _scene(rng, np.array([T[t][:3, 3] for t in robot.tips]))
    if isinstance(scene, str):
        return
    d_s = data.draw(st.sampled_from([0.0, 0.005, 0.01, 0.05, 0.2, float("nan")]))
    d_i = data.draw(st.sampled_from([0.003, 0.05, 0.1, 0.3]))
    gain = data.draw(st.sampled_from([0.5, 1.0, 1.0, 2.0]))
    col = _make(lambda: dlsik.Collision(scene, self_collision=bool(rng.uniform() < 0.7), min_distance=d_s,
                                        influence=d_i, gain=gain))
    if col is None:
        return
    check = FreeCheck(robot, col)
    start_free = check(q0)[0]
    clik = _make(lambda: dlsik.Clik(robot, dt=DT, gain=rng.uniform(0, 100), collision=col))
    if clik is None:
        return
    poses = {t: T[t].copy() for t in robot.tips}
    for t in robot.tips:
        poses[t][:3, 3] += rng.normal(size=3) * rng.uniform(0.0, 0.5)
    twists = {t: rng.normal(size=6) * 10.0 ** rng.uniform(-3, 0) for t in robot.tips}
    q = q0.copy()
    for _ in range(CYCLES):
        s = _make(lambda q=q: clik.step(q, poses, twists))
        if s is None:
            return
        assert np.all(np.isfinite(s.dq)) and np.all(np.abs(s.dq) <= robot.velocity_limits + LIM)
        q = q + DT * s.dq
        assert np.all(q >= robot.lower - LIM) and np.all(q <= robot.upper + LIM)
        if start_free:
            assert check(q)[1] >= col.min_distance - TOL
    targets = {t: poses[t] for t in robot.tips[: int(rng.integers(1, len(robot.tips) + 1))]}
    r = _make(lambda: dlsik.solve_ik(robot, targets, timeout=None, restarts=3, collision=col))
    if r is not None:
        assert r.min_distance is not None
        assert not r.success or check(r.q)[1] >= col.min_distance
