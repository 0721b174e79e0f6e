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


def _pair_work(robot: dlsik.Robot, clik: dlsik.Clik, scene: dlsik.Scene, q: np.ndarray) -> tuple:
    """Every shape pair of the step's list computed exactly (the model's kernel, no cutoff): the
    pair table, the work views (frames, answers) and the number of robot shapes."""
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
    return table, CK.work_views(st_, robot.dof, n_s, p, g), n_s


def _all_pairs(robot: dlsik.Robot, clik: dlsik.Clik, scene: dlsik.Scene, q: np.ndarray) -> np.ndarray:
    """The distances of :func:`_pair_work`: (P,)."""
    return _pair_work(robot, clik, scene, q)[1].pair[:, 0].copy()


def _gradient(robot: dlsik.Robot, table, work, n_s: int, k: int) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Pair k's damper row dd/dq (n,)."""
    i, j = table.pairs[k]
    body = robot.collision.shapes.body
    c = np.zeros(robot.dof)
    CK.distance_gradient(work.frames, robot.chain[1], body[i], body[j] if j < n_s else -1, work.pair[k], c)
    return c


@settings(max_examples=12, derandomize=True, deadline=None, database=None)
@given(u=st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7), influence=st.floats(0.02, 0.4),
       ball=st.tuples(st.floats(-0.6, 0.6), st.floats(-0.6, 0.6), st.floats(0.0, 0.9)),
       table=st.floats(-0.3, 0.2))
def test_every_pair_within_the_influence_distance_that_motion_can_close_gets_a_row_and_the_minimum_is_exact(
        panda: dlsik.Robot, u: list[float], influence: float, ball: tuple[float, float, float], table: float) -> None:
    q = panda.lower + np.asarray(u) * (panda.upper - panda.lower)
    scene = dlsik.Scene({"ball": Sphere(ball, 0.05), "table": Plane([0.0, 0.0, table], [0.0, 0.0, 1.0]),
                         "crate": Box(_at(0.5, -0.4, 0.3), [0.2, 0.3, 0.1])})
    col = dlsik.Collision(scene, min_distance=min(0.01, influence / 2), influence=influence)
    clik = dlsik.Clik(panda, collision=col, limits=None)
    step = clik.step(q, panda.fk(q), np.zeros(6))
    table, work, n_s = _pair_work(panda, clik, scene, q)
    d = work.pair[:, 0]
    ci = clik._servo.ci
    used = int(ci[S.S_NRUSE])
    rows = set(clik._servo._row_pair()[:used].tolist())
    within = set(np.flatnonzero(d < influence).tolist())
    # without joint limits the only rows met everywhere (row_slack) are those no motion changes (a
    # link turning about the vertical axis over the table) of a pair beyond the minimum distance
    assert rows <= within
    assert all(not _gradient(panda, table, work, n_s, k).any() and d[k] > col.min_distance for k in within - rows)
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


def test_a_pair_within_the_influence_without_a_row_is_met_everywhere_in_the_joint_box(panda: dlsik.Robot) -> None:
    """With joint limits, a pair's damper that no speed inside this cycle's joint box can pass
    makes no row (dlsik.clik._rows.row_slack); every other pair within the influence distance
    makes one, and the step meets the damper of every pair, with a row or without."""
    from dlsik.clik._collide import P_BUFFER, P_ESCAPE, P_MIN, P_XI
    from dlsik.clik._servo import _bounds

    scene = dlsik.Scene({"ball": Sphere([0.45, 0.2, 0.45], 0.05), "table": Plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])})
    dt, influence = 1e-3, 0.1
    col = dlsik.Collision(scene, min_distance=0.01, influence=influence)
    clik = dlsik.Clik(panda, collision=col, dt=dt, gain=1.0 / dt, tasks=[dlsik.tasks.Posture()])
    sv = clik._servo
    prm = sv.cfg[int(sv.ci[S.S_CF]) :][:5]
    d_s, xi, escape = prm[P_MIN] + prm[P_BUFFER], prm[P_XI], prm[P_ESCAPE]
    q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    goal = panda.fk(q)
    goal[:3, 3] = (0.45, 0.2, 0.32)  # under the ball, toward the table: pairs near, some held
    n = panda.dof
    left_out = held = 0
    for _ in range(300):
        lo, hi, conflict = np.empty(n), np.empty(n), np.empty(n)
        _bounds(q, sv.ci[S.S_ACC] != 0, sv.cfg, n, lo, hi, conflict)  # this cycle's box, as the step makes it
        step = clik.step(q, goal, np.zeros(6))
        table, work, n_s = _pair_work(panda, clik, scene, q)  # every pair's answer at q (no cutoff)
        used = set(sv._row_pair().tolist())
        for k in range(table.pairs.shape[0]):
            d = work.pair[k, 0]
            if d >= influence:
                assert k not in used
                continue
            c = _gradient(panda, table, work, n_s, k)
            low = min(-xi * (d - d_s) / dt, escape)
            assert c @ step.dq >= low - 1e-9 * (1.0 + abs(low))  # the damper holds
            if k not in used:  # left out: met with room at every corner of the box
                left_out += 1
                assert np.minimum(c * lo, c * hi).sum() > low
        held += len(step.active_pairs) > 0
        q = q + dt * step.dq
    assert left_out > 0 and held > 0  # both kinds of pair were seen
