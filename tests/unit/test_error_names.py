"""A position error that is one number and one that is a series have names that say which.

``IKResult.position_error_norm`` is a number [m], a tracking ``Recording`` has
``position_error_norm`` (N,) and ``position_error_vector`` (N, 3); a ``ClikStep`` has
``position_error_vector`` (3,). The first names (``position_error``) keep working.
"""

from __future__ import annotations

import numpy as np
from recording_files import N, small_recording

from dlsik import BatchIKResult, ClikStep, IKResult


def _ik(error: float) -> IKResult:
    return IKResult(q=np.zeros(3), success=True, position_error=error, rotation_error=0.0, iterations=1,
                    restarts=0, reason="converged", elapsed=0.0)


def test_ik_result_has_a_scalar_norm_and_keeps_its_first_name() -> None:
    res = _ik(2.5e-7)
    assert isinstance(res.position_error_norm, float) and res.position_error_norm == 2.5e-7
    assert res.position_error == 2.5e-7  # the first name, kept
    assert "position_error" in res.to_dict()  # JSON keys unchanged


def test_batch_result_has_one_norm_per_target() -> None:
    errors = np.array([1e-7, 2e-7])
    batch = BatchIKResult(q=np.zeros((2, 3)), success=np.ones(2, bool), position_error=errors,
                          rotation_error=np.zeros(2), iterations=np.ones(2, int), restarts=np.zeros(2, int),
                          reason=("converged", "converged"), elapsed=0.0)
    assert batch.position_error_norm.shape == (2,) and batch.position_error_norm is batch.position_error
    assert batch[1].position_error_norm == 2e-7


def test_recording_has_a_vector_series_and_a_norm_series() -> None:
    rec = small_recording()
    assert rec.position_error_vector.shape == (N, 3)
    assert rec.position_error_vector is rec.position_error  # the first name, kept (and the file's key)
    np.testing.assert_allclose(rec.position_error_norm, np.linalg.norm(rec.position_error_vector, axis=1))


def test_clik_step_has_the_vector() -> None:
    step = ClikStep(dq=np.zeros(3), error=np.arange(6.0), solve=None)
    np.testing.assert_array_equal(step.position_error_vector, [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(step.position_error, step.position_error_vector)
