"""Fuzz the servo step of a kinematic tree: random URDF trees (revolute and prismatic joints,
random origins and axes) with random tip sets, random ``priority=`` lists (sometimes naming an
unknown tip, a tip twice, or an empty level), Frame tasks on random links (sometimes unknown),
and random ``{tip: pose}`` / ``{tip: twist}`` targets (sometimes with extra or missing keys,
the wrong shapes, NaN, or a pose that is not rigid). Every construction and step either raises
from the DlsikError tree or gives a finite command within the speed limits that keeps every
joint inside its position limits.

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
from dlsik import DlsikError, tasks

pytestmark = pytest.mark.boundscheck

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(max_examples=1500 if LONG else 20, derandomize=not LONG, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
CYCLES = 40 if LONG else 15
TOL = 1e-9
DT = 1e-3


def _xml(rng: np.random.Generator, m: int) -> tuple[str, list[str], list[str]]:
    """A random tree of m links (link 0 the root) and its leaves."""
    parent = [None] + [int(rng.integers(0, i)) for i in range(1, m)]
    out = ['<robot name="fuzz">'] + [f'<link name="l{i}"/>' for i in range(m)]
    for i in range(1, m):
        kind = "prismatic" if rng.uniform() < 0.15 else "revolute"
        xyz = " ".join(repr(float(x)) for x in rng.uniform(-0.4, 0.4, 3))
        rpy = " ".join(repr(float(x)) for x in rng.uniform(-3.1, 3.1, 3))
        axis = " ".join(repr(float(x)) for x in rng.normal(size=3))
        w = rng.uniform(0.05, 2.0)
        out.append(f'<joint name="j{i}" type="{kind}"><parent link="l{parent[i]}"/><child link="l{i}"/>'
                   f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>'
                   f'<limit lower="{-w}" upper="{w}" velocity="{rng.uniform(0.2, 3.0)}"/></joint>')
    names = [f"l{i}" for i in range(m)]
    leaves = [n for i, n in enumerate(names) if i not in parent]
    return "\n".join(out + ["</robot>"]), names, leaves


def _split(tips: tuple[str, ...], rng: np.random.Generator) -> list[list[str]]:
    """The tips in levels of random sizes (a valid priority=), some left out."""
    keep = list(tips[: int(rng.integers(1, len(tips) + 1))])
    cuts = sorted({int(c) for c in rng.integers(1, len(keep) + 1, size=2)})
    out, start = [], 0
    for c in [*cuts, len(keep)]:
        if c > start:
            out.append(keep[start:c])
            start = c
    return out


def _make(fn: Any) -> Any:
    try:
        return fn()
    except DlsikError:
        return None


def _pose(rng: np.random.Generator, T: np.ndarray, bad: int) -> Any:
    P = T.copy()
    P[:3, 3] += rng.normal(size=3) * rng.uniform(0.0, 0.5)
    if bad == 1:
        P[0, 0] = np.nan
    elif bad == 2:
        P[:3, :3] *= 1.5  # not a rotation
    elif bad == 3:
        return P[:3]  # the wrong shape
    return P


@FUZZ
@given(m=st.integers(3, 12), seed=st.integers(0, 2**32 - 1), data=st.data())
# random trees of fewer than 6 joints get the position-only default with its notice, by design
@pytest.mark.filterwarnings("ignore::dlsik.errors.ReducedTaskWarning")
def test_tree_servo_step_is_finite_and_within_limits_or_raises(m: int, seed: int, data: st.DataObject) -> None:
    rng = np.random.default_rng(seed)
    xml, _, leaves = _xml(rng, m)
    tips = tuple(data.draw(st.lists(st.sampled_from(leaves), min_size=1, max_size=3, unique=True)))
    robot = _make(lambda: dlsik.Robot.from_urdf_string(xml, tip=tips if len(tips) > 1 else tips[0]))
    if robot is None:
        return
    pool = list(robot.tips) + ["nope"]
    junk = st.lists(st.lists(st.sampled_from(pool), max_size=3), max_size=3)
    priority = data.draw(st.one_of(st.none(), st.permutations(robot.tips).map(lambda p: _split(p, rng)), junk))
    frames = data.draw(st.lists(st.sampled_from(list(robot.frame_names) * 4 + ["nope"]), max_size=2))
    stack = [tasks.Frame(f, position_only=bool(rng.uniform() < 0.5), gain=rng.uniform(0, 20)) for f in frames]
    if data.draw(st.booleans()):
        stack.append(tasks.Posture(gain=rng.uniform(0, 5)))
    clik = _make(lambda: dlsik.Clik(robot, dt=DT, gain=rng.uniform(0, 100), priority=priority, tasks=stack))
    if clik is None:
        return
    tipped = [t for g in clik.priority for t in g]
    q0 = robot.lower + (robot.upper - robot.lower) * rng.uniform(0, 1, robot.dof)
    Ts = {t: robot.fk(q0, frame=t) for t in tipped}
    keys = tipped if data.draw(st.integers(0, 3)) else data.draw(
        st.lists(st.sampled_from(tipped + ["nope"]), min_size=1, max_size=4, unique=True))
    twist_keys = keys if data.draw(st.integers(0, 5)) else keys[:-1]
    bad = data.draw(st.sampled_from([0] * 6 + [1, 2, 3]))
    poses = {k: _pose(rng, Ts.get(k, np.eye(4)), bad if k == keys[0] else 0) for k in keys}
    twists = {k: rng.normal(size=6) * 10.0 ** rng.uniform(-3, 1) for k in twist_keys}
    q = q0.copy()
    for _ in range(CYCLES):
        s = _make(lambda: clik.step(q, poses, twists))
        if s is None:
            return
        assert s.dq.shape == (robot.dof,) and np.all(np.isfinite(s.dq))
        assert np.all(np.abs(s.dq) <= robot.velocity_limits + TOL)
        q = q + DT * s.dq
        assert np.all(q >= robot.lower - TOL) and np.all(q <= robot.upper + TOL)
