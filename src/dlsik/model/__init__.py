"""Robot models: the immutable :class:`Robot` (a chain) and :class:`TreeRobot` (a tree), DH and URDF builders, compiled kinematics."""

from dlsik.model.joint import Joint
from dlsik.model.robot import Robot
from dlsik.model.tree import TreeRobot
from dlsik.model.urdf import UrdfWarning

__all__ = ["Joint", "Robot", "TreeRobot", "UrdfWarning"]
