"""One cycle of closed-loop inverse kinematics (CLIK), for a servo loop or for :func:`track`.

Law (docs/theory.md section 5; Chiaverini, Siciliano & Egeland 1994)::

    dq = J#(q) (v_d + K e),   e = [e_p; e_o],   K = diag(k_p I3, k_o I3),
    q_{k+1} = q_k + T dq_k

with ``J#`` the inverse given (damped least squares by default) and ``e_o`` the quaternion
(or angle-axis) orientation error. ``gain=None`` is the open loop (K = 0).
"""

from __future__ import annotations

import _thread
from typing import Any, Protocol

import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.clik import _kernel as K
from dlsik.clik._servo import servo_step
from dlsik.clik._native_step import BUSY, CONCURRENT, F_BUSY, F_STATUS, LAYOUT, SYNC, native_step
from dlsik.clik.limits import resolve_limits
from dlsik.clik.result import ClikStep
from dlsik.model._fastpath import overload_entry
from dlsik.clik._tree_step import TreeFrames, is_tree_step
from dlsik.errors import ConcurrentUseError, InputError, NonFiniteError, RangeError, UnknownNameError
from dlsik.inverse import DlsStep
from dlsik.spatial import ORIENTATION_ERRORS, OrientationError
from dlsik.validation import check_array, check_choice, check_scalar

__all__ = ["Clik", "ClikStep", "Inverse", "check_gain", "default_inverse"]

_F64 = np.dtype(np.float64)
_MODE = {"quaternion": 0, "angle-axis": 1}
# discrete stability of each direction needs T k s^2/(s^2 + lam^2) < 2 (docs/theory.md section 5)
_STABLE_TK = 2.0


class Inverse(Protocol):
    """What CLIK needs of an inverse: ``solve(J, v)`` -> a step with ``dq``, ``lam2``, ``sigma_min_est``."""

    def solve(self, J: FloatArray, v: FloatArray) -> Any: ...

    def reset(self) -> None: ...


def default_inverse(weights: ArrayLike | None = None) -> Inverse:
    """The paper's scheme: band damping (eps = lam_max = 0.04) on a two-value on-line estimate
    (with the task ``weights`` (6,), or unweighted)."""
    import dlsik.damping as damping
    import dlsik.singular as singular
    from dlsik.inverse import DampedInverse

    return DampedInverse(schedule=damping.SigmaBand(eps=0.04, lam_max=0.04),
                         estimator=singular.InverseIteration(count=2), weights=weights)


def check_gain(gain: Any, dt: float) -> tuple[float, float]:
    """``(k_p, k_o)`` [1/s] from a pair, one number for both, or None (open loop: 0, 0)."""
    if gain is None:
        return 0.0, 0.0
    if isinstance(gain, (int, float, np.integer, np.floating)) and not isinstance(gain, bool):
        pair = (gain, gain)
    else:
        try:
            pair = tuple(gain)
        except TypeError:
            raise InputError(f"gain: expected (k_p, k_o), one number or None, got {type(gain).__name__}") from None
        if len(pair) != 2:
            raise InputError(f"gain: expected (k_p, k_o), one number or None, got {len(pair)} values")
    k_p = check_scalar(pair[0], "gain k_p", low=0.0)
    k_o = check_scalar(pair[1], "gain k_o", low=0.0)
    if max(k_p, k_o) * dt >= _STABLE_TK:
        raise InputError(
            f"gain: dt * k must be < {_STABLE_TK:g} for a stable discrete loop, got dt = {dt:g} s "
            f"and k = {max(k_p, k_o):g} 1/s (dt * k = {max(k_p, k_o) * dt:g})"
        )
    return k_p, k_o


_new = object.__new__
_ND = np.ndarray
_S44 = (4, 4)
_S6 = (6,)


class Clik:
    """Closed-loop IK controller; holds the inverse's state (estimator memory) between cycles.

    Args:
        robot: the :class:`dlsik.Robot`.
        inverse: an object with ``solve(J, v)`` and ``reset()``; default band damping on the
            two-value on-line estimate (:func:`default_inverse`).
        gain: ``(k_p, k_o)`` [1/s], one number for both, or None for the open loop.
        dt: the sample time T [s].
        orientation_error: ``"quaternion"`` or ``"angle-axis"`` (docs/theory.md section 5).
        limits: ``"robot"`` (default: the robot's position and velocity limits, enforced by SNS
            in every step), a :class:`dlsik.JointLimits`, or None (no enforcement: the plain
            step of the paper).
        tasks: lower-priority tasks (:mod:`dlsik.tasks`), highest first, in the null space of
            the main frame task (docs/servo.md).
        weights: task weights (6,) >= 0 [x y z | rx ry rz] of the frame task, given to the
            default inverse (``DampedInverse(weights=)``; with ``inverse=`` put them there).
            None: the full 6-D task, or position-only ``(1, 1, 1, 0, 0, 0)`` on an arm of fewer
            than 6 joints (a :class:`dlsik.errors.ReducedTaskWarning` says so).
        priority: for a kinematic tree, the tips' levels: ``[[tip_a, tip_b], [tip_c]]`` puts
            tip_a and tip_b in the main task (stacked, 6 rows each) and tip_c in a lower level
            above ``tasks``; a tip in no level is free. None: every tip in the main task
            (docs/trees.md).

    A Clik holds per-run state (estimator memory, previous dq): use one per thread. Stepping
    the same Clik from two threads at once raises :class:`dlsik.errors.ConcurrentUseError`.
    """

    __slots__ = ("_robot", "_inverse", "_kp", "_ko", "_dt", "_F", "_jtype", "_ws", "_J", "_v", "_qshape",
                 "_solve", "_orientation_error", "_sv", "_lock", "_limits", "_tasks", "_collision", "_frames",
                 "_raw_view", "_cfast", "_native", "_flags", "_sync")

    def __init__(
        self, robot: Any, inverse: Inverse | None = None, gain: Any = (100.0, 100.0), dt: float = 1e-3,
        *, orientation_error: OrientationError = "quaternion", limits: Any = "robot", tasks: Any = (),
        collision: Any = None, weights: ArrayLike | None = None, priority: Any = None,
    ) -> None:
        from dlsik.clik._frame_weights import frame_inverse
        from dlsik.model import Robot

        if not isinstance(robot, Robot):
            raise InputError(f"robot: expected a dlsik.Robot, got {type(robot).__name__}")
        self._dt = check_scalar(dt, "dt", low=0.0, low_open=True)
        self._kp, self._ko = check_gain(gain, self._dt)
        check_choice(orientation_error, "orientation_error", ORIENTATION_ERRORS)
        self._orientation_error = orientation_error
        self._inverse = frame_inverse(inverse, weights, robot, collision, "Clik")
        if not callable(getattr(self._inverse, "solve", None)):
            raise InputError(f"inverse: expected an object with solve(J, v), got {type(self._inverse).__name__}")
        self._solve = self._inverse.solve
        self._robot = robot
        from dlsik.clik.servo import Servo, check_tasks

        self._limits = resolve_limits(limits, robot)
        self._tasks = check_tasks(tasks, robot)
        self._frames = None
        self._cfast = None
        self._native = None
        self._sync = None
        # the native step's status word and the busy word of this Python path (_native_step)
        self._flags = np.zeros(2, dtype=np.int64)
        if is_tree_step(robot, self._tasks, priority):
            self._frames = TreeFrames(self, priority, collision)
            self._lock = _thread.allocate_lock()
            return
        self._F, self._jtype = robot.chain
        n = robot.dof
        self._qshape = (n,)
        ws = np.zeros(K.ws_size(n))
        ws[K.WS_KP], ws[K.WS_KO], ws[K.WS_MODE] = self._kp, self._ko, _MODE[orientation_error]
        self._ws = ws
        # views into ws that the kernel fills: the Jacobian (6, n) and the commanded twist (6,)
        self._J = ws[K.WS_J : K.WS_J + 6 * n].reshape(6, n)
        self._v = ws[K.WS_J + 6 * n :]
        from dlsik.clik.collision import check_collision, pack_collision

        self._collision = check_collision(collision)
        self._sv = None
        if self._limits is not None or self._tasks or self._collision is not None:
            self._servo = Servo(robot, self._inverse, self._limits, self._tasks, self._dt,
                                collision=pack_collision(robot, self._collision))
            sv = self._sv
            if not sv.customs:  # the per-cycle path: the native built-in, else the step's entry point
                self._cfast = self._entry_first
                if sv.collision is not None:
                    self._sync = sv.sync_scene
                self._raw_view = sv.out[: 3 * n + 10 + 3 * sv.L]
                self._native = self._bootstrap_native
        self._lock = _thread.allocate_lock()

    @property
    def _servo(self) -> Any:
        """The servo step's arrays (:class:`dlsik.clik.servo.Servo`), or None for the plain step."""
        return self._sv

    @_servo.setter
    def _servo(self, sv: Any) -> None:  # new arrays: the per-cycle path, made for the old ones, is dropped
        self._sv = sv
        self._cfast = None
        self._native = None
        self._sync = None

    @property
    def robot(self) -> Any:
        return self._robot

    @property
    def inverse(self) -> Inverse:
        return self._inverse

    @property
    def gain(self) -> tuple[float, float]:
        """``(k_p, k_o)`` [1/s]; (0, 0) for the open loop."""
        return self._kp, self._ko

    @property
    def dt(self) -> float:
        return self._dt

    @property
    def orientation_error(self) -> str:
        return self._orientation_error

    @property
    def limits(self) -> Any:
        """The :class:`dlsik.JointLimits` enforced, or None."""
        return self._limits

    @property
    def collision(self) -> Any:
        """The :class:`dlsik.Collision` enforced, or None."""
        return self._collision

    @property
    def tasks(self) -> tuple[Any, ...]:
        """The lower-priority tasks, highest first."""
        return self._tasks

    def reset(self) -> None:
        """Forget the inverse's memory (the estimator re-seeds from a full SVD next cycle) and,
        in the servo step, the warm start, the previous dq (taken as 0) and captured postures."""
        reset = getattr(self._inverse, "reset", None)
        if reset is not None:
            reset()
        if self._servo is not None:
            self._servo.reset()
        if self._frames is not None:
            self._frames.reset()

    @property
    def frames(self) -> tuple[str, ...]:
        """The frame tasks in the order of ``ClikStep.error`` (the main task's tips, the lower
        levels' tips, the Frame tasks' links); ``()`` for a chain without Frame tasks."""
        return () if self._frames is None else self._frames.plan.slots

    @property
    def priority(self) -> tuple[tuple[str, ...], ...]:
        """The tips of each frame level, main task first (a chain: its one tip)."""
        if self._frames is None:
            return ((self._robot.tips[0],),)
        plan = self._frames.plan
        return (plan.main, *(lv.links for lv in plan.lower))

    def step(self, q: ArrayLike, pose_des: ArrayLike, twist_des: ArrayLike) -> ClikStep:
        """One cycle: measured ``q`` (n,), desired pose (4, 4) and twist (6,) [m/s; rad/s].

        dq = J#(q)(v_d + K e); the caller applies it (q_{k+1} = q_k + dt dq, or sends it to the
        drives). On a tree: ``{tip: pose}`` and ``{tip: twist}`` for every tip of
        :attr:`priority` (the same keys), or arrays (k, 4, 4) and (k, 6) in that order. Raises ShapeError / NonFiniteError / InputError for bad inputs, RangeError for
        finite ones whose step is not representable in float64 (e.g. a twist of 1e307), and
        ConcurrentUseError when another thread is inside this Clik's step.
        """
        native = self._native
        if native is not None:  # the per-cycle path: one built-in call (_native_step)
            step = native(q, pose_des, twist_des)  # a ClikStep of dq and raw (and the collision fields)
            if step is not None:
                return step
            status = int(self._flags[F_STATUS])
            if status == SYNC:  # the scene moved: its obstacles into the state, then the step
                self._sv.sync_scene()
                return self.step(q, pose_des, twist_des)
            if status == BUSY:
                raise ConcurrentUseError(CONCURRENT)
            if status != LAYOUT:
                self._raise(status, q, pose_des, twist_des)
        if self._frames is not None:
            return self._frames.step(q, pose_des, twist_des)
        if not (q.__class__ is _ND and pose_des.__class__ is _ND and twist_des.__class__ is _ND
                and q.shape == self._qshape and pose_des.shape == _S44 and twist_des.shape == _S6
                and q.dtype is _F64 and pose_des.dtype is _F64 and twist_des.dtype is _F64
                # one compiled signature per kernel: C-contiguous, writeable arrays only
                and q.flags.carray and pose_des.flags.carray and twist_des.flags.carray):
            if isinstance(pose_des, dict) or isinstance(twist_des, dict):
                pose_des, twist_des = self._chain_targets(pose_des, twist_des)
            q, pose_des, twist_des = self._coerce(q, pose_des, twist_des)
            if self._native is not None:  # checked copies in the layout the native step takes
                return self.step(q, pose_des, twist_des)
        lock = self._lock
        if not lock.acquire(False):
            raise ConcurrentUseError(CONCURRENT)
        flags = self._flags
        flags[F_BUSY] = 1  # the native step refuses to run while this path is inside
        try:
            if self._servo is not None:
                return self._servo_step(q, pose_des, twist_des)
            e = np.empty(6)
            status = K.clik_prepare(self._F, self._jtype, q, pose_des, twist_des, self._ws, e)
            if status:
                self._raise(status, q, pose_des, twist_des)
            res = self._solve(self._J, self._v)
        finally:
            flags[F_BUSY] = 0
            lock.release()
        step = _new(ClikStep)
        d = step.__dict__
        d["dq"] = res.dq
        d["error"] = e
        d["solve"] = res
        return step

    def _bootstrap_native(self, q: Any, pose_des: Any, twist_des: Any) -> Any:
        """The first cycle's attempt at the native step: make the built-in of this controller's
        arrays (:mod:`dlsik.clik._native_step`; compiled or loaded from numba's cache once per
        process), keep it and call it; where it cannot be made, None with the LAYOUT status
        (this and every later cycle take the other paths)."""
        sv = self._sv
        made = native_step(self._F, self._jtype, self._ws, sv.ci, sv.cfg, sv.st, sv.out, self._raw_view.size,
                           self._flags, ClikStep, collision=sv.native_collision())
        self._native = made
        if made is None:
            self._flags[F_STATUS] = LAYOUT
            return None
        return made(q, pose_des, twist_des)

    def _servo_step(self, q: FloatArray, pose_des: FloatArray, twist_des: FloatArray) -> ClikStep:
        sv = self._sv
        fast = self._cfast
        if fast is not None:  # no Custom task, no built-in: the compiled step without dispatch, the fields from raw
            sync = self._sync
            if sync is not None:
                sync()
            status = fast(q, pose_des, twist_des)
            if status:
                self._raise(status, q, pose_des, twist_des)
            raw = self._raw_view.copy()
            step = _new(ClikStep)
            d = step.__dict__
            d["dq"] = raw[: sv.n]
            d["raw"] = raw
            if sync is not None:
                sv.collision_fields(d)
            return step
        if sv.customs:
            sv.write_customs(q)
        if sv.collision is not None:
            sv.sync_scene()
        status = servo_step(self._F, self._jtype, q, pose_des, twist_des, self._ws, sv.ci, sv.cfg, sv.st, sv.out)
        if status:
            self._raise(status, q, pose_des, twist_des)
        n = sv.n
        raw = sv.out[: 3 * n + 10 + 3 * sv.L].copy()
        dq = raw[:n]
        res = _new(DlsStep)
        rd = res.__dict__
        rd["dq"] = dq
        rd["lam2"] = raw[n + 10]
        rd["sigma_est"] = raw[n + 7 : n + 8]
        step = _new(ClikStep)
        d = step.__dict__
        d["dq"] = dq
        d["error"] = raw[n : n + 6]
        d["solve"] = res
        d["raw"] = raw
        if sv.collision is not None:
            sv.collision_fields(d)
        return step

    def _entry_first(self, q: FloatArray, pose_des: FloatArray, twist_des: FloatArray) -> int:
        """The first cycle on the Python path without Custom tasks (where the native built-in
        cannot be made): through numba's dispatcher, then the compiled step's own entry point for
        the arrays the checks pass (C-contiguous, writeable float64)."""
        sv = self._sv
        state = (self._ws, sv.ci, sv.cfg, sv.st, sv.out)
        F, jtype = self._F, self._jtype
        status = int(servo_step(F, jtype, q, pose_des, twist_des, *state))
        entry = overload_entry(servo_step, F, jtype, q, pose_des, twist_des, *state)
        ws, ci, cfg, st, out = state
        self._cfast = lambda q, T, v: entry(F, jtype, q, T, v, ws, ci, cfg, st, out)
        return status

    def _chain_targets(self, pose_des: Any, twist_des: Any) -> tuple[Any, Any]:
        """A chain's ``{tip: pose}``, ``{tip: twist}`` as the pose and the twist."""
        tip = self._robot.tips[0]
        out = []
        for what, value in (("pose_des", pose_des), ("twist_des", twist_des)):
            if not isinstance(value, dict):
                raise InputError(f"{what}: expected a dict {{{tip!r}: ...}} as pose_des is, got {type(value).__name__}")
            if set(value) != {tip}:
                raise UnknownNameError(f"{what}: expected the one tip {tip!r} of {self._robot.name} as the key, got "
                                       f"{', '.join(map(repr, value))}")
            out.append(value[tip])
        return out[0], out[1]

    def _coerce(self, q: Any, pose_des: Any, twist_des: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Checked float64 copies in the one layout the kernels are compiled for (C order, writeable)."""
        return tuple(  # type: ignore[return-value]
            a if a.flags.carray else np.array(a, order="C")
            for a in (check_array(q, "q", [self._qshape], finite=False),
                      check_array(pose_des, "pose_des", [_S44], finite=False),
                      check_array(twist_des, "twist_des", [_S6], finite=False)))

    def _raise(self, status: int, q: FloatArray, T: FloatArray, v: FloatArray) -> None:
        if status == K.BAD_Q:
            raise NonFiniteError(f"q: expected finite joint positions, got {q.tolist()}")
        if status == K.BAD_POSE:
            raise NonFiniteError("pose_des: expected a finite (4, 4) transform, got NaN or infinity")
        if status == K.NOT_RIGID:
            raise InputError(
                "pose_des: expected a homogeneous transform with an orthonormal rotation (det +1) "
                f"and last row (0, 0, 0, 1), got {np.round(T, 6).tolist()}"
            )
        if status == K.BAD_RANGE:
            raise RangeError("twist_des: expected a commanded twist v_d + K e whose servo step is representable "
                             f"in float64, got one whose solve overflows (twist_des {v.tolist()}); rescale it")
        if status >= K.RANGE_LEVEL:
            i = status - K.RANGE_LEVEL
            raise RangeError(f"tasks[{i}]: expected a task whose level solve is representable in float64, got a "
                             f"{type(self._tasks[i]).__name__} whose Jacobian, velocity or gain overflows it; "
                             "rescale them")
        raise NonFiniteError(f"twist_des: expected finite values, got {v.tolist()}")
