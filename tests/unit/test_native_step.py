"""Clik.step's native per-cycle built-in (dlsik.clik._native_step) against the Python path of the
same controller (the compiled step's entry point, ``Clik._native = None``):
the same bits in every field, with limits saturating, lower levels and collision rows held;
what it refuses, and the state it leaves."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik import geometry as g
from dlsik import tasks
from dlsik.clik._native_step import F_STATUS, LAYOUT, native_step
from dlsik.clik.result import ClikStep
from dlsik.errors import NonFiniteError
from servo_arms import PANDA_Q0

DT = 1e-3


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def _pair(make) -> tuple[dlsik.Clik, dlsik.Clik]:  # type: ignore[no-untyped-def]
    native, python = make(), make()
    python._native = None
    return native, python


def _scene(panda: dlsik.Robot) -> dlsik.Scene:
    c = panda.fk(PANDA_Q0)[:3, 3]
    return dlsik.Scene({"ball": g.Sphere(c + (0.12, -0.1, -0.07), 0.05), "table": g.Plane((0, 0, 0), (0, 0, 1))})


def test_the_collision_step_equals_the_python_path_with_rows_held(panda: dlsik.Robot) -> None:
    T = panda.fk(PANDA_Q0)
    T[:3, 3] += (0.25, -0.2, -0.15)  # through the ball: rows are held
    a_clik, b_clik = _pair(lambda: dlsik.Clik(panda, tasks=[tasks.Posture()],
                                              collision=dlsik.Collision(_scene(panda))))
    qa, qb = PANDA_Q0.copy(), PANDA_Q0.copy()
    held = 0
    for _ in range(300):
        a, b = a_clik.step(qa, T, np.zeros(6)), b_clik.step(qb, T, np.zeros(6))
        np.testing.assert_array_equal(a.raw, b.raw)
        assert a.min_distance == b.min_distance and a.active_pairs == b.active_pairs
        held += bool(a.active_pairs)
        qa, qb = qa + DT * a.dq, qb + DT * b.dq
    assert callable(a_clik._native) and b_clik._native is None  # the two paths were taken
    assert held > 100 and a.min_distance >= 0.01 - 1e-5


def test_a_moved_obstacle_reaches_the_native_step(panda: dlsik.Robot) -> None:
    scene = _scene(panda)
    clik = dlsik.Clik(panda, tasks=[tasks.Posture()], collision=dlsik.Collision(scene))
    T = panda.fk(PANDA_Q0)
    first = clik.step(PANDA_Q0, T, np.zeros(6)).min_distance
    up = np.eye(4)
    up[2, 3] = 0.5  # 50 cm higher
    scene.move("ball", up)
    moved = clik.step(PANDA_Q0, T, np.zeros(6)).min_distance
    ref = dlsik.Clik(panda, tasks=[tasks.Posture()], collision=dlsik.Collision(scene))
    ref._native = None
    assert moved != first and moved == ref.step(PANDA_Q0, T, np.zeros(6)).min_distance


def test_a_refused_cycle_raises_and_leaves_the_state(panda: dlsik.Robot) -> None:
    T = panda.fk(PANDA_Q0)
    clik = dlsik.Clik(panda, tasks=[tasks.Posture()])
    ref = dlsik.Clik(panda, tasks=[tasks.Posture()])
    clik.step(PANDA_Q0, T, np.zeros(6))
    ref.step(PANDA_Q0, T, np.zeros(6))
    bad = PANDA_Q0.copy()
    bad[3] = np.nan
    with pytest.raises(NonFiniteError, match="q: expected finite joint positions"):
        clik.step(bad, T, np.zeros(6))
    q = PANDA_Q0 + 0.01
    np.testing.assert_array_equal(clik.step(q, T, np.zeros(6)).raw, ref.step(q, T, np.zeros(6)).raw)


def test_arguments_of_another_layout_are_refused_before_anything_is_written(panda: dlsik.Robot) -> None:
    clik = dlsik.Clik(panda, tasks=[tasks.Posture()])
    T = panda.fk(PANDA_Q0)
    clik.step(PANDA_Q0, T, np.zeros(6))
    native = clik._native
    st = clik._sv.st.copy()
    wide = np.zeros(14)
    wide[::2] = PANDA_Q0
    for args in ((wide[::2], T, np.zeros(6)), (PANDA_Q0, T.T, np.zeros(6)), (PANDA_Q0, T, np.zeros(6, np.float32)),
                 (PANDA_Q0[:6].copy(), T, np.zeros(6)), (list(PANDA_Q0), T, np.zeros(6)), (PANDA_Q0, T),
                 (PANDA_Q0, T[:3], np.zeros(6)), (PANDA_Q0[None], T, np.zeros(6))):
        clik._flags[F_STATUS] = 99
        assert native(*args) is None and clik._flags[F_STATUS] == LAYOUT
    np.testing.assert_array_equal(clik._sv.st, st)


def test_state_arrays_it_cannot_take_give_no_built_in() -> None:
    F = np.zeros((3, 4, 4))
    jt = np.zeros(2, np.int64)
    ok = dict(ws=np.zeros(8), ci=np.zeros(8, np.int64), cfg=np.zeros(8), st=np.zeros(8), out=np.zeros(8))
    flags = np.zeros(2, np.int64)
    for key, bad in (("ws", np.zeros(8, np.float32)), ("ci", np.zeros(8)), ("out", np.zeros(16)[::2]),
                     ("cfg", np.zeros(8)[:0:-1])):
        kw = {**ok, key: bad}
        assert native_step(F, jt, kw["ws"], kw["ci"], kw["cfg"], kw["st"], kw["out"], 4, flags, ClikStep) is None
    frozen = np.zeros(8)
    frozen.setflags(write=False)
    assert native_step(F, jt, ok["ws"], ok["ci"], ok["cfg"], frozen, ok["out"], 4, flags, ClikStep) is None
    assert native_step(F, jt, ok["ws"], ok["ci"], ok["cfg"], ok["st"], ok["out"], 9, flags, ClikStep) is None
    assert native_step(F, jt, ok["ws"], ok["ci"], ok["cfg"], ok["st"], ok["out"], 4, np.zeros(3, np.int64),
                       ClikStep) is None
    assert native_step(np.zeros((4, 4, 4)), jt, ok["ws"], ok["ci"], ok["cfg"], ok["st"], ok["out"], 4, flags,
                       ClikStep) is None


def test_the_result_is_a_clik_step_of_new_arrays(panda: dlsik.Robot) -> None:
    """dq and raw are new arrays of their own (the next cycle leaves them), the other fields are
    made from raw on first read, and the result pickles and compares as the Python path's."""
    import pickle
    import sys

    T = panda.fk(PANDA_Q0)
    T[:3, 3] += 0.01
    a_clik, b_clik = _pair(lambda: dlsik.Clik(panda, tasks=[tasks.Posture()]))
    a, b = a_clik.step(PANDA_Q0, T, np.zeros(6)), b_clik.step(PANDA_Q0, T, np.zeros(6))
    counts = sys.getrefcount(a.dq), sys.getrefcount(a.raw)  # before the asserts keep views of them
    assert counts == (2, 2)  # held by the step alone (and the call)
    assert type(a) is ClikStep and set(a.__dict__) == {"dq", "raw"}
    assert a.dq.flags.owndata and a.raw.flags.owndata and a.dq.shape == (7,)
    np.testing.assert_array_equal(a.dq, a.raw[:7])
    dq = a.dq.copy()
    a_clik.step(PANDA_Q0 + 0.01, T, np.zeros(6))
    np.testing.assert_array_equal(a.dq, dq)
    np.testing.assert_array_equal(a.error, b.error)
    assert a.lam2 == b.lam2 and a.task_scale == b.task_scale
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(a)).raw, b.raw)


def test_the_collision_fields_are_written_by_the_built_in_and_are_the_results_own(panda: dlsik.Robot) -> None:
    """min_distance and held come from the built-in (no Python after it): held's arrays are new
    copies that later cycles leave alone, and no reference to the packed collision or to the
    arrays leaks over many cycles; a scene moved between cycles is synced before the step."""
    import sys

    T = panda.fk(PANDA_Q0)
    T[:3, 3] += (0.25, -0.2, -0.15)
    scene = _scene(panda)
    clik = dlsik.Clik(panda, tasks=[tasks.Posture()], collision=dlsik.Collision(scene))
    pc = clik._sv.collision
    q = PANDA_Q0.copy()
    kept = []
    for _ in range(300):
        s = clik.step(q, T, np.zeros(6))
        assert set(s.__dict__) >= {"dq", "raw", "min_distance"}
        if s.held is not None:
            kept.append((s, s.active_pairs, s.held[1].copy(), s.held[2].copy()))
        q = q + DT * s.dq
    assert callable(clik._native) and len(kept) > 100
    for s, names, flags, pairs in kept:  # the held rows of their own cycle, not the last one's
        assert s.held[0] is pc and s.held[1].flags.owndata and s.held[2].dtype == np.int64
        np.testing.assert_array_equal(s.held[1], flags)
        np.testing.assert_array_equal(s.held[2], pairs)
        assert s.active_pairs == names and names
    s = kept[-1][0]
    kept.clear()
    counts = sys.getrefcount(pc), sys.getrefcount(s.held), sys.getrefcount(s.held[1])
    for _ in range(200):
        clik.step(q, T, np.zeros(6))
    assert (sys.getrefcount(pc), sys.getrefcount(s.held), sys.getrefcount(s.held[1])) == counts
    before = clik.step(q, T, np.zeros(6)).min_distance
    up = np.eye(4)
    up[2, 3] = 0.5
    scene.move("ball", up)  # the next cycle sees the moved ball, on the native path still
    moved = clik.step(q, T, np.zeros(6))
    ref = dlsik.Clik(panda, tasks=[tasks.Posture()], collision=dlsik.Collision(scene))
    ref._native = None
    assert moved.min_distance != before and callable(clik._native)
    assert moved.min_distance == ref.step(q, T, np.zeros(6)).min_distance
