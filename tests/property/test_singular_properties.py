"""Properties of the estimators on matrices sampled near singularity on purpose (hypothesis)."""

from __future__ import annotations

import numpy as np
from _near_singular import near_singular
from hypothesis import given, settings
from hypothesis import strategies as st

from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration

SETTINGS = settings(derandomize=True, deadline=None, max_examples=60)


@SETTINGS
@given(near_singular(), st.integers(0, 2**31 - 1))
def test_estimates_follow_a_small_step(case: tuple[np.ndarray, np.ndarray], seed: int) -> None:
    J, _ = case
    step = 1e-4 * np.random.default_rng(seed).standard_normal(J.shape)
    J1 = J + step
    exact = np.sort(np.linalg.svd(J1, compute_uv=False))
    scale = max(1.0, exact[-1])
    for est in (ExactSVD(), IncrementalSVD(), InverseIteration(1), InverseIteration(2)):
        est.reset(J)
        values = est.update(J1)
        assert np.all(np.isfinite(values)) and np.all(values >= 0.0)
        assert np.all(np.diff(values) >= -1e-12 * scale)  # smallest first
        err = np.max(np.abs(values - exact[: values.shape[0]]))
        # the values move by at most |dJ|_2 (Weyl); a warm-started estimate may lag by that much
        assert err <= 2.0 * np.linalg.norm(step, 2) + 1e-12 * scale
        c = values.shape[0]
        if isinstance(est, InverseIteration) and c < exact.shape[0] and exact[c] - exact[c - 1] > 0.1 * scale:
            assert err <= 1e-6 * scale  # well separated: tracked to high accuracy


@SETTINGS
@given(near_singular())
def test_reset_is_exact(case: tuple[np.ndarray, np.ndarray]) -> None:
    J, _ = case
    exact = np.sort(np.linalg.svd(J, compute_uv=False))
    for est in (ExactSVD(), IncrementalSVD(), InverseIteration(1), InverseIteration(2)):
        values = est.reset(J)
        np.testing.assert_allclose(values, exact[: values.shape[0]], rtol=1e-10, atol=1e-12 * max(1.0, exact[-1]))
