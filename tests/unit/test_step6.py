"""The straight-line LM step of a 6-joint arm (ik/_step6.py): its text and its answers."""

from __future__ import annotations

import inspect

import numpy as np

from dlsik.ik import _kernels as K
from dlsik.ik import _step6


def test_joint_step6_is_the_text_its_generator_writes() -> None:
    text = inspect.getsource(_step6)
    start = text.index("def joint_step6(")
    end = text.index("\n\n\ndef source(")
    assert text[start:end + 1] == _step6.source()


def test_joint_step6_gives_the_loop_steps_bits() -> None:
    rng = np.random.default_rng(3)
    for lam in (1e-12, 1e-3, 0.1, 10.0):
        J = rng.normal(size=(6, 6))
        e = rng.normal(size=6)
        w = rng.uniform(0.05, 1.0, size=6)
        g_loop = np.empty(6)
        K._joint_step(J, e, w, 6, 6, lam, np.empty((6, 6)), g_loop, np.empty(6))
        g_line = np.full(6, np.nan)
        _step6.joint_step6(J, e, w, lam, g_line)
        np.testing.assert_array_equal(g_line, g_loop)
        # and it is the LM step: (J^T W J + lam I) g = J^T W e
        A = J.T @ np.diag(w) @ J + lam * np.eye(6)
        np.testing.assert_allclose(A @ g_line, J.T @ (w * e), rtol=1e-9, atol=1e-9 * np.abs(J.T @ (w * e)).max())
