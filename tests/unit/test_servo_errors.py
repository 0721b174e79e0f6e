"""Bad input to the servo step raises from the DlsikError tree, naming the argument, before the loop."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import dlsik
from dlsik import tasks
from dlsik.damping import Manipulability
from dlsik.errors import ConcurrentUseError, DlsikError, InputError, NonFiniteError, ShapeError
from servo_arms import PANDA_Q0


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def _limits(panda: dlsik.Robot, **kw):  # noqa: ANN202
    args = dict(lower=panda.lower, upper=panda.upper, velocity=panda.velocity_limits)
    args.update(kw)
    return dlsik.JointLimits(**args)


def test_lower_above_upper(panda: dlsik.Robot) -> None:
    lower = panda.lower.copy()
    lower[2] = panda.upper[2] + 1.0
    with pytest.raises(InputError, match=r"lower: expected lower <= upper .* lower\[2\]"):
        _limits(panda, lower=lower)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan])
def test_velocity_limit_not_positive_or_nan(panda: dlsik.Robot, bad: float) -> None:
    vel = panda.velocity_limits.copy()
    vel[1] = bad
    with pytest.raises(InputError, match="velocity: expected"):
        _limits(panda, velocity=vel)


def test_acceleration_without_velocity_limit(panda: dlsik.Robot) -> None:
    with pytest.raises(InputError, match="acceleration: an acceleration limit needs a finite velocity limit"):
        _limits(panda, velocity=np.full(7, np.inf), acceleration=np.ones(7))


def test_limits_of_the_wrong_size(panda: dlsik.Robot) -> None:
    with pytest.raises(ShapeError, match="upper: expected shape \\(7,\\), got \\(6,\\)"):
        _limits(panda, upper=panda.upper[:6])
    lim6 = dlsik.JointLimits(np.full(6, -1.0), np.ones(6), np.ones(6))
    with pytest.raises(ShapeError, match="limits: expected limits for 7 joints, got 6"):
        dlsik.Clik(panda, limits=lim6)


def test_limits_of_a_wrong_type(panda: dlsik.Robot) -> None:
    with pytest.raises(InputError, match="limits: expected 'robot', None or a dlsik.JointLimits, got dict"):
        dlsik.Clik(panda, limits={})


@pytest.mark.parametrize("make", [lambda: tasks.Posture(gain=-1.0), lambda: tasks.SingularityAvoidance(gain=-2.0),
                                  lambda: tasks.JointLimitDistance(gain=np.nan)])
def test_negative_or_nan_gain(make) -> None:  # noqa: ANN001
    with pytest.raises(InputError, match="gain"):
        make()


def test_negative_weights() -> None:
    with pytest.raises(InputError, match=r"weights: expected weights >= 0"):
        tasks.Posture(weights=[1.0, -1.0, 1.0, 1.0, 1.0, 1.0, 1.0])


def test_posture_of_the_wrong_dimension(panda: dlsik.Robot) -> None:
    with pytest.raises(ShapeError, match="q_rest"):
        dlsik.Clik(panda, tasks=[tasks.Posture(q_rest=np.zeros(6))])


def test_custom_task_of_the_wrong_dimension(panda: dlsik.Robot) -> None:
    with pytest.raises(ShapeError, match="jacobian"):
        dlsik.Clik(panda, tasks=[tasks.Custom(np.zeros((3, 6)), np.zeros(3))])
    with pytest.raises(ShapeError, match="velocity"):
        dlsik.Clik(panda, tasks=[tasks.Custom(np.zeros((3, 7)), np.zeros(2))])


def test_custom_task_turning_nan_in_the_loop(panda: dlsik.Robot) -> None:
    task = tasks.Custom(lambda q: np.ones((1, 7)) * (np.nan if q[0] > 0.0 else 1.0), np.zeros(1))
    clik = dlsik.Clik(panda, tasks=[task])
    q = PANDA_Q0.copy()
    q[0] = 0.1
    with pytest.raises(NonFiniteError, match="jacobian"):
        clik.step(q, panda.fk(PANDA_Q0), np.zeros(6))


def test_not_a_task(panda: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"tasks\[1\]: expected a dlsik.tasks object"):
        dlsik.Clik(panda, tasks=[tasks.Posture(), "posture"])
    with pytest.raises(InputError, match="tasks: expected a list"):
        dlsik.Clik(panda, tasks=3)


def test_level_damping_must_be_a_level_schedule() -> None:
    with pytest.raises(InputError, match="damping: expected a Constant, SigmaBand or VelocityBound"):
        tasks.Posture(damping=Manipulability(w0=0.01, lam0=0.1))


def test_servo_step_needs_a_damped_inverse(panda: dlsik.Robot) -> None:
    from dlsik.damping import OptimalVelocityBound

    class Mine:
        def solve(self, J, v):  # noqa: ANN001, ANN202
            return np.linalg.pinv(J) @ v

    with pytest.raises(InputError, match="inverse: the servo step .* needs a dlsik.DampedInverse"):
        dlsik.Clik(panda, inverse=Mine())
    dlsik.Clik(panda, inverse=Mine(), limits=None)  # the plain step takes it
    with pytest.raises(InputError, match="inverse: OptimalVelocityBound is not available in the servo step"):
        dlsik.Clik(panda, inverse=dlsik.DampedInverse(OptimalVelocityBound(qd_max=2.0)))


def test_weights_of_the_wrong_size(panda: dlsik.Robot) -> None:
    with pytest.raises(ShapeError, match="inverse: expected 7 joint weights, got 6"):
        dlsik.Clik(panda, inverse=dlsik.DampedInverse(joint_weights=np.ones(6)))


def test_track_tiny_dt(panda: dlsik.Robot) -> None:
    traj = dlsik.Trajectory.line(panda.fk(PANDA_Q0), panda.fk(PANDA_Q0), duration=1.0)
    with pytest.raises(InputError, match="dt: expected a sample time giving a countable number of samples"):
        dlsik.track(panda, traj, PANDA_Q0, dt=1e-320, gain=None)


def test_track_too_long_for_memory(panda: dlsik.Robot) -> None:
    traj = dlsik.Trajectory.line(panda.fk(PANDA_Q0), panda.fk(PANDA_Q0), duration=1e12)
    with pytest.raises(InputError, match=r"trajectory: a run of .* samples .* needs about .* GiB"):
        dlsik.track(panda, traj, PANDA_Q0)


def test_track_progress_not_callable(panda: dlsik.Robot) -> None:
    traj = dlsik.Trajectory.line(panda.fk(PANDA_Q0), panda.fk(PANDA_Q0), duration=0.01)
    with pytest.raises(InputError, match="progress: expected a callable"):
        dlsik.track(panda, traj, PANDA_Q0, progress=3)  # type: ignore[arg-type]


def _strided_copy(a: np.ndarray) -> np.ndarray:
    out = np.zeros((*a.shape[:-1], 2 * a.shape[-1]))
    out[..., ::2] = a
    return out[..., ::2]


def test_one_clik_stepped_from_two_threads_at_once_raises(panda: dlsik.Robot) -> None:
    """Two threads inside one Clik's Python path (where the native built-in is not made: it
    holds the GIL from start to end, so two of its calls run one after the other)."""
    import sys

    clik = dlsik.Clik(panda, tasks=[tasks.Posture()])
    clik._native = None  # the Python path, as where the built-in cannot be made
    T = panda.fk(PANDA_Q0)
    zero = np.zeros(6)
    python_args = (_strided_copy(PANDA_Q0), _strided_copy(T), _strided_copy(zero))
    errors: list[BaseException] = []
    stop = threading.Event()

    def hammer(args: tuple[np.ndarray, ...]) -> None:
        while not stop.is_set():
            try:
                clik.step(*args)
            except DlsikError as exc:
                errors.append(exc)
                stop.set()

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        workers = [threading.Thread(target=hammer, args=(a,)) for a in (python_args, (PANDA_Q0, T, zero))]
        for w in workers:
            w.start()
        stop.wait(timeout=20.0)
        stop.set()
        for w in workers:
            w.join()
    finally:
        sys.setswitchinterval(old)
    assert errors and "called from two threads at once" in str(errors[0])


def test_the_native_step_refuses_while_the_python_path_is_inside(panda: dlsik.Robot) -> None:
    """The busy word the Python path sets under its lock: the built-in raises, writes nothing,
    and steps as before once the word is clear."""
    from dlsik.clik._native_step import F_BUSY

    T = panda.fk(PANDA_Q0)
    zero = np.zeros(6)
    clik = dlsik.Clik(panda, tasks=[tasks.Posture()])
    ref = dlsik.Clik(panda, tasks=[tasks.Posture()])
    clik.step(PANDA_Q0, T, zero)
    ref.step(PANDA_Q0, T, zero)
    assert callable(clik._native)  # the built-in took the cycle
    state = clik._sv.st.copy()
    clik._flags[F_BUSY] = 1
    with pytest.raises(ConcurrentUseError, match="called from two threads at once"):
        clik.step(PANDA_Q0, T, zero)
    np.testing.assert_array_equal(clik._sv.st, state)
    clik._flags[F_BUSY] = 0
    np.testing.assert_array_equal(clik.step(PANDA_Q0, T, zero).raw, ref.step(PANDA_Q0, T, zero).raw)


def test_one_clik_per_thread_works(panda: dlsik.Robot) -> None:
    T = panda.fk(PANDA_Q0)
    results: list[np.ndarray] = []

    def run() -> None:
        clik = dlsik.Clik(panda)
        for _ in range(200):
            s = clik.step(PANDA_Q0, T, np.zeros(6))
        results.append(s.dq)

    workers = [threading.Thread(target=run) for _ in range(2)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    assert len(results) == 2
    np.testing.assert_array_equal(results[0], results[1])


def test_joint_limit_distance_needs_finite_limits() -> None:
    rows = [(0.0, np.pi / 2, 0.4, 0.0), (0.4, 0.0, 0.0, 0.0), (0.05, np.pi / 2, 0.0, 0.0),
            (0.0, -np.pi / 2, 0.4, 0.0), (0.0, np.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.1, 0.0)]
    robot = dlsik.Robot.from_dh(rows)
    with pytest.raises(InputError, match="tasks: JointLimitDistance needs joints with finite limits"):
        dlsik.Clik(robot, tasks=[tasks.JointLimitDistance()])


def test_custom_task_changing_its_row_count(panda: dlsik.Robot) -> None:
    task = tasks.Custom(lambda q: np.ones((1 if q[0] <= 0.0 else 2, 7)), lambda q: np.zeros(1 if q[0] <= 0.0 else 2))
    clik = dlsik.Clik(panda, tasks=[task])
    q = PANDA_Q0.copy()
    q[0] = 0.1
    with pytest.raises(InputError, match="jacobian: expected 1 rows as at the start, got 2"):
        clik.step(q, panda.fk(PANDA_Q0), np.zeros(6))
