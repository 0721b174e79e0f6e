"""Reachability and singularity maps of a workspace, on the local cores or a Dask cluster.

``compute(robot, resolution=..., orientations=...) -> ReachMap``; ``load(path)`` reads a map
stored by ``compute(..., out=DIR)``. See docs/reach.md. Dask and Zarr come with the optional
extra ``dlsik[distributed]`` and are imported only when used.
"""

from dlsik.reach.compute import compute
from dlsik.reach.orientations import planar_set, so3_set
from dlsik.reach.result import ReachMap, RunStats, load
from dlsik.reach.settings import TASKS, ReachSettings
from dlsik.reach.errors import MapAccessError, MapBusyError, MapDamagedError, MapMismatchError

__all__ = [
           "TASKS",
           "MapAccessError",
           "MapBusyError",
           "MapDamagedError",
           "MapMismatchError",
           "ReachMap",
           "ReachSettings",
           "RunStats",
           "compute",
           "load",
           "planar_set",
           "so3_set",
]

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
