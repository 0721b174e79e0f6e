"""dlsik: singularity-robust inverse kinematics by damped least squares.

See the README for a tour; ``dlsik --help`` for the command line.
"""

from dlsik.errors import (
    DlsikError,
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
from dlsik.trajectory import Trajectory
from dlsik import reach

__version__ = "0.1.0"

__all__ = [
    "DlsikError",
    "InputError",
    "ModelError",
    "NonFiniteError",
    "ShapeError",
    "UnknownNameError",
    "UrdfError",
    "Joint",
    "Robot",
    "list_robots",
    "load_robot",
    "solve_ik",
    "solve_ik_batch",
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
    "Trajectory",
    "reach",
    "__version__",
]
