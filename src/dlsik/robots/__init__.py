"""The built-in robot models, one module per robot with its parameters and their source.

Each module has ``build() -> dlsik.Robot``; :mod:`dlsik.model.registry` maps names to them.
"""

from __future__ import annotations

__all__ = ["BUILDERS"]

# name -> module under dlsik.robots (imported on first use by the registry)
BUILDERS: dict[str, str] = {
    "irb2000": "dlsik.robots.irb2000",
    "puma560": "dlsik.robots.puma560",
    "irb140": "dlsik.robots.irb140",
    "ur5": "dlsik.robots.ur5",
    "panda": "dlsik.robots.panda",
}

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
