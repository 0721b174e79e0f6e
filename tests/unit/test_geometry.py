"""dlsik.geometry: hand-computed distances, the shapes' validation and the Scene."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dlsik
from dlsik import geometry as g
from dlsik.errors import InputError, NonFiniteError, RangeError, ShapeError, UnknownNameError


def _pose(xyz=(0.0, 0.0, 0.0), angle_z: float = 0.0) -> np.ndarray:
    c, s = math.cos(angle_z), math.sin(angle_z)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = xyz
    return T


def test_parallel_capsules_overlapping_in_length() -> None:
    r = g.distance(g.Capsule([0, 0, 0], [1, 0, 0], 0.1), g.Capsule([0.5, 0.3, 0], [2, 0.3, 0], 0.05))
    assert r.distance == pytest.approx(0.15, abs=1e-15)
    np.testing.assert_allclose(r.normal, [0, 1, 0], atol=1e-15)
    assert 0.5 <= r.point_a[0] <= 1.0


def test_parallel_capsules_end_to_end() -> None:
    r = g.distance(g.Capsule([0, 0, 0], [1, 0, 0], 0.1), g.Capsule([3, 0, 0], [2, 0, 0], 0.1))
    assert r.distance == pytest.approx(0.8, abs=1e-15)
    np.testing.assert_allclose(r.point_a, [1.1, 0, 0], atol=1e-15)


def test_crossing_capsules_take_the_common_perpendicular() -> None:
    r = g.distance(g.Capsule([-1, 0, 0], [1, 0, 0], 0.1), g.Capsule([0, -1, 0], [0, 1, 0], 0.2))
    assert r.distance == pytest.approx(-0.3, abs=1e-15)
    assert abs(abs(r.normal[2]) - 1.0) < 1e-15  # x cross y


def test_concentric_spheres_get_a_unit_normal() -> None:
    r = g.distance(g.Sphere([1, 2, 3], 0.5), g.Sphere([1, 2, 3], 0.25))
    assert r.distance == -0.75
    assert np.linalg.norm(r.normal) == pytest.approx(1.0)


def test_zero_length_capsule_is_a_sphere() -> None:
    a = g.distance(g.Capsule([0, 0, 0], [0, 0, 0], 0.3), g.Sphere([1, 0, 0], 0.2)).distance
    assert a == pytest.approx(0.5, abs=1e-15)


def test_sphere_inside_a_box_is_minus_the_depth() -> None:
    box = g.Box(_pose(), [2.0, 1.0, 4.0])
    r = g.distance(g.Sphere([0.0, 0.3, 0.0], 0.1), box)
    assert r.distance == pytest.approx(-(0.2 + 0.1), abs=1e-15)
    np.testing.assert_allclose(r.normal, [0, -1, 0], atol=1e-15)  # from the sphere out to the face


def test_box_edge_to_edge() -> None:
    a = g.Box(_pose(), [1, 1, 1])
    b = g.Box(_pose((2, 0, 0), math.pi / 4), [1, 1, 1])
    # b's vertex-edge along x at 2 - sqrt(2)/2; a's face at 0.5
    assert g.distance(a, b).distance == pytest.approx(1.5 - math.sqrt(0.5), abs=1e-14)


def test_boxes_face_overlap_is_minus_the_depth() -> None:
    a = g.Box(_pose(), [1, 1, 1])
    b = g.Box(_pose((0.9, 0.2, 0.0), 0.0), [1, 1, 1])
    r = g.distance(a, b)
    assert r.distance == pytest.approx(-0.1, abs=1e-14)
    np.testing.assert_allclose(r.normal, [1, 0, 0], atol=1e-14)


def test_flat_box_against_a_capsule() -> None:
    plate = g.Box(_pose((0, 0, 1)), [1, 1, 0])
    r = g.distance(plate, g.Capsule([0, 0, 0], [0.2, 0.2, 0.5], 0.1))
    assert r.distance == pytest.approx(0.4, abs=1e-15)


def test_capsule_through_a_box() -> None:
    box = g.Box(_pose(), [1, 1, 1])
    r = g.distance(box, g.Capsule([0.2, -2, 0], [0.2, 2, 0], 0.05))
    assert r.distance == pytest.approx(-(0.3 + 0.05), abs=1e-14)  # out through the x face
    np.testing.assert_allclose(r.normal, [1, 0, 0], atol=1e-14)


def test_plane_against_a_tilted_box() -> None:
    table = g.Plane([0, 0, 0], [0, 0, 2.0])
    box = g.Box(_pose((0, 0, 1), math.pi / 4), [1, 1, 1])
    assert g.distance(table, box).distance == pytest.approx(0.5, abs=1e-15)


def test_opposite_planes_have_a_gap() -> None:
    r = g.distance(g.Plane([0, 0, 0], [0, 0, 1]), g.Plane([0, 0, 2], [0, 0, -1]))
    assert r.distance == 2.0


def test_crossing_planes_are_refused() -> None:
    with pytest.raises(InputError, match="half-spaces overlap without bound"):
        g.distance(g.Plane([0, 0, 0], [0, 0, 1]), g.Plane([0, 0, 0], [1, 0, 0]))


@pytest.mark.parametrize(
    "make, error, match",
    [
        (lambda: g.Sphere([0, 0, 0], -0.1), InputError, "radius: expected a number >= 0"),
        (lambda: g.Sphere([0, np.nan, 0], 0.1), NonFiniteError, "center: expected finite values"),
        (lambda: g.Capsule([0, 0, 0], [0, 0, np.inf], 0.1), NonFiniteError, "b: expected finite"),
        (lambda: g.Capsule([0, 0], [0, 0, 1], 0.1), ShapeError, r"a: expected shape \(3,\)"),
        (lambda: g.Box(np.eye(4), [1, -1, 1]), InputError, "size: expected side lengths >= 0"),
        (lambda: g.Box(np.eye(3), [1, 1, 1]), ShapeError, "pose: expected shape"),
        (lambda: g.Plane([0, 0, 0], [0, 0, 0]), InputError, "normal: expected a vector of length"),
        (lambda: g.Sphere([1e7, 0, 0], 0.1), RangeError, r"center: expected values within \+-1e\+06"),
        (lambda: g.Sphere([0, 0, 0], math.nan), NonFiniteError, "radius: expected a finite number"),
    ],
)
def test_bad_shapes_raise_naming_the_argument(make, error, match) -> None:
    with pytest.raises(error, match=match):
        make()


def test_distance_refuses_a_non_shape() -> None:
    with pytest.raises(InputError, match="b: expected a dlsik.geometry shape"):
        g.distance(g.Sphere([0, 0, 0], 1.0), (0, 0, 0))


def test_scene_moves_and_updates_in_place() -> None:
    scene = dlsik.Scene({"ball": g.Sphere([1, 0, 0], 0.1), "table": g.Plane([0, 0, 0], [0, 0, 1])})
    kinds, rows = scene.arrays()
    scene.move("ball", _pose((0, 1, 0)))
    np.testing.assert_allclose(scene.shape("ball").center, [1, 1, 0])
    scene.update("table", g.Box(_pose(), [1, 1, 1]))
    assert scene.arrays()[1] is rows and scene.arrays()[0] is kinds  # the same arrays, written in place
    assert kinds[1] == 2 and rows[1, 12] == 0.5


def test_scene_move_rotates_about_the_given_frame() -> None:
    scene = dlsik.Scene({"bar": g.Capsule([1, 0, 0], [2, 0, 0], 0.1)})
    scene.move("bar", _pose(angle_z=math.pi / 2))
    np.testing.assert_allclose(scene.shape("bar").a, [0, 1, 0], atol=1e-15)
    scene.move("bar", _pose((0, 0, 1)))  # poses are not chained: each is from the given shape
    np.testing.assert_allclose(scene.shape("bar").a, [1, 0, 1], atol=1e-15)


def test_scene_unknown_name_lists_the_obstacles() -> None:
    scene = dlsik.Scene({"ball": g.Sphere([1, 0, 0], 0.1), "table": g.Plane([0, 0, 0], [0, 0, 1])})
    with pytest.raises(UnknownNameError, match="unknown obstacle 'cup'; obstacles: ball, table"):
        scene.move("cup", np.eye(4))
    with pytest.raises(UnknownNameError, match="obstacles: ball, table"):
        scene.update("cup", g.Sphere([0, 0, 0], 1.0))


def test_scene_refuses_a_non_shape() -> None:
    with pytest.raises(InputError, match=r"shapes\['ball'\]: expected a dlsik.geometry shape"):
        dlsik.Scene({"ball": [0, 0, 0]})
