"""Desired tip motions: a pose (4, 4) and a twist (6,) [linear; angular] per time, base frame.

Three kinds, all built from one piece, a *segment* ``p(s) = p0 + s dp``, ``R(s) = exp(s S(w)) R0``
(a straight line for the position and the slerp geodesic for the orientation), driven by a
timing law ``s(t)`` in [0, 1]:

- :meth:`Trajectory.line`: one segment from ``T_start`` to ``T_goal``;
- :meth:`Trajectory.waypoints`: a chain of segments through way-point poses, stopping at each
  (so a way-point repeated is a hold);
- :meth:`Trajectory.joint_path`: a joint-space path ``q(t)`` mapped through the forward
  kinematics, the twist being ``J(q) qdot``.

The twist is the exact time derivative of the pose: v = dp/dt, w with dR/dt = S(w) R, i.e.
``[s' dp; s' w]`` on a segment. Outside ``[0, duration]`` the end poses are held and the twist
is zero.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Literal

import numba as nb
import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.errors import InputError
from dlsik.spatial import _nb_exp_so3, _nb_log_so3
from dlsik.validation import check_array, check_choice, check_pose, check_scalar

if TYPE_CHECKING:
    from dlsik.model import Robot

__all__ = ["Trajectory", "Timing", "TIMINGS", "timing_law"]

Timing = Literal["quintic", "trapezoidal"]
TIMINGS: tuple[str, ...] = ("quintic", "trapezoidal")
# central-difference step [s] for the joint speed of a joint path given only as q(t)
_FD_STEP = 1e-6
# Most samples ``times(dt)`` hands out (1e9 float64 times are 8 GB): beyond, dt is a mistake.
MAX_SAMPLES = 1e9


def timing_law(
    tau: ArrayLike, timing: Timing = "quintic", *, accel_fraction: float = 0.25
) -> tuple[FloatArray, FloatArray]:
    """Path parameter ``s`` and its derivative ``ds/dtau`` for ``tau`` in [0, 1] (clipped).

    ``"quintic"``: s = 10 tau^3 - 15 tau^4 + 6 tau^5 (zero speed and acceleration at both ends).
    ``"trapezoidal"``: constant acceleration for a fraction ``accel_fraction`` (0, 0.5] of the
    time, cruise, constant deceleration; cruise speed ds/dtau = 1 / (1 - accel_fraction).
    """
    check_choice(timing, "timing", TIMINGS)
    f = check_scalar(accel_fraction, "accel_fraction", low=0.0, high=0.5, low_open=True)
    x = np.clip(np.asarray(tau, dtype=np.float64), 0.0, 1.0)
    if timing == "quintic":
        s = x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
        ds = 30.0 * x * x * (1.0 - x) * (1.0 - x)
        return s, ds
    vmax = 1.0 / (1.0 - f)
    acc = vmax / f
    up = x < f
    down = x > 1.0 - f
    s = np.where(up, 0.5 * acc * x * x, np.where(down, 1.0 - 0.5 * acc * (1.0 - x) ** 2, 0.5 * acc * f * f + vmax * (x - f)))
    ds = np.where(up, acc * x, np.where(down, acc * (1.0 - x), vmax))
    return s, ds


@nb.njit(cache=True)
def _nb_segment(
    p0: FloatArray, dp: FloatArray, R0: FloatArray, w: FloatArray, s: FloatArray, sd: FloatArray,
    T_out: FloatArray, V_out: FloatArray,
) -> None:
    """Poses T_out (N, 4, 4) and twists V_out (N, 6) of one segment at path values s, s' (N,)."""
    ws = np.empty(3)
    R = np.empty((3, 3))
    for k in range(s.shape[0]):
        for i in range(3):
            ws[i] = s[k] * w[i]
        _nb_exp_so3(ws, R)
        for i in range(3):
            for j in range(3):
                T_out[k, i, j] = R[i, 0] * R0[0, j] + R[i, 1] * R0[1, j] + R[i, 2] * R0[2, j]
            T_out[k, i, 3] = p0[i] + s[k] * dp[i]
            T_out[k, 3, i] = 0.0
            V_out[k, i] = sd[k] * dp[i]
            V_out[k, 3 + i] = sd[k] * w[i]
        T_out[k, 3, 3] = 1.0


class Trajectory:
    """A desired tip motion over ``[0, duration]`` [s]; build it with the class methods.

    ``pose(t)`` (4, 4) and ``twist(t)`` (6,) [m/s; rad/s] in the base frame; ``sample(times)``
    evaluates many times at once ((N, 4, 4), (N, 6)).
    """

    __slots__ = ("_duration", "_sampler", "_kind")

    def __init__(self, duration: float, sampler: Callable[[FloatArray], tuple[FloatArray, FloatArray]], kind: str) -> None:
        self._duration = duration
        self._sampler = sampler
        self._kind = kind

    # ------------------------------------------------------------------ constructors

    @classmethod
    def line(
        cls, T_start: ArrayLike, T_goal: ArrayLike, duration: float, timing: Timing = "quintic",
        *, accel_fraction: float = 0.25,
    ) -> Trajectory:
        """Straight line for the position, slerp for the orientation, timed by ``timing``."""
        return cls.waypoints([check_pose(T_start, "T_start"), check_pose(T_goal, "T_goal")], [duration],
                             timing, accel_fraction=accel_fraction)

    @classmethod
    def waypoints(
        cls, poses: ArrayLike, durations: Sequence[float] | ArrayLike, timing: Timing = "quintic",
        *, accel_fraction: float = 0.25,
    ) -> Trajectory:
        """Segments through ``poses`` (K, 4, 4), K >= 2, segment i lasting ``durations[i]`` [s].

        Each segment starts and ends at rest, so a pose repeated is a hold.
        """
        P = check_pose(poses, "poses", batch=True)
        if P.shape[0] < 2:
            raise InputError(f"poses: expected at least 2 way-point poses, got {P.shape[0]}")
        D = check_array(durations, "durations", [(P.shape[0] - 1,)])
        if np.any(D <= 0.0):
            raise InputError(f"durations: expected every segment duration > 0 s, got {D.tolist()}")
        check_choice(timing, "timing", TIMINGS)
        check_scalar(accel_fraction, "accel_fraction", low=0.0, high=0.5, low_open=True)
        starts = np.concatenate(([0.0], np.cumsum(D)))
        segs = []
        for i in range(P.shape[0] - 1):
            w = np.empty(3)
            _nb_log_so3(np.ascontiguousarray(P[i + 1, :3, :3] @ P[i, :3, :3].T), w)
            segs.append((np.ascontiguousarray(P[i, :3, 3]), np.ascontiguousarray(P[i + 1, :3, 3] - P[i, :3, 3]),
                         np.ascontiguousarray(P[i, :3, :3]), w))

        def sampler(t: FloatArray) -> tuple[FloatArray, FloatArray]:
            idx = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(segs) - 1)
            T = np.empty((t.shape[0], 4, 4))
            V = np.empty((t.shape[0], 6))
            for i in np.unique(idx):
                sel = idx == i
                tau = (t[sel] - starts[i]) / D[i]
                s, ds = timing_law(tau, timing, accel_fraction=accel_fraction)
                inside = (tau > 0.0) & (tau < 1.0)
                sd = np.where(inside, ds / D[i], 0.0)
                Ts = np.empty((s.shape[0], 4, 4))
                Vs = np.empty((s.shape[0], 6))
                _nb_segment(*segs[i], np.ascontiguousarray(s), np.ascontiguousarray(sd), Ts, Vs)
                T[sel] = Ts
                V[sel] = Vs
            return T, V

        return cls(float(starts[-1]), sampler, "waypoints" if P.shape[0] > 2 else "line")

    @classmethod
    def joint_path(
        cls, robot: Robot, path: ArrayLike | Callable[[float], ArrayLike], duration: float,
        *, timing: Timing = "quintic", qd_of_t: Callable[[float], ArrayLike] | None = None,
    ) -> Trajectory:
        """The tip motion of a joint-space path: pose = fk(q(t)), twist = J(q(t)) qdot(t).

        Args:
            robot: the robot whose forward kinematics maps the path.
            path: joint way-points (K, n), K >= 2, joined by ``timing`` in equal time slices;
                or a function ``q(t)`` -> (n,) for t in [0, duration].
            duration: total time [s].
            qd_of_t: for a function path, its joint speed (n,) [rad/s]; by default a central
                difference of ``q`` with step 1e-6 s.
        """
        from dlsik.model import Robot

        if not isinstance(robot, Robot):
            raise InputError(f"robot: expected a dlsik.Robot, got {type(robot).__name__}")
        D = check_scalar(duration, "duration", low=0.0, low_open=True)
        check_choice(timing, "timing", TIMINGS)
        n = robot.dof
        if callable(path):
            q_of_t = path

            def joints(t: FloatArray) -> tuple[FloatArray, FloatArray]:
                tc = np.clip(t, 0.0, D)
                Q = np.array([check_array(q_of_t(float(x)), "path(t)", [(n,)]) for x in tc])
                if qd_of_t is not None:
                    Qd = np.array([check_array(qd_of_t(float(x)), "qd_of_t(t)", [(n,)]) for x in tc])
                else:
                    lo = np.array([check_array(q_of_t(float(max(x - _FD_STEP, 0.0))), "path(t)", [(n,)]) for x in tc])
                    hi = np.array([check_array(q_of_t(float(min(x + _FD_STEP, D))), "path(t)", [(n,)]) for x in tc])
                    span = np.minimum(tc + _FD_STEP, D) - np.maximum(tc - _FD_STEP, 0.0)
                    Qd = (hi - lo) / span[:, None]
                Qd[(t < 0.0) | (t > D)] = 0.0
                return Q, Qd
        else:
            W = check_array(path, "path", [(None, n)])
            if W.shape[0] < 2:
                raise InputError(f"path: expected at least 2 joint way-points, got {W.shape[0]}")
            m = W.shape[0] - 1
            slice_ = D / m

            def joints(t: FloatArray) -> tuple[FloatArray, FloatArray]:
                idx = np.clip(np.floor(t / slice_).astype(np.int64), 0, m - 1)
                tau = (t - idx * slice_) / slice_
                s, ds = timing_law(tau, timing)
                sd = np.where((tau > 0.0) & (tau < 1.0), ds / slice_, 0.0)
                dW = W[idx + 1] - W[idx]
                return W[idx] + s[:, None] * dW, sd[:, None] * dW

        def sampler(t: FloatArray) -> tuple[FloatArray, FloatArray]:
            Q, Qd = joints(t)
            T, J = robot.fk_jacobian(Q)
            return T, np.einsum("bij,bj->bi", J, Qd)

        return cls(D, sampler, "joint")

    # ------------------------------------------------------------------ evaluation

    @property
    def duration(self) -> float:
        """Total time [s]."""
        return self._duration

    @property
    def kind(self) -> str:
        """``"line"``, ``"waypoints"`` or ``"joint"``."""
        return self._kind

    def sample(self, times: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Poses (N, 4, 4) and twists (N, 6) [m/s; rad/s] at ``times`` (N,) [s]."""
        t = check_array(times, "times", [(None,)])
        if t.shape[0] == 0:
            return np.empty((0, 4, 4)), np.empty((0, 6))
        return self._sampler(t)

    def pose(self, t: float) -> FloatArray:
        """Desired tip pose (4, 4) at time ``t`` [s] (held outside [0, duration])."""
        return self.sample([check_scalar(t, "t")])[0][0]

    def twist(self, t: float) -> FloatArray:
        """Desired twist (6,) [m/s; rad/s] at time ``t`` [s], base frame (zero outside [0, duration])."""
        return self.sample([check_scalar(t, "t")])[1][0]

    def times(self, dt: float) -> FloatArray:
        """The sample times ``0, dt, 2 dt, ...`` (N,) up to and including ``duration``.

        Raises:
            InputError: ``dt`` <= 0, or more than MAX_SAMPLES samples would be asked for.
        """
        step = check_scalar(dt, "dt", low=0.0, low_open=True)
        ratio = self._duration / step
        if not ratio < MAX_SAMPLES:  # also catches an overflow to inf
            raise InputError(f"dt: expected at most {MAX_SAMPLES:.0e} samples over the {self._duration:g} s "
                             f"trajectory, got dt = {step:g} s ({ratio:.3g} samples)")
        count = int(math.floor(ratio + 1e-9)) + 1
        return np.arange(count) * step

    def __repr__(self) -> str:
        return f"Trajectory(kind={self._kind!r}, duration={self._duration:g})"

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
