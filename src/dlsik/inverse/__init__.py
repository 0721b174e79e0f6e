"""The singularity-robust inverse: matrices in, joint velocity out (docs/theory.md sections 1-3).

- :class:`DampedInverse` / :class:`DlsStep`: (weighted, filtered) damped least squares with
  the damping scheduled on an on-line estimate of the smallest singular values;
- :func:`pinv`: the truncated pseudoinverse;
- :func:`sdls_step`: selectively damped least squares (Buss & Kim 2005);
- :class:`DecoupledInverse`: the arm/wrist split of a spherical-wrist arm.
"""

from dlsik.inverse.decoupled import DecoupledInverse, DecoupledStep
from dlsik.inverse.dls import DampedInverse, DlsStep
from dlsik.inverse.pinv import pinv
from dlsik.inverse.sdls import sdls_step

__all__ = ["DampedInverse", "DlsStep", "DecoupledInverse", "DecoupledStep", "pinv", "sdls_step"]

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
