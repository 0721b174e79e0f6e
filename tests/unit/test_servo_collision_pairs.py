"""The servo step's broad phase (dlsik.clik._collide): the pairs it leaves out by their bounding
spheres are never within the influence distance, and the smallest distance it reports is exact."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dlsik
from dlsik.clik import _layout as S
from dlsik.geometry import Box, Plane, Sphere
from dlsik.model import _collision_kernels as CK


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def _at(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _all_pairs(robot: dlsik.Robot, clik: dlsik.Clik, scene: dlsik.Scene, q: np.ndarray) -> np.ndarray:
    """Every shape pair of the step's list computed exactly (the model's kernel, no cutoff): (P,)."""
    ci = clik._servo.ci
    o = int(ci[S.S_CI])
    n_s, m, p, g = (int(v) for v in ci[o : o + 4])
    at = o + 4 + 2 * n_s + m
    table = CK.PairTable(ci[at : at + 2 * p].reshape(p, 2).copy(), ci[at + 2 * p : at + 3 * p].copy())
    shapes = robot.collision.shapes
    cp, cf = CK.pack(CK.RobotShapes(shapes.kinds, shapes.body, shapes.local), table, g)
    st_ = CK.new_work(robot.dof, n_s, p, g)
    kinds, rows = scene.arrays()
    F, jtype = robot.chain
    assert CK.distances(F, jtype, q, cp, cf, kinds, rows, st_)
    return CK.work_views(st_, robot.dof, n_s, p, g).pair[:, 0].copy()


@settings(max_examples=12, derandomize=True, deadline=None, database=None)
@given(u=st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7), influence=st.floats(0.02, 0.4),
       ball=st.tuples(st.floats(-0.6, 0.6), st.floats(-0.6, 0.6), st.floats(0.0, 0.9)),
       table=st.floats(-0.3, 0.2))
def test_every_pair_within_the_influence_distance_gets_a_row_and_the_minimum_is_exact(
        panda: dlsik.Robot, u: list[float], influence: float, ball: tuple[float, float, float], table: float) -> None:
    q = panda.lower + np.asarray(u) * (panda.upper - panda.lower)
    scene = dlsik.Scene({"ball": Sphere(ball, 0.05), "table": Plane([0.0, 0.0, table], [0.0, 0.0, 1.0]),
                         "crate": Box(_at(0.5, -0.4, 0.3), [0.2, 0.3, 0.1])})
    col = dlsik.Collision(scene, min_distance=min(0.01, influence / 2), influence=influence)
    clik = dlsik.Clik(panda, collision=col, limits=None)
    step = clik.step(q, panda.fk(q), np.zeros(6))
    d = _all_pairs(panda, clik, scene, q)
    ci = clik._servo.ci
    used = int(ci[S.S_NRUSE])
    assert sorted(clik._servo._row_pair()[:used].tolist()) == np.flatnonzero(d < influence).tolist()
    assert step.min_distance == pytest.approx(d.min(), abs=1e-12)


def test_a_step_with_every_pair_beyond_the_influence_still_reports_the_exact_minimum(panda: dlsik.Robot) -> None:
    q = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    scene = dlsik.Scene({"far": Sphere([3.0, 0.0, 0.5], 0.05), "floor": Plane([0.0, 0.0, -2.0], [0.0, 0.0, 1.0])})
    clik = dlsik.Clik(panda, collision=dlsik.Collision(scene, self_collision=False, min_distance=0.001,
                                                       influence=0.01))
    step = clik.step(q, panda.fk(q), np.zeros(6))
    d = _all_pairs(panda, clik, scene, q)
    assert d.min() > 0.01  # the premise: no row
    assert int(clik._servo.ci[S.S_NRUSE]) == 0 and step.active_pairs == ()
    assert step.min_distance == pytest.approx(d.min(), abs=1e-12)
