"""The methods compared on every scenario, and the parameters they share (docs/theory.md section 7)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from dlsik import damping
from dlsik.inverse import DampedInverse
from dlsik.singular import ExactSVD, InverseIteration
from dlsik.validation import check_choice

__all__ = ["Parameters", "Method", "METHODS", "METHOD_NAMES", "get_method"]


@dataclass(frozen=True)
class Parameters:
    """Everything a run depends on besides the scenario (reasons: see :data:`REASONS`).

    Units: eps_band [-, as s_min of J, m and rad mixed], lam_* the same; gains [1/s]; dt and
    settle_time [s]; qd_max [-], a bound on |W_q dq| with W_q = diag(1 / speed limit).
    """

    eps_band: float = 0.04
    lam_max: float = 0.04
    lam_small: float = 0.01
    lam_large: float = 0.15
    k_p: float = 100.0
    k_o: float = 100.0
    dt: float = 1e-3
    qd_max: float = 1.0
    beta: float = 1e-3
    weight_low: float = 0.1
    settle_time: float = 0.15
    orientation_error: str = "quaternion"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


REASONS: dict[str, str] = {
    "eps_band": "the band s_min < 0.04 is entered within about 2 deg of q5 = 0 or 4 cm of axis 1: "
                "narrow enough to leave most of the path undamped, wide enough to be entered "
                "several hundred samples before the closest approach",
    "lam_max": "lam_max = eps gives the worst-case gain 1/eps = 25 (docs/theory.md section 2), so a "
               "commanded twist of 0.1 needs at most 2.5 rad/s, just inside the slowest joint limit",
    "lam_small": "gain up to 1/(2 lam) = 50: accurate but, near the singularity, faster than the limits",
    "lam_large": "gain at most 3.3: safe everywhere, but it damps every direction all the time",
    "k_p": "1/k = 10 ms error time constant; dt k = 0.1, far inside the discrete stability limit 2 and "
           "without overshoot (dt k <= 1)",
    "k_o": "the same rate for orientation",
    "dt": "1 kHz, a usual servo rate for CLIK",
    "qd_max": "bound on the 2-norm of the joint speeds divided by their limits, |W_q dq| <= qd_max: 1 is "
              "the largest value that guarantees every joint within its own limit",
    "beta": "isotropic floor of the filtered inverse, beta^2 = 1e-6 << lam_max^2",
    "weight_low": "the de-weighted coordinates count 10x less in the damped fit",
    "settle_time": "after leaving the band the feedback removes the recovered error as exp(-k t): "
                   "after 0.15 s it is below 1e-6 of its size, and only then is a sample 'outside'",
    "orientation_error": "the quaternion error of docs/theory.md section 5",
}


@dataclass(frozen=True)
class Method:
    """One compared method: how to build its inverse, and whether it closes the loop."""

    name: str
    description: str
    feedback: bool
    exact_estimator: bool
    build: Callable[[Parameters, Any], DampedInverse]


def _band(p: Parameters) -> damping.SigmaBand:
    return damping.SigmaBand(eps=p.eps_band, lam_max=p.lam_max)


def _pinv(p: Parameters, sc: Any) -> DampedInverse:
    return DampedInverse(schedule=damping.Constant(0.0), estimator=ExactSVD())


METHODS: tuple[Method, ...] = (
    Method("pinv-open", "truncated pseudoinverse, open loop", False, True, _pinv),
    Method("pinv", "truncated pseudoinverse with CLIK feedback", True, True, _pinv),
    Method("dls-constant-small", "DLS, constant lam = lam_small", True, True,
           lambda p, sc: DampedInverse(schedule=damping.Constant(p.lam_small), estimator=ExactSVD())),
    Method("dls-constant-large", "DLS, constant lam = lam_large", True, True,
           lambda p, sc: DampedInverse(schedule=damping.Constant(p.lam_large), estimator=ExactSVD())),
    Method("dls-band-exact", "band damping on the exact s_min (full SVD each cycle)", True, True,
           lambda p, sc: DampedInverse(schedule=_band(p), estimator=ExactSVD())),
    Method("dls-band-online", "band damping on the on-line two-value estimate (the paper's scheme)", True,
           False, lambda p, sc: DampedInverse(schedule=_band(p), estimator=InverseIteration(count=2))),
    Method("dls-band-online-1", "band damping on the on-line one-value estimate", True, False,
           lambda p, sc: DampedInverse(schedule=_band(p), estimator=InverseIteration(count=1))),
    Method("dls-band-online-open", "band damping on the two-value estimate, open loop", False, False,
           lambda p, sc: DampedInverse(schedule=_band(p), estimator=InverseIteration(count=2))),
    Method("filtered", "numerical filtering: only the estimated directions with s < eps damped, floor beta",
           True, False, lambda p, sc: DampedInverse(schedule=_band(p), estimator=InverseIteration(count=2),
                                                    mode="filtered", beta=p.beta)),
    Method("weighted", "weighted DLS, band damping on the two-value estimate of the weighted Jacobian",
           True, False, lambda p, sc: DampedInverse(schedule=_band(p), estimator=InverseIteration(count=2),
                                                    task_weights=weights(p, sc))),
    Method("velocity-bound", "least damping with |W_q dq| <= qd_max, W_q = diag(1/limit) (Deo & Walker), exact SVD",
           True, True, lambda p, sc: DampedInverse(schedule=damping.OptimalVelocityBound(p.qd_max), estimator=ExactSVD(),
                                                   joint_weights=1.0 / sc.robot.velocity_limits)),
)
METHOD_NAMES: tuple[str, ...] = tuple(m.name for m in METHODS)


def weights(p: Parameters, sc: Any) -> np.ndarray:
    """Task weights (6,) of the ``weighted`` method: ``weight_low`` on the de-weighted block."""
    w = np.ones(6)
    if sc.deweighted == "orientation":
        w[3:] = p.weight_low
    else:
        w[:3] = p.weight_low
    return w


def get_method(name: str) -> Method:
    """The method ``name``; the message lists the methods there are."""
    check_choice(name, "method", METHOD_NAMES)
    return METHODS[METHOD_NAMES.index(name)]
