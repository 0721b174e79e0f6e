"""Clik (one cycle), track (a run) and Recording: convergence, the law, limits, every error."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik import InputError, NonFiniteError, ShapeError, UnknownNameError
from dlsik.clik import Clik, ClikStep, Recording, track
from dlsik.damping import Constant, SigmaBand
from dlsik.inverse import DampedInverse
from dlsik.singular import ExactSVD, InverseIteration
from dlsik.spatial import exp_so3, pose_error, rotation_angle
from dlsik.trajectory import Trajectory

Q0 = np.array([0.1, 0.2, -0.1, 0.3, 0.6, -0.2])


@pytest.fixture(scope="module")
def robot() -> dlsik.Robot:
    return dlsik.load_robot("irb2000")


def _target(robot: dlsik.Robot) -> np.ndarray:
    T = robot.fk(Q0 + np.array([0.2, -0.15, 0.1, -0.3, 0.25, 0.4]))
    return np.ascontiguousarray(T)


@pytest.mark.parametrize("mode", ["quaternion", "angle-axis"])
def test_converges_to_a_fixed_target(robot: dlsik.Robot, mode: str) -> None:
    T = _target(robot)
    clik = Clik(robot, DampedInverse(SigmaBand(0.04, 0.04), InverseIteration(count=2)), gain=(200.0, 200.0),
                dt=1e-3, orientation_error=mode)  # type: ignore[arg-type]
    q = Q0.copy()
    zero = np.zeros(6)
    for _ in range(300):
        s = clik.step(q, T, zero)
        q = q + clik.dt * s.dq
    Tq = robot.fk(q)
    assert np.linalg.norm(Tq[:3, 3] - T[:3, 3]) < 1e-10
    assert rotation_angle(Tq, T) < 1e-10


def test_step_is_the_clik_law(robot: dlsik.Robot) -> None:
    T = _target(robot)
    v_d = np.array([0.01, -0.02, 0.03, 0.1, 0.0, -0.1])
    k_p, k_o = 30.0, 50.0
    inv = DampedInverse(Constant(0.0), ExactSVD())
    s = Clik(robot, inv, gain=(k_p, k_o), dt=1e-3, limits=None).step(Q0, T, v_d)
    assert isinstance(s, ClikStep)
    e = pose_error(robot.fk(Q0), T)
    np.testing.assert_allclose(s.error, e, atol=1e-14)
    np.testing.assert_allclose(s.position_error, e[:3], atol=1e-14)
    np.testing.assert_allclose(s.orientation_error, e[3:], atol=1e-14)
    v = v_d + np.r_[k_p * e[:3], k_o * e[3:]]
    np.testing.assert_allclose(robot.jacobian(Q0) @ s.dq, v, atol=1e-10)
    assert s.lam2 == 0.0
    assert abs(s.sigma_min_est - np.linalg.svd(robot.jacobian(Q0), compute_uv=False)[-1]) < 1e-12


def test_open_loop_ignores_the_error(robot: dlsik.Robot) -> None:
    T = _target(robot)
    v_d = np.array([0.01, -0.02, 0.03, 0.1, 0.0, -0.1])
    s = Clik(robot, DampedInverse(Constant(0.0), ExactSVD()), gain=None, limits=None).step(Q0, T, v_d)
    np.testing.assert_allclose(robot.jacobian(Q0) @ s.dq, v_d, atol=1e-12)


def test_coerces_lists_and_reset(robot: dlsik.Robot) -> None:
    clik = Clik(robot, gain=10.0, limits=None)
    assert clik.gain == (10.0, 10.0)
    s1 = clik.step(Q0.tolist(), _target(robot).tolist(), [0.0] * 6)
    clik.reset()
    s2 = clik.step(Q0, _target(robot), np.zeros(6))
    np.testing.assert_allclose(s1.dq, s2.dq, atol=1e-12)


def test_step_errors(robot: dlsik.Robot) -> None:
    clik = Clik(robot, limits=None)
    T = _target(robot)
    z = np.zeros(6)
    with pytest.raises(NonFiniteError, match=r"q: expected finite joint positions, got \[nan"):
        clik.step(np.r_[np.nan, Q0[1:]], T, z)
    bad = T.copy()
    bad[0, 0] = np.inf
    with pytest.raises(NonFiniteError, match=r"pose_des: expected a finite \(4, 4\) transform, got NaN or infinity"):
        clik.step(Q0, bad, z)
    with pytest.raises(InputError, match=r"pose_des: expected a homogeneous transform with an orthonormal rotation"):
        clik.step(Q0, 2.0 * T, z)
    with pytest.raises(NonFiniteError, match=r"twist_des: expected finite values, got \[nan"):
        clik.step(Q0, T, np.r_[np.nan, z[1:]])
    with pytest.raises(ShapeError, match=r"q: expected shape \(6,\), got \(5,\)"):
        clik.step(Q0[:5], T, z)
    with pytest.raises(ShapeError, match=r"pose_des: expected shape \(4, 4\), got \(3, 3\)"):
        clik.step(Q0, T[:3, :3], z)
    with pytest.raises(ShapeError, match=r"twist_des: expected shape \(6,\), got \(3,\)"):
        clik.step(Q0, T, z[:3])


def test_constructor_errors(robot: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"robot: expected a dlsik.Robot, got str"):
        Clik("irb2000")  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"dt: expected a number > 0.0, got 0.0"):
        Clik(robot, dt=0.0)
    with pytest.raises(InputError, match=r"gain: dt \* k must be < 2 for a stable discrete loop, got dt = 0.01 s"):
        Clik(robot, gain=(300.0, 1.0), dt=0.01)
    with pytest.raises(InputError, match=r"gain k_o: expected a number >= 0.0, got -1.0"):
        Clik(robot, gain=(1.0, -1.0))
    with pytest.raises(InputError, match=r"gain: expected \(k_p, k_o\), one number or None, got 3 values"):
        Clik(robot, gain=(1.0, 2.0, 3.0))
    with pytest.raises(InputError, match=r"gain: expected \(k_p, k_o\), one number or None, got object"):
        Clik(robot, gain=object())
    with pytest.raises(UnknownNameError, match=r"unknown orientation_error 'euler'; expected one of: quaternion"):
        Clik(robot, orientation_error="euler")  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"inverse: expected an object with solve\(J, v\), got int"):
        Clik(robot, inverse=3, limits=None)  # type: ignore[arg-type]


def _line(robot: dlsik.Robot, duration: float = 1.0) -> Trajectory:
    T0 = robot.fk(Q0)
    T1 = T0.copy()
    T1[:3, 3] += (0.05, -0.03, 0.02)
    T1[:3, :3] = exp_so3([0.1, 0.0, -0.1]) @ T0[:3, :3]
    return Trajectory.line(T0, T1, duration)


def test_track_follows_a_line_and_records(robot: dlsik.Robot) -> None:
    traj = _line(robot)
    rec = track(robot, traj, Q0, dt=1e-3, limits=None)
    assert isinstance(rec, Recording) and len(rec) == 1001
    assert rec.q.shape == rec.dq.shape == (1001, 6)
    assert rec.position_error.shape == rec.orientation_error.shape == (1001, 3)
    assert rec.position_error_norm.max() < 1e-5 and rec.rotation_error.max() < 1e-5  # Euler steps, k = 100
    np.testing.assert_allclose(rec.sigma_min, np.linalg.svd(robot.jacobian(rec.q), compute_uv=False)[:, -1])
    assert np.abs(rec.sigma_min_est - rec.sigma_min).max() < 1e-8
    assert rec.sigma_est.shape == (1001, 2)
    assert np.all(rec.lam2 == 0.0)
    np.testing.assert_allclose(rec.q[1:], rec.q[:-1] + 1e-3 * rec.dq[:-1], atol=1e-15)
    assert not rec.speed_limits.exceeded and not rec.position_limits.exceeded
    assert rec.speed_limits.total == 1001


def test_track_reports_and_enforces_speed_limits(robot: dlsik.Robot) -> None:
    traj = _line(robot, duration=0.05)  # fast: about 2 m/s
    free = track(robot, traj, Q0, inverse=DampedInverse(Constant(0.0), ExactSVD()), dt=1e-3, limits=None)
    assert free.speed_limits.exceeded
    assert free.joint_speed_ratio.max() > 1.0
    worst = int(np.argmax(free.speed_limits.max_excess))
    assert free.speed_limits.max_excess[worst] == pytest.approx(
        (np.abs(free.dq[:, worst]) - robot.velocity_limits[worst]).max())
    assert free.speed_limits.fraction[worst] == free.speed_limits.samples[worst] / len(free)
    held = track(robot, traj, Q0, inverse=DampedInverse(Constant(0.0), ExactSVD()), dt=1e-3, enforce_limits=True, limits=None)
    assert held.joint_speed_ratio.max() <= 1.0 + 1e-12
    assert held.speed_scale.min() < 1.0
    assert not held.speed_limits.exceeded


def test_track_enforces_position_limits(robot: dlsik.Robot) -> None:
    q0 = Q0.copy()
    q0[2] = robot.upper[2] - 1e-3  # q3 just below its limit
    T0 = robot.fk(q0)
    J = robot.jacobian(q0)
    T1 = T0.copy()
    T1[:3, 3] += 0.05 * J[:3, 2] / np.linalg.norm(J[:3, 2])  # pushes q3 up
    traj = Trajectory.line(T0, T1, 0.5)
    free = track(robot, traj, q0, dt=1e-3, limits=None)
    assert free.position_limits.exceeded
    held = track(robot, traj, q0, dt=1e-3, enforce_limits=True, limits=None)
    assert held.q[:, 2].max() <= robot.upper[2] + 1e-12


def test_track_errors(robot: dlsik.Robot) -> None:
    traj = _line(robot)
    with pytest.raises(InputError, match=r"enforce_limits: expected True or False, got 1"):
        track(robot, traj, Q0, enforce_limits=1)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"trajectory: expected a dlsik.Trajectory, got ndarray"):
        track(robot, np.eye(4), Q0)
    with pytest.raises(ShapeError, match=r"q0: expected shape \(6,\), got \(5,\)"):
        track(robot, traj, Q0[:5])


def test_recording_save_load_round_trip(tmp_path) -> None:
    import dataclasses

    robot = dlsik.load_robot("irb2000")
    q0 = robot.configuration("home") if "home" in robot.configurations else robot.mid_configuration()
    T0 = robot.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.02, 0.0]
    rec = dlsik.track(robot, dlsik.Trajectory.line(T0, T1, duration=0.05), q0)
    path = rec.save(tmp_path / "run")
    assert path.name == "run.npz"
    back = dlsik.Recording.load(path)
    assert back.robot_name == "irb2000" and back.joint_names == robot.joint_names
    for f in dataclasses.fields(rec):
        a, b = getattr(rec, f.name), getattr(back, f.name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b, err_msg=f.name)
        elif isinstance(a, dlsik.clik.LimitReport):
            np.testing.assert_array_equal(a.samples, b.samples)
            np.testing.assert_array_equal(a.max_excess, b.max_excess)
            assert a.total == b.total
        else:
            assert a == b, f.name


def test_recording_load_refuses_other_files(tmp_path) -> None:
    bad = tmp_path / "x.npz"
    np.savez(bad, a=np.zeros(3))
    with pytest.raises(dlsik.InputError, match="not a dlsik recording"):
        dlsik.Recording.load(bad)
    with pytest.raises(dlsik.InputError, match="cannot read a recording"):
        dlsik.Recording.load(tmp_path / "missing.npz")
