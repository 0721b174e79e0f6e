"""A kinematic tree's servo step through the native built-in (dlsik.clik._native_step, the tree
variant: T_des (K, 4, 4), twist_des (K, 6)) against the Python path of a twin controller
(``TreeFrames._native = None``): the same bits in every field, with two hands in the main task,
a Frame task (the targets copied into the step's buffers), and collision rows held."""

from __future__ import annotations

import numpy as np
import pytest
from collision_tree_urdf import TIPS, dual_panda

import dlsik
from dlsik import tasks
from dlsik.clik.result import ClikStep

DT = 1e-3


@pytest.fixture(scope="module")
def tree() -> dlsik.Robot:
    return dlsik.Robot.from_urdf_string(dual_panda(), tip=TIPS)


def _twins(make):  # type: ignore[no-untyped-def]
    a, b = make(), make()
    b._frames._native = None
    return a, b


def _targets(tree: dlsik.Robot, q0: np.ndarray) -> np.ndarray:
    T = tree.fk(q0)
    T[0, :3, 3], T[1, :3, 3] = T[1, :3, 3].copy(), T[0, :3, 3].copy()  # each hand at the other's start
    return T


def _same_run(a_clik: dlsik.Clik, b_clik: dlsik.Clik, q0: np.ndarray, T: object, V: object, steps: int) -> int:
    qa, qb, held = q0.copy(), q0.copy(), 0
    for _ in range(steps):
        a, b = a_clik.step(qa, T, V), b_clik.step(qb, T, V)
        np.testing.assert_array_equal(a.raw, b.raw)
        np.testing.assert_array_equal(a.dq, b.dq)
        assert a.frames == b.frames and a.min_distance == b.min_distance and a.active_pairs == b.active_pairs
        np.testing.assert_array_equal(a.frame_errors[TIPS[0]], b.frame_errors[TIPS[0]])
        held += bool(a.active_pairs)
        qa, qb = qa + DT * a.dq, qb + DT * b.dq
    assert callable(a_clik._frames._native) and b_clik._frames._native is None  # the two paths were taken
    assert type(a) is ClikStep and set(a.__dict__) >= {"dq", "raw", "frames"}
    return held


def test_two_hands_with_a_posture_step_as_the_python_path(tree: dlsik.Robot) -> None:
    q0 = tree.mid_configuration()
    T = _targets(tree, q0)
    a, b = _twins(lambda: dlsik.Clik(tree, tasks=[tasks.Posture()]))
    _same_run(a, b, q0, T, np.zeros((2, 6)), 80)


def test_a_frame_task_and_dict_targets_step_as_the_python_path(tree: dlsik.Robot) -> None:
    q0 = tree.mid_configuration()
    T = _targets(tree, q0)
    make = lambda: dlsik.Clik(tree, priority=[[TIPS[0]]], tasks=[tasks.Frame(TIPS[1]), tasks.Posture()])  # noqa: E731
    a, b = _twins(make)
    _same_run(a, b, q0, {TIPS[0]: T[0]}, {TIPS[0]: np.zeros(6)}, 60)


def test_collision_rows_held_step_as_the_python_path(tree: dlsik.Robot) -> None:
    """Each hand on a 1 s line to the other hand's start: the arms meet and pairs are held."""
    q0 = tree.mid_configuration()
    start, goal = tree.fk(q0), _targets(tree, q0)
    lines = [dlsik.Trajectory.line(start[i], goal[i], duration=1.0) for i in range(2)]
    samples = [line.sample(line.times(DT)) for line in lines]
    a_clik, b_clik = _twins(lambda: dlsik.Clik(tree, tasks=[tasks.Posture()],
                                               collision=dlsik.Collision(None, min_distance=0.01, influence=0.1)))
    qa, qb, held = q0.copy(), q0.copy(), 0
    for k in range(samples[0][0].shape[0]):
        T = np.stack([samples[0][0][k], samples[1][0][k]])
        V = np.stack([samples[0][1][k], samples[1][1][k]])
        a, b = a_clik.step(qa, T, V), b_clik.step(qb, T, V)
        np.testing.assert_array_equal(a.raw, b.raw)
        assert a.min_distance == b.min_distance and a.active_pairs == b.active_pairs
        held += bool(a.active_pairs)
        qa, qb = qa + DT * a.dq, qb + DT * b.dq
    assert callable(a_clik._frames._native) and b_clik._frames._native is None
    assert held > 20 and a.min_distance >= 0.01 - 1e-5


def test_arguments_of_another_layout_take_the_python_path(tree: dlsik.Robot) -> None:
    q0 = tree.mid_configuration()
    T = _targets(tree, q0)
    a, b = _twins(lambda: dlsik.Clik(tree, tasks=[tasks.Posture()]))
    wide = np.zeros((2, 12))
    wide[:, ::2] = 0.0
    for args in ((q0, T, np.zeros((2, 6))), (list(q0), T, np.zeros((2, 6))), (q0, np.asfortranarray(T), wide[:, ::2]),
                 (q0, T.astype(np.float32).astype(np.float64), np.zeros((2, 6), np.int64))):
        np.testing.assert_array_equal(a.step(*args).raw, b.step(*args).raw)


def test_both_paths_run_one_compiled_step(tree: dlsik.Robot) -> None:
    """The built-in's arrays and the Python path's are of one numba type (writable C arrays: the
    controller's own copies of the robot's read-only packed tree), so one tree_servo_step is
    compiled for both, not one per path (each costs minutes of compilation on a fresh cache)."""
    from dlsik.clik._servo import tree_servo_step

    q0 = tree.mid_configuration()
    a, b = _twins(lambda: dlsik.Clik(tree, tasks=[tasks.Posture()],
                                     collision=dlsik.Collision(None, min_distance=0.01, influence=0.1)))
    _same_run(a, b, q0, _targets(tree, q0), np.zeros((2, 6)), 2)
    assert len(tree_servo_step.signatures) == 1, tree_servo_step.signatures
