"""Python side of the servo step of a kinematic tree (several frame tasks): targets in, one
compiled call, the step out (docs/trees.md, "In the servo step").

The targets of the K frame slots (:mod:`dlsik.clik._frame_plan`) live in two buffers, poses
(K, 4, 4) and twists (K, 6), that every call passes to :func:`dlsik.clik._servo.tree_servo_step`;
a step copies the tips' targets into them (the Frame tasks' own targets stay), checking names
and shapes; the kernel checks finiteness and rigidity.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.clik import _tree_prepare as TP
from dlsik.clik._frame_plan import frame_targets, plan_frames
from dlsik.clik._native_step import BUSY, CONCURRENT, F_BUSY, F_STATUS, LAYOUT, SYNC, native_step
from dlsik.clik._kernel import BAD_POSE, BAD_Q, BAD_RANGE, BAD_TWIST, NOT_RIGID, RANGE_LEVEL, RIGID_TOL
from dlsik.clik._servo import tree_entry
from dlsik.clik.result import ClikStep
from dlsik.errors import ConcurrentUseError, InputError, NonFiniteError, RangeError
from dlsik.validation import check_array

__all__ = ["TreeFrames", "is_tree_step"]

_F64 = np.dtype(np.float64)
_ND = np.ndarray
_S44 = (4, 4)
_S6 = (6,)
_new = object.__new__
_MODE = {"quaternion": 0, "angle-axis": 1}


def is_tree_step(robot: Any, tasks: tuple[Any, ...], priority: Any) -> bool:
    """Whether a Clik runs the tree step: a robot with several tips, a Frame task or ``priority``."""
    from dlsik.model.tree import TreeRobot
    from dlsik.tasks import Frame

    return isinstance(robot, TreeRobot) or priority is not None or any(isinstance(t, Frame) for t in tasks)


class TreeFrames:
    """The frame slots, target buffers and kernel state of one tree Clik."""

    __slots__ = ("clik", "plan", "P", "jtype", "ws", "T", "V", "index", "k", "capture", "_pending", "direct", "qshape", "tips_shape",
                 "twists_shape", "_args", "_n", "_slots", "_sv", "_call", "_raw", "_native")

    def __init__(self, clik: Any, priority: Any, collision: Any) -> None:
        from dlsik.clik.servo import Servo

        robot = clik._robot
        from dlsik.clik.collision import check_collision, pack_collision

        collision = check_collision(collision)
        from dlsik.inverse import DampedInverse

        if not isinstance(clik._inverse, DampedInverse):
            raise InputError(f"inverse: the tree step (several frame tasks) needs a dlsik.DampedInverse, got "
                             f"{clik._inverse!r}")
        plan = plan_frames(robot, priority, clik._tasks, (clik._kp, clik._ko), clik._inverse)
        self.clik, self.plan = clik, plan
        tree = plan.robot
        # writable copies, made once: the native built-in's arrays are writable, and the Python path
        # passing the robot's read-only ones compiled a second tree_servo_step (a readonly array is
        # another numba type) and every tree kernel under it
        self.P, self.jtype = np.array(tree.tree, order="C"), np.array(tree._jtype, order="C")
        n, K, m0 = robot.dof, len(plan.slots), 6 * len(plan.main)
        ws = np.zeros(TP.tree_ws_size(n, m0, K))
        ws[TP.TW_KP], ws[TP.TW_KO], ws[TP.TW_MODE] = clik._kp, clik._ko, _MODE[clik._orientation_error]
        ws[TP.TW_K], ws[TP.TW_K0] = K, len(plan.main)
        o = TP.tw_bodies(n, m0)
        ws[o : o + K] = plan.bodies()
        self.ws = ws
        self.T = np.tile(np.eye(4), (K, 1, 1))
        self.V = np.zeros((K, 6))
        self.k = len(plan.tipped)
        self.index = {name: i for i, name in enumerate(plan.tipped)}
        self.capture: list[tuple[int, str]] = []  # Frame tasks holding the pose of the first cycle
        s = self.k
        for t in clik._tasks:
            for link in getattr(t, "links", ()):
                target = t.pose_target()
                if target is None:
                    self.capture.append((s, link))
                else:
                    self.T[s] = target
                self.V[s] = t.twist_target()
                s += 1
        self.qshape = (n,)
        self.tips_shape = (self.k, 4, 4)
        self.twists_shape = (self.k, 6)
        self.direct = self.k == K  # no Frame task: a step's stacked arrays are passed as they are
        clik._servo = sv = Servo(tree, clik._inverse, clik._limits, clik._tasks, clik._dt, plan=plan,
                                 collision=pack_collision(tree, collision))
        self._sv = sv
        self._args = (sv.ci, sv.cfg, sv.st, sv.out)
        # the raw result (dq (n), e (ne = 6 K), info, per-level blocks: ClikStep reads its parts)
        self._n, self._slots = n, plan.slots
        self._raw = sv.out[: 3 * n + sv.ne + 4 + 3 * sv.L]  # a view: each step copies it
        self._call: Any = None  # the compiled step without numba's dispatch, found at the first step
        # the per-cycle path (dlsik.clik._native_step), made at the first step; none with Custom tasks
        self._native: Any = None if sv.customs else self._bootstrap_native
        clik._collision = collision
        clik._F, clik._jtype = self.P, self.jtype
        clik._qshape = self.qshape
        self.reset()

    def reset(self) -> None:
        """Frame tasks with target=None re-capture their pose at the next cycle."""
        self._pending = bool(self.capture)

    def _targets(self, pose_des: Any, twist_des: Any) -> None:
        """Copy the tips' targets into the buffers (names and shapes checked)."""
        k = self.k
        if (pose_des.__class__ is _ND and twist_des.__class__ is _ND and pose_des.shape == self.tips_shape
                and twist_des.shape == self.twists_shape and pose_des.dtype is _F64 and twist_des.dtype is _F64):
            self.T[:k] = pose_des
            self.V[:k] = twist_des
            return
        if isinstance(pose_des, Mapping) or isinstance(twist_des, Mapping):
            plan = self.plan
            poses = frame_targets(pose_des, "pose_des", plan, _S44)
            twists = frame_targets(twist_des, "twist_des", plan, _S6)
            if set(poses) != set(twists):  # pragma: no cover - frame_targets asks both for every tip
                raise InputError("twist_des: expected the keys of pose_des")
            index, T, V = self.index, self.T, self.V
            for name, pose in poses.items():
                i = index[name]
                if not (pose.__class__ is _ND and pose.shape == _S44):
                    pose = check_array(pose, f"pose_des[{name!r}]", [_S44], finite=False)
                T[i] = pose
                tw = twists[name]
                if not (tw.__class__ is _ND and tw.shape == _S6):
                    tw = check_array(tw, f"twist_des[{name!r}]", [_S6], finite=False)
                V[i] = tw
            return
        shapes = [self.tips_shape] + ([_S44] if k == 1 else [])
        pose = check_array(pose_des, "pose_des", shapes, finite=False)
        tw = check_array(twist_des, "twist_des", [self.twists_shape] + ([_S6] if k == 1 else []), finite=False)
        self.T[:k] = pose.reshape(self.tips_shape)
        self.V[:k] = tw.reshape(self.twists_shape)

    def _bootstrap_native(self, q: Any, T: Any, V: Any) -> Any:
        """The first cycle's attempt at the native step (as ``Clik._bootstrap_native``)."""
        sv = self._sv
        made = native_step(self.P, self.jtype, self.ws, sv.ci, sv.cfg, sv.st, sv.out, self._raw.size,
                           self.clik._flags, ClikStep, frames=self._slots, collision=sv.native_collision())
        self._native = made
        if made is None:
            self.clik._flags[F_STATUS] = LAYOUT
            return None
        return made(q, T, V)

    def step(self, q: Any, pose_des: Any, twist_des: Any) -> ClikStep:
        native = self._native
        if native is not None and not self._pending:  # one built-in call (_native_step)
            if self.direct:
                T, V = pose_des, twist_des  # the caller's arrays, as the buffers below
            else:
                self._targets(pose_des, twist_des)
                T, V = self.T, self.V
            step = native(q, T, V)  # with collision avoidance, its fields too
            if step is not None:
                return step
            flags = self.clik._flags
            if flags[F_STATUS] == SYNC:  # the scene moved: its obstacles into the state, then the step
                self._sv.sync_scene()
                return self.step(q, pose_des, twist_des)
            if flags[F_STATUS] == BUSY:
                raise ConcurrentUseError(CONCURRENT)
            if flags[F_STATUS] != LAYOUT:
                self._raise(int(flags[F_STATUS]), q, T, V)
        if not (q.__class__ is _ND and q.shape == self.qshape and q.dtype is _F64 and q.flags.carray):
            q = np.array(check_array(q, "q", [self.qshape], finite=False), order="C")
        lock = self.clik._lock
        if not lock.acquire(False):
            raise ConcurrentUseError(CONCURRENT)
        flags = self.clik._flags
        flags[F_BUSY] = 1  # the native step refuses to run while this path is inside
        try:
            if (self.direct and pose_des.__class__ is _ND and twist_des.__class__ is _ND
                    and pose_des.shape == self.tips_shape and twist_des.shape == self.twists_shape
                    and pose_des.dtype is _F64 and twist_des.dtype is _F64
                    and pose_des.flags.carray and twist_des.flags.carray):
                T, V = pose_des, twist_des  # every slot a tip, in order: the caller's arrays are the buffers
            else:
                self._targets(pose_des, twist_des)
                T, V = self.T, self.V
            if self._pending:
                self._capture(q)
            sv = self._sv
            if sv.customs:
                sv.write_customs(q)
            if sv.collision is not None:
                sv.sync_scene()
            ci, cfg, st, out = self._args
            call = self._call
            if call is None:  # the types of every later call: q, T, V are C-contiguous writable float64
                call = self._call = tree_entry(self.P, self.jtype, q, T, V, self.ws, ci, cfg, st, out)
            status = call(self.P, self.jtype, q, T, V, self.ws, ci, cfg, st, out)
            if status:
                self._raise(status, q, T, V)
        finally:
            flags[F_BUSY] = 0
            lock.release()
        raw = self._raw.copy()
        step = _new(ClikStep)
        d = step.__dict__  # error and solve: views of raw made on first read (ClikStep.__getattr__)
        d["dq"] = raw[: self._n]
        d["raw"] = raw
        d["frames"] = self._slots
        if sv.collision is not None:
            sv.collision_fields(step.__dict__)
        return step

    def _capture(self, q: FloatArray) -> None:
        """Frame tasks with target=None: the pose at this cycle's q."""
        check_array(q, "q", [self.qshape])
        robot = self.plan.robot
        for s, link in self.capture:
            self.T[s] = robot.fk(q, frame=link)
        self._pending = False

    def _raise(self, status: int, q: FloatArray, poses: FloatArray, twists: FloatArray) -> None:
        names = self.plan.slots
        if status == BAD_Q:
            raise NonFiniteError(f"q: expected finite joint positions, got {q.tolist()}")
        for s, name in enumerate(names):
            what = f"pose_des[{name!r}]" if s < self.k else f"tasks: Frame({name!r}) target"
            T = poses[s]
            if status == BAD_POSE and not np.all(np.isfinite(T)):
                raise NonFiniteError(f"{what}: expected a finite (4, 4) transform, got NaN or infinity")
            if status == NOT_RIGID and _not_rigid(T):
                raise InputError(f"{what}: expected a homogeneous transform with an orthonormal rotation (det +1) "
                                 f"and last row (0, 0, 0, 1), got {np.round(T, 6).tolist()}")
            if status == BAD_TWIST and not np.all(np.isfinite(twists[s])):
                tw = f"twist_des[{name!r}]" if s < self.k else f"tasks: Frame({name!r}) twist"
                raise NonFiniteError(f"{tw}: expected finite values, got {twists[s].tolist()}")
        if status == BAD_RANGE:
            raise RangeError("twist_des: expected commanded twists v_d + K e whose servo step is representable "
                             "in float64, got ones whose solve overflows; rescale them")
        if status >= RANGE_LEVEL:
            lev = status - RANGE_LEVEL
            nt = len(self.plan.lower)
            if lev < nt:
                raise RangeError(f"priority[{lev + 1}]: expected a level whose solve is representable in float64, "
                                 "got one whose targets overflow it; rescale them")
            i = lev - nt
            raise RangeError(f"tasks[{i}]: expected a task whose level solve is representable in float64, got a "
                             f"{type(self.clik._tasks[i]).__name__} whose Jacobian, velocity or gain overflows it; "
                             "rescale them")
        raise InputError(f"pose_des: expected homogeneous transforms with orthonormal rotations (det +1) for the "
                         f"frames {', '.join(names)}, got one that is not")  # pragma: no cover - found above


def _not_rigid(T: FloatArray) -> bool:
    """The kernel's test (dlsik.clik._kernel._pose_status): last row, orthonormality, det +1."""
    R = T[:3, :3]
    worst = max(float(np.abs(T[3, :3]).sum() + abs(T[3, 3] - 1.0)), float(np.abs(R.T @ R - np.eye(3)).max()))
    return bool(worst > RIGID_TOL or abs(np.linalg.det(R) - 1.0) > RIGID_TOL)
