"""Fuzz Clik.step's native per-cycle built-in (dlsik.clik._native_step), which reads its three
arguments' array headers itself: any arrays or objects give, bit for bit, what the Python path
of a twin controller gives (``Clik._native = None``), or the same DlsikError; nothing crashes,
and a refused cycle leaves the controller stepping as its twin does.

Deterministic in CI (``derandomize=True``); ``DLSIK_FUZZ=long`` runs many more examples with
fresh seeds.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import dlsik
from dlsik import DlsikError, tasks
from layouts import LAYOUTS, relayout

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(max_examples=1000 if LONG else 60, derandomize=not LONG, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

ROBOT = dlsik.load_robot("panda")
Q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
T0 = ROBOT.fk(Q0)
DTYPES = st.sampled_from([np.float64, np.float64, np.float32, np.int64, np.complex128, np.bool_, ">f8", np.float16])


@st.composite
def arguments(draw: Any, good: np.ndarray) -> Any:
    """``good`` or a value near it, in ``good``'s layout or in another shape, dtype, order or layout, non-finite entries,
    read-only, unaligned, a subclass, a list, or not an array at all."""
    if draw(st.integers(0, 3)) > 0:  # the layout the built-in takes (often all three at once)
        a = good.copy()
        moved = a[..., :3, 3] if good.shape[-2:] == (4, 4) else a  # a pose stays rigid: its translation moves
        moved += draw(hnp.arrays(np.float64, moved.shape, elements=st.floats(-0.05, 0.05)))
        if draw(st.integers(0, 3)) == 0:
            a.flat[draw(st.integers(0, a.size - 1))] = draw(st.sampled_from([np.nan, np.inf, -np.inf, 1e308]))
        return a
    shape = draw(st.sampled_from([good.shape] * 4 + [(good.shape[0] - 1, *good.shape[1:]), (1, *good.shape), (),
                                                      good.shape[::-1] + (1,)]))
    if shape == good.shape:
        a = good + draw(hnp.arrays(np.float64, shape, elements=st.floats(-0.05, 0.05)))
        if draw(st.booleans()):
            a.flat[draw(st.integers(0, a.size - 1))] = draw(st.sampled_from([np.nan, np.inf, -np.inf, 1e308]))
    else:
        a = draw(hnp.arrays(np.float64, shape, elements=st.floats(-2.0, 2.0)))
    with np.errstate(all="ignore"):
        a = a.astype(draw(DTYPES))
    how = draw(st.sampled_from(["plain"] * 3 + LAYOUTS + ["object"]))
    if how == "object":
        return draw(st.sampled_from([None, 3.0, "q", {"panda_link8": a}, object()]))
    return relayout(a, how)


def _outcome(clik: dlsik.Clik, args: tuple[Any, ...]) -> Any:
    try:
        return clik.step(*args).raw
    except DlsikError as e:
        return type(e)
    except (TypeError, ValueError) as e:  # numpy's own refusals on both paths alike
        return type(e)


def _twins_agree(native: dlsik.Clik, python: dlsik.Clik, warm: tuple[Any, ...], args: tuple[Any, ...]) -> bool:
    """A cycle on ``warm``, then ``args``, then ``warm`` again, on the twins: the same raw rows or
    the same error; whether the drawn cycle stepped (through the built-in, for ``native``)."""
    np.testing.assert_array_equal(native.step(*warm).raw, python.step(*warm).raw)
    a, b = _outcome(native, args), _outcome(python, args)
    if isinstance(b, np.ndarray):
        assert isinstance(a, np.ndarray)
        np.testing.assert_array_equal(a, b)
    else:
        assert a is b
    np.testing.assert_array_equal(native.step(*warm).raw, python.step(*warm).raw)  # the state agrees after
    return isinstance(a, np.ndarray)


taken: list[bool] = []


@FUZZ
@given(q=arguments(Q0), T=arguments(T0), v=arguments(np.zeros(6)), collide=st.booleans())
@example(q=Q0 + 0.01, T=T0, v=np.full(6, 0.01), collide=False)
@example(q=Q0 - 0.01, T=T0, v=np.full(6, -0.01), collide=True)
def test_any_arguments_give_the_python_paths_answer(q: Any, T: Any, v: Any, collide: bool) -> None:
    def make() -> dlsik.Clik:
        scene = dlsik.Scene({"ball": dlsik.geometry.Sphere(T0[:3, 3] + (0.1, 0.0, 0.0), 0.04)})
        return dlsik.Clik(ROBOT, tasks=[tasks.Posture()], collision=dlsik.Collision(scene) if collide else None)

    native, python = make(), make()
    python._native = None
    taken.append(_twins_agree(native, python, (Q0, T0, np.zeros(6)), (q, T, v)))


def test_the_fuzz_reached_the_built_in() -> None:
    """The examples above stepped through the built-in, not only around it (the cycles that
    fit, of the run before; a run of this test alone steps them first)."""
    if not taken:
        test_any_arguments_give_the_python_paths_answer()
    assert sum(taken) >= 3  # the two explicit examples and at least one drawn


# a Y-shaped tree: a trunk joint and two branches of two joints, a tip on each
_Y = """<robot name="y"><link name="base"/><link name="trunk"/><link name="a1"/><link name="a2"/><link name="b1"/>
<link name="b2"/>
<joint name="j0" type="revolute"><parent link="base"/><child link="trunk"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" velocity="2"/></joint>
<joint name="ja1" type="revolute"><parent link="trunk"/><child link="a1"/><origin xyz="0 0.2 0.2"/><axis xyz="1 0 0"/>
<limit lower="-2" upper="2" velocity="2"/></joint>
<joint name="ja2" type="revolute"><parent link="a1"/><child link="a2"/><origin xyz="0 0.3 0"/><axis xyz="0 1 0"/>
<limit lower="-2" upper="2" velocity="2"/></joint>
<joint name="jb1" type="revolute"><parent link="trunk"/><child link="b1"/><origin xyz="0 -0.2 0.2"/><axis xyz="1 0 0"/>
<limit lower="-2" upper="2" velocity="2"/></joint>
<joint name="jb2" type="revolute"><parent link="b1"/><child link="b2"/><origin xyz="0 -0.3 0"/><axis xyz="0 0 1"/>
<limit lower="-2" upper="2" velocity="2"/></joint></robot>"""
TREE = dlsik.Robot.from_urdf_string(_Y, tip=("a2", "b2"))
TQ0 = np.full(TREE.dof, 0.2)
TT0 = TREE.fk(TQ0)
tree_taken: list[bool] = []


@FUZZ
@given(q=arguments(TQ0), T=arguments(TT0), v=arguments(np.zeros((2, 6))))
@example(q=TQ0 + 0.01, T=TT0, v=np.full((2, 6), 0.01))
def test_a_trees_built_in_gives_the_python_paths_answer(q: Any, T: Any, v: Any) -> None:
    native, python = (dlsik.Clik(TREE, tasks=[tasks.Posture()], weights=(1, 1, 1, 0, 0, 0)) for _ in range(2))
    python._frames._native = None
    tree_taken.append(_twins_agree(native, python, (TQ0, TT0, np.zeros((2, 6))), (q, T, v)))


def test_the_tree_fuzz_reached_the_built_in() -> None:
    if not tree_taken:
        test_a_trees_built_in_gives_the_python_paths_answer()
    assert sum(tree_taken) >= 2  # the explicit example and at least one drawn
