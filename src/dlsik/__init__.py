"""dlsik: singularity-robust inverse kinematics by damped least squares.

See the README for a tour; ``dlsik --help`` for the command line.
"""

from dlsik.errors import (
    ConcurrentUseError,
    DlsikError,
    RangeError,
    InputError,
    ModelError,
    NonFiniteError,
    ShapeError,
    UnknownNameError,
    UrdfError,
)
from dlsik.model import Joint, Robot
from dlsik.model.registry import list_robots, load_robot
from dlsik.ik import BatchIKResult, IKResult, solve_ik, solve_ik_batch
from dlsik import damping, singular
from dlsik.inverse import DampedInverse, DlsStep, pinv
from dlsik.clik import Clik, ClikStep, Recording, track
from dlsik.clik import JointLimits
from dlsik.clik.collision import Collision
from dlsik import tasks
from dlsik.trajectory import Trajectory
from dlsik import reach

__version__ = "0.1.0"


def __getattr__(name: str) -> object:
    # dlsik.view, the 3D web viewer, is imported on first use: `import dlsik` stays light.
    # The package is callable: dlsik.view(robot, recording=...) is dlsik.view.view(...).
    if name == "view":
        import dlsik.view as view_package

        return view_package
    # the geometry layer and its Scene, on first use (their kernels compile only when called)
    if name == "geometry":
        import dlsik.geometry as geometry_package

        return geometry_package
    if name == "Scene":
        from dlsik.geometry import Scene

        return Scene
    # every solution of one target (dlsik.ik.all), on first use
    if name == "solve_ik_all":
        from dlsik.ik.all import solve_ik_all

        return solve_ik_all
    raise AttributeError(f"module 'dlsik' has no attribute {name!r}")


def __dir__() -> list[str]:
    # the public names (with the lazy ones above), the dunders and the loaded layers; not the
    # helpers imported to build them (dlsik._namespace)
    from dlsik._namespace import public_dir

    return public_dir(__name__)()


__all__ = [
    "DlsikError",
    "InputError",
    "ModelError",
    "NonFiniteError",
    "ShapeError",
    "UnknownNameError",
    "UrdfError",
    "RangeError",
    "ConcurrentUseError",
    "Joint",
    "Robot",
    "list_robots",
    "load_robot",
    "solve_ik",
    "solve_ik_batch",
    "solve_ik_all",
    "IKResult",
    "BatchIKResult",
    "DampedInverse",
    "DlsStep",
    "pinv",
    "damping",
    "singular",
    "Clik",
    "ClikStep",
    "Recording",
    "track",
    "JointLimits",
    "Collision",
    "tasks",
    "Trajectory",
    "view",
    "geometry",
    "Scene",
    "reach",
    "__version__",
]
