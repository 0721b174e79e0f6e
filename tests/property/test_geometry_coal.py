"""dlsik.geometry.distance against coal (hpp-fcl) on random primitive pairs, and the answer's
own consistency: p_b - p_a = d n, |n| = 1, each point on its shape's surface.

coal's GJK/EPA stop at their tolerance (set here to 1e-10), so agreement is asserted to 1e-6 m;
the surface checks hold to 1e-9 m (they use the exact point-to-shape distance).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from dlsik import geometry as g

coal = pytest.importorskip("coal")

SETTINGS = settings(max_examples=150, derandomize=True, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow])
COORD = st.floats(-1.0, 1.0)
LENGTH = st.one_of(st.floats(0.0, 0.6), st.just(0.0))


@st.composite
def rotations(draw: st.DrawFn) -> np.ndarray:
    q = np.array([draw(st.floats(-1.0, 1.0)) for _ in range(4)])
    if np.linalg.norm(q) < 1e-3:
        return np.eye(3)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _vec(draw: st.DrawFn) -> np.ndarray:
    return np.array([draw(COORD) for _ in range(3)])


@st.composite
def solids(draw: st.DrawFn) -> g.Shape:
    kind = draw(st.sampled_from(["sphere", "capsule", "box"]))
    if kind == "sphere":
        return g.Sphere(_vec(draw), draw(LENGTH))
    if kind == "capsule":
        a = _vec(draw)
        return g.Capsule(a, a + 0.8 * _vec(draw), draw(LENGTH))
    T = np.eye(4)
    T[:3, :3] = draw(rotations())
    T[:3, 3] = _vec(draw)
    return g.Box(T, [2 * draw(LENGTH) for _ in range(3)])


@st.composite
def planes(draw: st.DrawFn) -> g.Plane:
    n = _vec(draw)
    if np.linalg.norm(n) < 1e-2:
        n = np.array([0.0, 0.0, 1.0])
    return g.Plane(_vec(draw), n)


def _coal(shape: g.Shape) -> tuple[object, object]:
    """coal geometry and its placement for one of our shapes."""
    eye = np.eye(3)
    if isinstance(shape, g.Sphere):
        return coal.Sphere(shape.radius), coal.Transform3s(eye, shape.center)
    if isinstance(shape, g.Capsule):
        axis = shape.b - shape.a
        length = float(np.linalg.norm(axis))
        if length < 1e-12:
            return coal.Sphere(shape.radius), coal.Transform3s(eye, shape.a)
        z = axis / length
        x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        R = np.column_stack([x, np.cross(z, x), z])
        return coal.Capsule(shape.radius, length), coal.Transform3s(R, 0.5 * (shape.a + shape.b))
    if isinstance(shape, g.Box):
        return coal.Box(*shape.size), coal.Transform3s(shape.pose[:3, :3], shape.pose[:3, 3])
    return coal.Halfspace(shape.normal, float(shape.normal @ shape.point)), coal.Transform3s(eye, np.zeros(3))


def coal_distance(a: g.Shape, b: g.Shape) -> float:
    req = coal.DistanceRequest()
    req.gjk_tolerance = 1e-10
    req.epa_tolerance = 1e-10
    req.gjk_max_iterations = 1000
    req.epa_max_iterations = 1000
    res = coal.DistanceResult()
    (ga, ta), (gb, tb) = _coal(a), _coal(b)
    return float(coal.distance(ga, ta, gb, tb, req, res))


def point_distance(p: np.ndarray, shape: g.Shape) -> float:
    """Signed distance of a point to a shape (a sphere of radius 0 against it)."""
    return g.distance(g.Sphere(p, 0.0), shape).distance


def _consistent(a: g.Shape, b: g.Shape, r: g.Distance) -> None:
    assert np.isfinite(r.distance)
    assert abs(np.linalg.norm(r.normal) - 1.0) < 1e-12
    np.testing.assert_allclose(r.point_b - r.point_a, r.distance * r.normal, atol=1e-9)
    assert abs(point_distance(r.point_a, a)) < 1e-9
    assert abs(point_distance(r.point_b, b)) < 1e-9


@SETTINGS
@given(solids(), solids())
def test_solid_pairs_match_coal(a: g.Shape, b: g.Shape) -> None:
    r = g.distance(a, b)
    ref = coal_distance(a, b)
    assume(abs(ref) < 10.0)  # coal answers -DBL_MAX for some shapes of size zero
    assert abs(r.distance - ref) < 1e-6, (r.distance, ref)


@SETTINGS
@given(planes(), solids())
def test_plane_pairs_match_coal(p: g.Plane, s: g.Shape) -> None:
    ref = coal_distance(s, p)
    assume(abs(ref) < 10.0)
    assert abs(g.distance(p, s).distance - ref) < 1e-9
    assert abs(g.distance(s, p).distance - ref) < 1e-9


@SETTINGS
@given(solids(), solids())
def test_points_and_normal_are_consistent(a: g.Shape, b: g.Shape) -> None:
    _consistent(a, b, g.distance(a, b))


@SETTINGS
@given(planes(), solids())
def test_plane_points_and_normal_are_consistent(p: g.Plane, s: g.Shape) -> None:
    _consistent(p, s, g.distance(p, s))
    _consistent(s, p, g.distance(s, p))


@SETTINGS
@given(solids(), solids())
def test_swapping_the_pair_flips_the_normal(a: g.Shape, b: g.Shape) -> None:
    ab, ba = g.distance(a, b), g.distance(b, a)
    assert abs(ab.distance - ba.distance) < 1e-9
    if ab.distance > 1e-9:  # apart: the closest pair is unique up to a set of equal distance
        np.testing.assert_allclose(ab.normal, -ba.normal, atol=1e-6)
