"""The IRb2000 reproduction: named scenarios, the methods table, the runner, metrics and sweeps.

Light on import: ``from dlsik.experiments import runner`` etc. loads the parts.
"""

__all__ = ["scenarios", "methods", "metrics", "runner", "sweeps"]
