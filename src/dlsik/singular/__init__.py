"""On-line estimates of the smallest singular values of a matrix (docs/theory.md section 4).

Matrices in, numbers out: this layer never sees a robot.

- :class:`ExactSVD`: a full SVD every update (the reference);
- :class:`IncrementalSVD`: warm-started one-sided Jacobi (Maciejewski & Klein 1989);
- :class:`InverseIteration`: inverse iteration on the damped matrix J J^T + lam^2 I, one or
  two values (2x2 Rayleigh-Ritz), reusing the damped solve's factorisation.

Every estimator has ``reset(J)``, ``update(J)`` (the smallest singular values, smallest
first) and ``reseeds`` (how often its self-check forced a full SVD).
"""

from dlsik.singular.estimators import Estimator, ExactSVD, IncrementalSVD, InverseIteration

__all__ = ["Estimator", "ExactSVD", "IncrementalSVD", "InverseIteration"]

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
