"""Closed-loop inverse kinematics: :class:`Clik` (one servo cycle), :func:`track` (a whole run)."""

from dlsik.clik.limits import JointLimits
from dlsik.clik.recording import LimitReport, Recording
from dlsik.clik.step import Clik, ClikStep, Inverse, check_gain, default_inverse
from dlsik.clik.track import track

__all__ = ["Clik", "ClikStep", "Inverse", "JointLimits", "LimitReport", "Recording", "default_inverse", "track"]

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
