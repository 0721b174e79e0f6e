"""Decoupled arm/wrist inverse for spherical-wrist arms (Chiaverini & Egeland 1990).

docs/theory.md section 3. With the wrist-centre twist v_w = [dp_e - w x (p_e - p_w); w] the
Jacobian is block lower-triangular [[J11, 0], [J21, J22]] (J11: wrist-centre velocity from
the arm joints, J21/J22: angular velocity from the arm/wrist joints), det J = det J11 det J22:

    dq_arm = J11#(lam_arm) dp_w,    dq_wrist = J22#(lam_wrist) (w - J21 dq_arm),

each block with its own damped inverse (own schedule and sigma estimate), so a wrist
singularity damps only the wrist joints and a shoulder singularity only the arm joints.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.errors import InputError, ShapeError
from dlsik.inverse.dls import DampedInverse, DlsStep
from dlsik.validation import check_array

__all__ = ["DecoupledInverse", "DecoupledStep"]


@dataclass(frozen=True)
class DecoupledStep:
    """dq = [dq_arm; dq_wrist] (n_arm + n_wrist,) and the two blocks' damped steps."""

    dq: FloatArray
    arm: DlsStep
    wrist: DlsStep

    @property
    def sigma_min_est(self) -> float:
        """The smaller of the two blocks' estimated smallest singular values."""
        return min(self.arm.sigma_min_est, self.wrist.sigma_min_est)


class DecoupledInverse:
    """Arm/wrist decoupled damped inverse; matrices in (J11, J21, J22), dq out.

    Args:
        arm: the damped inverse of the 3 x n_arm block J11 (default ``DampedInverse()``).
        wrist: the damped inverse of the 3 x n_wrist block J22 (default ``DampedInverse()``).
    """

    def __init__(self, arm: DampedInverse | None = None, wrist: DampedInverse | None = None) -> None:
        self.arm = DampedInverse() if arm is None else arm
        self.wrist = DampedInverse() if wrist is None else wrist
        for name, inv in (("arm", self.arm), ("wrist", self.wrist)):
            if not isinstance(inv, DampedInverse):
                raise InputError(f"{name}: expected a DampedInverse, got {type(inv).__name__}")
        if self.arm.estimator is self.wrist.estimator:
            raise InputError("wrist: expected its own estimator, got the arm's (estimators hold state)")

    def reset(self) -> None:
        """Reset both blocks' estimators."""
        self.arm.reset()
        self.wrist.reset()

    def solve(self, J11: ArrayLike, J21: ArrayLike, J22: ArrayLike, v: ArrayLike) -> DecoupledStep:
        """dq for the blocks J11 (3, n_arm), J21 (3, n_arm), J22 (3, n_wrist) and v_w (6,).

        v = [dp_w; w]: the wrist-centre linear velocity [m/s] and the angular velocity [rad/s].
        """
        A11 = check_array(J11, "J11", [(3, None)])
        A21 = check_array(J21, "J21", [(3, A11.shape[1])])
        A22 = check_array(J22, "J22", [(3, None)])
        vv = check_array(v, "v", [(6,)])
        if A11.shape[1] < 1 or A22.shape[1] < 1:
            raise ShapeError(f"J11, J22: expected at least one column each, got {A11.shape} and {A22.shape}")
        arm = self.arm.solve(A11, np.ascontiguousarray(vv[:3]))
        w_rest = np.ascontiguousarray(vv[3:] - A21 @ arm.dq)
        wrist = self.wrist.solve(A22, w_rest)
        return DecoupledStep(dq=np.concatenate([arm.dq, wrist.dq]), arm=arm, wrist=wrist)
