"""The methods compared on every scenario, their variants, and the parameters they share.

Every base method of :data:`METHODS` runs in four variants (docs/reproduction.md, "Methods"):
closed loop (its plain name), open loop (``-open``: no feedback, K = 0), with the robot's
joint limits enforced (``-limited``) and both (``-open-limited``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from dlsik import damping
from dlsik.inverse import DampedInverse
from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration
from dlsik.validation import check_choice

__all__ = [
    "Parameters",
    "Method",
    "Run",
    "METHODS",
    "BASE_NAMES",
    "METHOD_NAMES",
    "VARIANT_SUFFIXES",
    "get_method",
    "get_run",
    "weights",
    "REASONS",
]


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
    weighted_band_scale: float | None = None
    delay_samples: int = 0
    encoder_resolution: float = 0.0
    q_noise: float = 0.0
    acceleration_limit: float = 0.0
    hardware_seed: int = 0

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


REASONS: dict[str, str] = {
    "eps_band": "narrow enough to leave most of the path undamped, wide enough to be entered several hundred "
    "samples before the closest approach (the measured band widths are in the report)",
    "lam_max": "lam_max = eps gives the worst-case gain 1/eps (docs/theory.md), 25 for eps = 0.04",
    "lam_small": "gain up to 1/(2 lam) = 50: accurate but, near the singularity, faster than the limits",
    "lam_large": "gain at most 3.3: safe everywhere, but it damps every direction all the time",
    "k_p": "1/k = 10 ms error time constant; dt k = 0.1, inside the discrete stability limit 2 and "
    "without overshoot (dt k <= 1)",
    "k_o": "the same gain for orientation; the quaternion error's vector part converges at about k_o / 2 "
    "for small errors (the measured rates are in the report)",
    "dt": "1 kHz, a usual servo rate for CLIK",
    "qd_max": "bound on the 2-norm of the joint speeds divided by their limits, |W_q dq| <= qd_max: 1 is "
    "the largest value that guarantees every joint within its own limit",
    "beta": "isotropic floor of the filtered inverse, beta^2 = 1e-6 << lam_max^2",
    "weight_low": "the de-weighted coordinates count 10x less in the damped fit; the weighted method's band "
    "and lam_max are scaled by the same factor, since the weights shrink the singular values",
    "settle_time": "after leaving the band the feedback removes the recovered error; samples within this "
    "time of an exit count as neither inside nor outside (the residual ratio it leaves is "
    "measured in the report)",
    "orientation_error": "the quaternion error (vector part of Q_d Q^-1); a departure from the paper's time, "
    "whose CLIK used the angle-axis error (both are judged for C1)",
    "delay_samples": "--hardware only: samples of command delay (0: the hardware set's default, 1)",
    "encoder_resolution": "--hardware only: encoder quantum of q [rad] (0: the default 2 pi / 2^17)",
    "q_noise": "--hardware only: standard deviation of the noise on the measured q [rad] (0: the default 2e-5)",
    "acceleration_limit": "--hardware only: joint acceleration limit, x the speed limit per second [1/s] (0: the "
    "default 10)",
    "hardware_seed": "--hardware only: seed of the noise",
    "weighted_band_scale": "the weighted method's eps and lam_max are the band's x this factor; unset (default): x "
    "weight_low (the weights shrink the de-weighted singular values by that factor); C3 is judged at "
    "weight_low, sqrt(weight_low) and 1",
}

Builder = Callable[[Parameters, Any], DampedInverse]


@dataclass(frozen=True)
class Method:
    """One base method: how to build its inverse, and whether its estimator is the exact SVD."""

    name: str
    description: str
    exact_estimator: bool
    build: Builder


@dataclass(frozen=True)
class Run:
    """A method in one variant: closed or open loop, joint limits enforced or not."""

    method: Method
    feedback: bool
    limited: bool

    @property
    def name(self) -> str:
        return self.method.name + ("" if self.feedback else "-open") + ("-limited" if self.limited else "")

    @property
    def exact_estimator(self) -> bool:
        return self.method.exact_estimator


def _band(p: Parameters, scale: float = 1.0) -> damping.SigmaBand:
    return damping.SigmaBand(eps=p.eps_band * scale, lam_max=p.lam_max * scale)


def _pinv(p: Parameters, sc: Any) -> DampedInverse:
    return DampedInverse(schedule=damping.Constant(0.0), estimator=ExactSVD())


def weights(p: Parameters, sc: Any) -> np.ndarray:
    """Task weights (6,) of the ``weighted`` method: ``weight_low`` on the de-weighted block."""
    w = np.ones(6)
    if sc.deweighted == "orientation":
        w[3:] = p.weight_low
    else:
        w[:3] = p.weight_low
    return w


METHODS: tuple[Method, ...] = (
    Method("pinv", "truncated pseudoinverse", True, _pinv),
    Method(
        "dls-constant-small",
        "DLS, constant lam = lam_small",
        True,
        lambda p, sc: DampedInverse(schedule=damping.Constant(p.lam_small), estimator=ExactSVD()),
    ),
    Method(
        "dls-constant-large",
        "DLS, constant lam = lam_large",
        True,
        lambda p, sc: DampedInverse(schedule=damping.Constant(p.lam_large), estimator=ExactSVD()),
    ),
    Method(
        "dls-band-exact",
        "band damping on the exact s_min (full SVD each cycle)",
        True,
        lambda p, sc: DampedInverse(schedule=_band(p), estimator=ExactSVD()),
    ),
    Method(
        "dls-band-online",
        "band damping on the on-line two-value estimate (inverse iteration, our "
        "reconstruction of the paper's estimator)",
        False,
        lambda p, sc: DampedInverse(schedule=_band(p), estimator=InverseIteration(count=2, certify=0.0)),
    ),
    Method(
        "dls-band-online-1",
        "band damping on the on-line one-value estimate",
        False,
        lambda p, sc: DampedInverse(schedule=_band(p), estimator=InverseIteration(count=1, certify=0.0)),
    ),
    Method(
        "dls-band-isvd",
        "band damping on the incremental SVD (Maciejewski & Klein)",
        False,
        lambda p, sc: DampedInverse(schedule=_band(p), estimator=IncrementalSVD()),
    ),
    Method(
        "filtered",
        "numerical filtering: the two estimated directions with s < eps damped, floor beta",
        False,
        lambda p, sc: DampedInverse(
            schedule=_band(p), estimator=InverseIteration(count=2, certify=0.0), mode="filtered", beta=p.beta
        ),
    ),
    Method(
        "filtered-1",
        "numerical filtering on the one-value estimate (only u_m damped), floor beta",
        False,
        lambda p, sc: DampedInverse(
            schedule=_band(p), estimator=InverseIteration(count=1, certify=0.0), mode="filtered", beta=p.beta
        ),
    ),
    Method(
        "weighted",
        "weighted DLS, band (eps and lam_max x weighted_band_scale, default weight_low) on the "
        "two-value estimate of W J",
        False,
        lambda p, sc: DampedInverse(
            schedule=_band(p, p.weight_low if p.weighted_band_scale is None else p.weighted_band_scale),
            estimator=InverseIteration(count=2, certify=0.0), weights=weights(p, sc)
        ),
    ),
    Method(
        "velocity-bound",
        "least damping with |W_q dq| <= qd_max, W_q = diag(1/limit) (Deo & Walker), exact SVD",
        True,
        lambda p, sc: DampedInverse(
            schedule=damping.OptimalVelocityBound(p.qd_max),
            estimator=ExactSVD(),
            joint_weights=1.0 / sc.robot.velocity_limits,
        ),
    ),
)
BASE_NAMES: tuple[str, ...] = tuple(m.name for m in METHODS)
VARIANT_SUFFIXES: tuple[str, ...] = ("", "-open", "-limited", "-open-limited")
METHOD_NAMES: tuple[str, ...] = tuple(m + s for s in VARIANT_SUFFIXES for m in BASE_NAMES)


def get_method(name: str) -> Method:
    """The base method ``name``; the message lists the methods there are."""
    check_choice(name, "method", BASE_NAMES)
    return METHODS[BASE_NAMES.index(name)]


def get_run(name: str) -> Run:
    """The run ``name`` (a base method and a variant suffix, see :data:`METHOD_NAMES`)."""
    check_choice(name, "method", METHOD_NAMES)
    limited = name.endswith("-limited")
    base = name.removesuffix("-limited")
    feedback = not base.endswith("-open")
    return Run(get_method(base.removesuffix("-open")), feedback, limited)
