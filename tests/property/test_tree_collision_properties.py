"""The collision guarantee of the servo step on a kinematic tree (the dual-Panda test tree with a
capsule per arm link: 16 joints, two hands sharing the torso), over random starts, obstacles and
targets (hypothesis, seeded): from a start at least min_distance away, no sample comes closer
than min_distance - 1e-5 m on any checked pair (arm to arm included), and no joint passes a
limit."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import geometry as g
from dlsik.ik._collision import FreeCheck

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
from collision_tree_urdf import TIPS, dual_panda

TOL = 1e-5
LIM = 1e-9
DT = 1e-3
D_S = 0.01
CYCLES = 250
SETTINGS = settings(max_examples=20, deadline=None, derandomize=True)


@pytest.fixture(scope="module")
def dual() -> dlsik.Robot:
    return dlsik.Robot.from_urdf_string(dual_panda(), tip=TIPS)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), balls=st.integers(0, 3), table=st.booleans(), reach=st.floats(0.2, 0.6),
       towards=st.booleans())
def test_no_sample_comes_closer_than_min_distance(dual: dlsik.Robot, seed: int, balls: int, table: bool,
                                                  reach: float, towards: bool) -> None:
    rng = np.random.default_rng(seed)
    lower, upper = dual.lower, dual.upper
    q0 = np.clip(dual.mid_configuration() + rng.normal(size=dual.dof) * 0.3, lower, upper)
    T = dual.fk(q0)
    goal = {}
    for i, tip in enumerate(TIPS):
        goal[tip] = T[i].copy()
        if towards:  # each hand at the other's start: the arms meet
            goal[tip][:3, 3] = T[1 - i][:3, 3]
        goal[tip][:3, 3] += rng.normal(size=3) * reach
    shapes: dict[str, object] = {}
    for k in range(balls):  # on a hand's way to its goal, often in it
        i = int(rng.integers(0, 2))
        p0, p1 = T[i][:3, 3], goal[TIPS[i]][:3, 3]
        centre = p0 + rng.uniform(0.3, 1.0) * (p1 - p0) + rng.normal(size=3) * 0.03
        shapes[f"ball{k}"] = g.Sphere(centre, float(rng.uniform(0.02, 0.08)))
    if table:
        shapes["table"] = g.Plane([0.0, 0.0, float(min(T[0][2, 3], T[1][2, 3]) - rng.uniform(0.05, 0.3))], [0, 0, 1])
    scene = dlsik.Scene(shapes) if shapes else None
    col = dlsik.Collision(scene, min_distance=D_S, influence=0.1)
    check = FreeCheck(dual, col)
    assume(check(q0)[0])  # the guarantee is for a start at least min_distance away
    twist = {tip: np.zeros(6) for tip in TIPS}
    clik = dlsik.Clik(dual, gain=50.0, collision=col, tasks=[dlsik.tasks.Posture(gain=2.0)])
    q = q0.copy()
    Q = np.empty((CYCLES, dual.dof))
    for k in range(CYCLES):
        s = clik.step(q, goal, twist)
        assert np.all(np.isfinite(s.dq))
        assert s.min_distance >= D_S - TOL
        q = q + DT * s.dq
        Q[k] = q
        assert np.all(q >= lower - LIM) and np.all(q <= upper + LIM)
    assert check.distances(Q).min() >= D_S - TOL
