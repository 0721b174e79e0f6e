"""Position-level inverse kinematics: :func:`solve_ik`, :func:`solve_ik_batch` (docs/theory.md section 6);
:func:`solve_ik_all`, every solution of one target (docs/ik_all.md), imported on first use."""

from dlsik.ik.result import BatchIKResult, IKResult
from dlsik.ik.solve import DEFAULTS, solve_ik, solve_ik_batch

__all__ = ["solve_ik", "solve_ik_batch", "solve_ik_all", "IKResult", "BatchIKResult", "DEFAULTS"]


def __getattr__(name: str) -> object:
    if name == "solve_ik_all":
        from dlsik.ik.all import solve_ik_all

        return solve_ik_all
    raise AttributeError(f"module 'dlsik.ik' has no attribute {name!r}")


from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
