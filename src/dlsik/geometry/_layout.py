"""The one float row every geometry kernel reads: a shape's kind and its numbers.

A shape is ``(kind, row)`` with ``row`` a float64 array of :data:`WIDTH` numbers, all in metres
in one frame (the world frame, or a link's frame before it is placed):

===========  ====  ===================================================================
kind         code  row
===========  ====  ===================================================================
sphere       0     ``a`` (3) = ``b`` (3) = centre, ``[6]`` radius (a capsule of length 0)
capsule      1     ``a`` (3) ``[0:3]``, ``b`` (3) ``[3:6]``, ``[6]`` radius
box          2     rotation R (3, 3) row-major ``[0:9]``, centre ``[9:12]``, half sides ``[12:15]``
plane        3     point ``[0:3]``, unit normal ``[3:6]`` (the solid lies behind the normal)
===========  ====  ===================================================================

A sphere is stored as a capsule whose two end points coincide, so one kernel serves both.
"""

from __future__ import annotations

__all__ = ["WIDTH", "SPHERE", "CAPSULE", "BOX", "PLANE", "KIND_NAMES", "OUT_WIDTH"]

WIDTH = 16
SPHERE = 0
CAPSULE = 1
BOX = 2
PLANE = 3
KIND_NAMES = ("sphere", "capsule", "box", "plane")
# a pair's answer: [0] signed distance, [1:4] point on a, [4:7] point on b, [7:10] unit normal a -> b
OUT_WIDTH = 10
