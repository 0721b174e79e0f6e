"""The reproduction: named scenarios built from any 6R arm's geometry, the methods table, the
runner, metrics, sweeps and derived numbers (docs/reproduction.md).

Light on import: ``from dlsik.experiments import runner`` etc. loads the parts.
"""

__all__ = [
    "geometry",
    "paths",
    "scenarios",
    "methods",
    "metrics",
    "runner",
    "sweeps",
    "analysis",
    "reproduction",
    "redundant",
]


def __getattr__(name: str) -> object:
    # the parts load on first use: dlsik.experiments.runner works without an import of its own
    if name in __all__:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
