"""Robot models: the immutable :class:`Robot` (a chain) and :class:`TreeRobot` (a tree), DH and URDF builders, compiled kinematics."""

from dlsik.model.joint import Joint
from dlsik.model.robot import Robot
from dlsik.model.tree import TreeRobot
from dlsik.model.urdf import UrdfWarning

__all__ = ["Joint", "Robot", "TreeRobot", "UrdfWarning"]

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
