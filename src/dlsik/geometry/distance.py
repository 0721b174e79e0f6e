"""``dlsik.geometry.distance(a, b)``: signed distance, closest points and normal of two shapes."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import InputError
from dlsik.geometry._kernels import pair_distance
from dlsik.geometry._layout import OUT_WIDTH, PLANE
from dlsik.geometry.shapes import Shape, check_shape

__all__ = ["Distance", "distance"]


@dataclass(frozen=True, eq=False)
class Distance:
    """The answer for a pair of shapes (a, b), in their common frame.

    Attributes:
        distance: signed distance [m]: the gap when they are apart, minus the penetration
            depth (the shortest translation that separates them) when they overlap.
        point_a: (3,) [m] a closest point on a (the deepest point of a inside b when they overlap).
        point_b: (3,) [m] its partner on b; ``point_b - point_a = distance * normal``.
        normal: (3,) unit normal from a to b: moving b along it increases the distance at rate 1.
    """

    distance: float
    point_a: FloatArray
    point_b: FloatArray
    normal: FloatArray


def distance(a: Shape, b: Shape) -> Distance:
    """Signed distance of two shapes, with the closest points and the unit normal.

    Exact to rounding for sphere, capsule and plane pairs; exact up to the rounding of a few
    hundred operations (well within 1e-9 m at robot scale) for pairs with a box (see
    docs/collision.md). Two half-spaces have a distance only when their normals are opposite.

    Raises:
        InputError: a or b is not a shape, or a and b are half-spaces whose normals are not
            opposite (they overlap without bound).
    """
    ka, ga = check_shape(a, "a").encode()
    kb, gb = check_shape(b, "b").encode()
    out = np.empty(OUT_WIDTH)
    pair_distance(ka, ga, kb, gb, out)
    if ka == PLANE and kb == PLANE and out[0] == -math.inf:
        raise InputError("a, b: two half-spaces overlap without bound unless their normals are opposite; "
                         f"got normals {ga[3:6].tolist()} and {gb[3:6].tolist()}")
    point_a, point_b, normal = out[1:4].copy(), out[4:7].copy(), out[7:10].copy()
    for v in (point_a, point_b, normal):
        v.setflags(write=False)
    return Distance(float(out[0]), point_a, point_b, normal)
