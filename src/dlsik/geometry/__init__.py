"""Geometry: world-placed primitive shapes and their exact distances (compiled kernels).

This layer sits above :mod:`dlsik.spatial` and below the robot model; it never sees a robot.
Shapes: :class:`Sphere`, :class:`Capsule`, :class:`Box`, :class:`Plane` (a solid half-space).
:func:`distance` gives the signed distance, the closest points and the normal of any pair;
:class:`Scene` holds named obstacles in one float array that the kernels read;
:func:`load_scene` reads one from a small JSON or YAML obstacle file (:mod:`dlsik.geometry.files`).
"""

from dlsik.geometry.distance import Distance, distance
from dlsik.geometry.files import load_scene, scene_from_dict, scene_to_dict
from dlsik.geometry.scene import Scene
from dlsik.geometry.shapes import Box, Capsule, Plane, Shape, Sphere

__all__ = ["Sphere", "Capsule", "Box", "Plane", "Shape", "Distance", "distance", "Scene", "load_scene", "scene_from_dict",
           "scene_to_dict"]

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
