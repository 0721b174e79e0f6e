"""Robot models: the immutable :class:`Robot`, DH and URDF builders, compiled kinematics."""

from dlsik.model.joint import Joint
from dlsik.model.robot import Robot
from dlsik.model.urdf import UrdfWarning

__all__ = ["Joint", "Robot", "UrdfWarning"]
