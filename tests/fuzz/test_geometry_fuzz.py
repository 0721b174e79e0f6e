"""Fuzz the geometry surface: any input makes a shape or raises from the DlsikError tree, and
any two shapes give a finite distance, finite points and a unit normal (no NaN, no inf, no
bare numpy/numba exception), degenerate shapes included (zero-length capsules, coincident
points, zero radii, flat and point boxes, shapes far apart or one inside the other).

Deterministic in CI (``derandomize=True``); ``DLSIK_FUZZ=long`` runs many more with fresh seeds.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import DlsikError
from dlsik import geometry as g

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(max_examples=3000 if LONG else 80, derandomize=not LONG, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

ANY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.sampled_from([0.0, -0.0, 1e-320, 1e-300, 1e-12, 1e6, 1e7, 1e300, math.nan, math.inf, -math.inf]),
    st.floats(-2.0, 2.0),
)
# coordinates a valid shape may have: small, exact repeats, the range's ends
COORD = st.one_of(st.floats(-1.0, 1.0), st.sampled_from([0.0, 1e-300, -1e-320, 1e-9, 1e6, -1e6, 0.5]))
LENGTH = st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, 1e-320, 1e-12, 1e6]))


def _vec(draw: st.DrawFn, values: st.SearchStrategy[float]) -> list[float]:
    return [draw(values) for _ in range(3)]


@st.composite
def any_shape(draw: st.DrawFn, values: st.SearchStrategy[float] = ANY, lengths: st.SearchStrategy[float] = ANY):
    kind = draw(st.sampled_from(["sphere", "capsule", "box", "plane"]))
    if kind == "sphere":
        return lambda: g.Sphere(_vec(draw, values), draw(lengths))
    if kind == "capsule":
        a = _vec(draw, values)
        b = a if draw(st.booleans()) else _vec(draw, values)  # zero length on purpose
        return lambda: g.Capsule(a, b, draw(lengths))
    if kind == "box":
        T = np.eye(4)
        angle = draw(st.floats(-4.0, 4.0))
        T[:2, :2] = [[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]]
        T[:3, 3] = _vec(draw, values)
        return lambda: g.Box(T, [draw(lengths), draw(st.sampled_from([0.0, 0.3])), draw(lengths)])
    return lambda: g.Plane(_vec(draw, values), _vec(draw, values))


def _make(make):
    try:
        return make()
    except DlsikError:
        return None


@FUZZ
@given(any_shape(), any_shape())
def test_any_input_makes_a_shape_or_raises_cleanly(make_a, make_b) -> None:
    a, b = _make(make_a), _make(make_b)
    if a is None or b is None:
        return
    _check_pair(a, b)


@FUZZ
@given(any_shape(COORD, LENGTH), any_shape(COORD, LENGTH))
def test_degenerate_valid_shapes_give_finite_answers(make_a, make_b) -> None:
    a, b = _make(make_a), _make(make_b)
    if a is None or b is None:
        return  # a zero plane normal
    _check_pair(a, b)


def _check_pair(a, b) -> None:
    try:
        r = g.distance(a, b)
    except DlsikError:
        assert isinstance(a, g.Plane) and isinstance(b, g.Plane)  # crossing half-spaces only
        return
    values = np.concatenate([[r.distance], r.point_a, r.point_b, r.normal])
    assert np.isfinite(values).all(), values
    assert abs(np.linalg.norm(r.normal) - 1.0) < 1e-9


@FUZZ
@given(st.lists(ANY, min_size=16, max_size=16))
def test_scene_move_takes_any_pose_or_raises(values) -> None:
    scene = dlsik.Scene({"ball": g.Sphere([0, 0, 0], 0.1)})
    pose = np.array(values).reshape(4, 4)
    try:
        scene.move("ball", pose)
    except DlsikError:
        return
    assert np.isfinite(scene.rows).all()
    r = g.distance(scene.shape("ball"), g.Plane([0, 0, 0], [0, 0, 1]))
    assert math.isfinite(r.distance)


def test_a_nan_radius_raises_not_propagates() -> None:
    with pytest.raises(DlsikError):
        g.Capsule([0, 0, 0], [1, 0, 0], float("nan"))
