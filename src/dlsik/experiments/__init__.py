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
