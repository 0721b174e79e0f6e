"""Properties of the damping schedules over their parameters (hypothesis)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dlsik.damping import SigmaBand, VelocityBound

SETTINGS = settings(derandomize=True, deadline=None, max_examples=80)
positive = st.floats(1e-4, 1.0)


@SETTINGS
@given(positive, positive, st.floats(0.0, 2.0), st.floats(0.0, 2.0))
def test_band_is_monotone_zero_outside_and_bounded(eps: float, lam_max: float, a: float, b: float) -> None:
    sched = SigmaBand(eps=eps, lam_max=lam_max)
    lo, hi = sorted((a, b))
    assert sched.lam2([lo]) >= sched.lam2([hi])
    assert 0.0 <= sched.lam2([lo]) <= lam_max**2
    if lo >= eps:
        assert sched.lam2([lo]) == 0.0
    # Lipschitz (continuity, in particular at eps): |d lam^2 / ds| <= 2 lam_max^2 / eps
    assert abs(sched.lam2([lo]) - sched.lam2([hi])) <= 2 * lam_max**2 / eps * (hi - lo) * (1 + 1e-9) + 1e-300


@SETTINGS
@given(positive, positive)
def test_band_gain_never_exceeds_the_closed_form(eps: float, lam_max: float) -> None:
    sched = SigmaBand(eps=eps, lam_max=lam_max)
    s = np.linspace(1e-9, 2 * eps, 401)
    lam2 = np.array([sched.lam2([x]) for x in s])
    assert np.max(s / (s**2 + lam2)) <= sched.max_gain * (1 + 1e-9)


@SETTINGS
@given(st.floats(1e-3, 10.0), st.floats(0.0, 10.0), st.floats(0.0, 5.0))
def test_velocity_bound_gain_at_most_one_over_d(qd_max: float, v_norm: float, s_min: float) -> None:
    lam2 = VelocityBound(qd_max).lam2([s_min], v_norm=v_norm)
    if v_norm == 0.0:
        assert lam2 == 0.0
        return
    d = v_norm / qd_max
    s = np.linspace(s_min, s_min + 5.0, 501)
    gain = np.where(s > 0, s / np.where(s**2 + lam2 > 0, s**2 + lam2, 1.0), 0.0)
    assert np.max(gain) <= (1.0 / d) * (1 + 1e-9)
