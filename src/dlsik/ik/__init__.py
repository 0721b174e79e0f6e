"""Position-level inverse kinematics: :func:`solve_ik`, :func:`solve_ik_batch` (docs/theory.md section 6)."""

from dlsik.ik.result import BatchIKResult, IKResult
from dlsik.ik.solve import DEFAULTS, solve_ik, solve_ik_batch

__all__ = ["solve_ik", "solve_ik_batch", "IKResult", "BatchIKResult", "DEFAULTS"]

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
