"""The scene data the page draws is dlsik's own kinematics, sample for sample."""

from __future__ import annotations

import dataclasses

import numpy as np

import dlsik
from dlsik.view._content import single_run
from dlsik.view._scene import DEFAULT_EPS_BAND, recording_scene, thinned


def _matrices(flat: list[list[float]]) -> np.ndarray:
    """Column-major (K, 16) lists back to (K, 4, 4) matrices."""
    return np.swapaxes(np.array(flat, dtype=float).reshape(-1, 4, 4), 1, 2)


def test_frames_are_the_robot_frames(irb2000: dlsik.Robot, wrist_run: dlsik.Recording) -> None:
    scene = recording_scene(irb2000, wrist_run, name="run", eps_band=0.04)
    k = len(wrist_run) // 3
    frames = _matrices(scene["frames"][k])
    np.testing.assert_allclose(frames[0], irb2000.base, atol=1e-5)
    np.testing.assert_allclose(frames[1:], irb2000.frames(wrist_run.q[k]), atol=1e-5)
    np.testing.assert_allclose(frames[-1], irb2000.fk(wrist_run.q[k]), atol=1e-5)


def test_the_ellipsoid_is_that_of_the_linear_jacobian(irb2000: dlsik.Robot, wrist_run: dlsik.Recording) -> None:
    scene = recording_scene(irb2000, wrist_run, name="run", eps_band=0.04)
    k = int(np.argmin(wrist_run.sigma_min))
    M = np.array(scene["ellipsoid"][k], dtype=float).reshape(3, 3).T  # maps the unit sphere onto it
    Jv = irb2000.jacobian(wrist_run.q[k])[:3]
    np.testing.assert_allclose(M @ M.T, Jv @ Jv.T, atol=1e-4)


def test_signals_are_the_recording_s(irb2000: dlsik.Robot, wrist_run: dlsik.Recording) -> None:
    s = recording_scene(irb2000, wrist_run, name="run", eps_band=0.04)["signals"]
    np.testing.assert_allclose(s["sigma_min"], wrist_run.sigma_min, rtol=1e-5)
    np.testing.assert_allclose(s["lam2"], wrist_run.lam2, rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(s["position_error"], wrist_run.position_error_norm, rtol=1e-5)
    np.testing.assert_allclose(s["target"], wrist_run.pose_des[:, :3, 3], atol=1e-6)


def test_long_runs_are_thinned_evenly_keeping_both_ends() -> None:
    idx = thinned(10_001, 1000)
    assert len(idx) == 1000 and idx[0] == 0 and idx[-1] == 10_000
    assert np.ptp(np.diff(idx)) <= 1
    np.testing.assert_array_equal(thinned(7, 1000), np.arange(7))


def test_the_band_is_the_given_one_else_the_run_s_own_else_the_default(irb2000: dlsik.Robot,
                                                                      wrist_run: dlsik.Recording) -> None:
    @dataclasses.dataclass(frozen=True)
    class Banded(dlsik.Recording):  # a recording that records its band (a later format may)
        eps_band: float = 0.01

    banded = Banded(**{f.name: getattr(wrist_run, f.name) for f in dataclasses.fields(dlsik.Recording)})
    shown = lambda rec, eps: single_run(irb2000, recording=rec, ik=None, targets=None, q=None,
                                        eps_band=eps)[0]["scene"]["eps_band"]
    assert shown(banded, None) == 0.01
    assert shown(banded, 0.05) == 0.05
    assert shown(wrist_run, None) == DEFAULT_EPS_BAND == 0.04
