"""The IK log error with the target's quaternion computed once equals the spatial one bit for bit."""

from __future__ import annotations

import numpy as np

from dlsik import spatial
from dlsik.ik._log_error import log_error_to, target_quaternion


def _poses(rng: np.random.Generator, count: int) -> np.ndarray:
    out = np.empty((count, 4, 4))
    for k in range(count):
        q = rng.normal(size=4)
        out[k] = np.eye(4)
        out[k, :3, :3] = spatial.matrix_from_quat(q / np.linalg.norm(q))
        out[k, :3, 3] = rng.normal(size=3)
    return out


def test_log_error_to_equals_the_log_pose_error_bit_for_bit() -> None:
    rng = np.random.default_rng(11)
    T, T_des = _poses(rng, 400), _poses(rng, 400)
    T_des[:50] = T[:50]  # no error: theta = 0
    T_des[50:100, :3, :3] = T[50:100, :3, :3] @ np.diag([1.0, -1.0, -1.0])
    flips = 0
    for a, b in zip(T, T_des):
        ref, got = np.empty(6), np.empty(6)
        spatial._nb_log_pose_error(a, b, ref)
        qd = target_quaternion(b)
        log_error_to(a, b, *qd, got)
        assert got.tobytes() == ref.tobytes()
        qa = spatial.quat_from_matrix(a[:3, :3])
        flips += float(np.dot(qa, qd)) < 0.0
    assert flips > 0  # the short-way branch ran
