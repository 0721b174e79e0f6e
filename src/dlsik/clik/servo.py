"""Python side of the servo step: packs limits, the main inverse's schedule and the task stack
into the arrays of the compiled :func:`dlsik.clik._servo.servo_step`, and unpacks its output."""

from __future__ import annotations

from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.clik import _layout as S
from dlsik.clik._levels import FRAME
from dlsik.clik.limits import JointLimits
from dlsik.damping import OPTIMAL
from dlsik.errors import InputError, ShapeError

__all__ = ["Servo", "check_tasks"]


def check_tasks(tasks: Any, robot: Any) -> tuple[Any, ...]:
    """The task stack as a tuple of :class:`dlsik.tasks.Task`, each checked against ``robot``."""
    from dlsik.tasks import SingularityAvoidance, Task

    if tasks is None:
        return ()
    try:
        stack = tuple(tasks)
    except TypeError:
        raise InputError(f"tasks: expected a list of dlsik.tasks objects, got {type(tasks).__name__}") from None
    for i, t in enumerate(stack):
        if not isinstance(t, Task):
            raise InputError(f"tasks[{i}]: expected a dlsik.tasks object (Posture, JointLimitDistance, Frame, "
                             f"SingularityAvoidance, Custom), got {type(t).__name__}")
    if sum(isinstance(t, SingularityAvoidance) for t in stack) > 1:
        raise InputError("tasks: expected at most one SingularityAvoidance, got several")
    return stack


def _main_schedule(inverse: Any, m0: int = 6) -> tuple[int, float, float, bool, float, FloatArray | None]:
    """(kind, p0, p1, filtered, beta2, weights) of a DampedInverse, the main level's damping;
    weights = [task weights (m0: 6 per tip, 6 given are used for every tip), inverse joint
    weights Wq^+ (n)] or None when unweighted."""
    from dlsik.inverse import DampedInverse

    if not isinstance(inverse, DampedInverse):
        raise InputError(
            f"inverse: the servo step (limits or tasks on) needs a dlsik.DampedInverse, got {inverse!r}; "
            "pass limits=None and no tasks to use this inverse in the plain step")
    kind = inverse.schedule._kind
    if kind == OPTIMAL:
        raise InputError("inverse: OptimalVelocityBound is not available in the servo step (use VelocityBound, "
                         "or limits=None)")
    p0, p1 = inverse.schedule._params()
    weights = None
    if inverse._tw is not None or inverse._jwi is not None:
        tw = np.ones(m0) if inverse._tw is None else inverse._tw
        if tw.shape[0] == 6 and m0 > 6:
            tw = np.tile(tw, m0 // 6)
        if tw.shape[0] != m0:
            raise ShapeError(f"inverse: expected {m0} task weights for the frame task{'s' if m0 > 6 else ''} "
                             f"(6 per tip, or 6 for every tip), got {tw.shape[0]}")
        weights = np.concatenate((tw, np.ones(0) if inverse._jwi is None else inverse._jwi))
    return kind, p0, p1, inverse.mode == "filtered", inverse.beta ** 2, weights


class Servo:
    """The arrays of one servo controller (one per :class:`dlsik.Clik`)."""

    __slots__ = ("n", "L", "R", "rows_at", "ci", "cfg", "st", "out", "customs", "_posture_rows", "collision",
                 "dmin_at", "held_at", "m0", "ne", "_flags_at", "_pairs_at", "tail", "_held_views")

    def __init__(self, robot: Any, inverse: Any, limits: JointLimits | None, tasks: tuple[Any, ...],
                 dt: float, *, rows: int = 0, collision: Any = None, plan: Any = None) -> None:
        """``plan``: a tree's frame slots (:func:`dlsik.clik._frame_plan.plan_frames`): the main
        task stacks its main tips (m0 = 6 per tip), its lower tip levels come before ``tasks``."""
        n = robot.dof
        m0 = 6 if plan is None else 6 * len(plan.main)
        ne = 6 if plan is None else 6 * len(plan.slots)
        if plan is not None:
            tasks = (*plan.lower, *tasks)
        kind, p0, p1, filt, beta2, weights = _main_schedule(inverse, m0)
        if weights is not None and weights.shape[0] == m0:
            weights = np.concatenate((weights, np.ones(n)))
        if weights is not None and weights.shape[0] != m0 + n:
            raise ShapeError(f"inverse: expected {n} joint weights, got {weights.shape[0] - m0}")
        encoded = [t._encode(robot, limits) for t in tasks]
        slot = 0 if plan is None else len(plan.main)
        for k, _, data, _ in encoded:  # the frame levels' slots, in the plan's order
            if k == FRAME:
                c = int(data[3])
                data[4 : 4 + c] = np.arange(slot, slot + c)
                slot += c
        L = 1 + len(tasks)
        M = max([6] + [m for _, m, _, _ in encoded])
        rows_at = S.C_H + 5 * n
        data_at = rows_at + S.R_FLOATS * len(tasks)
        w_at = data_at + sum(d.size for _, _, d, _ in encoded)
        if collision is not None:
            rows = collision.P
        if rows and weights is not None:
            raise InputError("inverse: constraint rows (collision avoidance) need an unweighted DampedInverse")
        r_at = w_at + (0 if weights is None else weights.size)
        ci_n, cfg_n = S.ci_size(n, L), r_at + S.cfg_rows_size(n, rows)
        ci = np.zeros(ci_n + (0 if collision is None else collision.ci.size), dtype=np.int64)
        cfg = np.zeros(cfg_n + (0 if collision is None else collision.cfg.size))
        ci[S.S_NR], ci[S.S_ROFF] = rows, r_at
        st_n = S.st_size(n, L, M, m0) + S.st_rows_size(n, rows, m0)
        if collision is not None:
            ci[ci_n:] = collision.ci
            cfg[cfg_n:] = collision.cfg
            ci[S.S_CI], ci[S.S_CF], ci[S.S_CS] = ci_n, cfg_n, st_n
        ci[S.S_L], ci[S.S_M], ci[S.S_KIND], ci[S.S_FILT] = L, M, kind, filt
        ci[S.S_M0], ci[S.S_NE] = m0, ne
        cfg[S.C_DT], cfg[S.C_P0], cfg[S.C_P1], cfg[S.C_BETA2] = dt, p0, p1, beta2
        if weights is not None:
            cfg[w_at:] = weights
            ci[S.S_WOFF] = w_at
        if limits is not None:
            cfg[S.C_H : S.C_H + 4 * n] = limits.packed().ravel()
            cfg[S.C_MARGIN] = limits.margin
            ci[S.S_LIMITS] = 1
            ci[S.S_ACC] = limits.acceleration is not None
        self.customs: list[tuple[Any, int, int]] = []
        self._posture_rows: list[tuple[int, bool]] = []
        o = data_at
        for i, (task, (k, m, data, option)) in enumerate(zip(tasks, encoded, strict=True)):
            sch = task.damping
            sp0, sp1 = sch._params()
            irow, frow = S.S_H + S.R_INTS * i, rows_at + S.R_FLOATS * i
            ci[irow + S.R_KIND], ci[irow + S.R_M], ci[irow + S.R_DAMPING] = k, m, sch._kind
            ci[irow + S.R_DATA], ci[irow + S.R_OPTION] = o, option
            cfg[frow + S.G_GAIN] = 1.0 if k == FRAME else task.gain  # a frame level's gains are in its data
            cfg[frow + S.G_P0], cfg[frow + S.G_P1] = sp0, sp1
            cfg[o : o + data.size] = data
            if hasattr(task, "rows"):
                self.customs.append((task, o, m))
            if hasattr(task, "q_rest"):
                self._posture_rows.append((o, task.q_rest is None))
            o += data.size
        self.n, self.L, self.m0, self.ne = n, L, m0, ne
        self.ci, self.cfg = ci, cfg
        self.st = np.zeros(st_n + (0 if collision is None else collision.st_size))
        self.out = np.zeros(S.out_size(n, L, rows, ne))
        self.R = rows
        self.rows_at = r_at
        self.dmin_at = S.out_size(n, L, rows, ne) - 2  # the smallest collision distance, then the rows held
        self.held_at = self.dmin_at + 1
        self._flags_at = S.out_size(n, L, 0, ne) - 2  # the row flags follow the step's own outputs
        self._pairs_at = 0  # the rows' pairs in ci (row_pair of dlsik.clik._collide)
        self.collision = collision
        if collision is not None:
            from dlsik.clik.collision import frames_init

            frames_init(self.st, st_n, n)
            S_, M_, P_ = (int(v) for v in collision.ci[:3])
            self._pairs_at = ci_n + 4 + 2 * S_ + M_ + 3 * P_
            self.sync_scene()
        # the smallest distance and the count of rows held, read as one (tail.tolist()); every row's
        # held flag (0 beyond the rows in use: the step clears all R) and its pair, copied by held()
        self.tail = self.out[self.dmin_at : self.dmin_at + 2]
        self._held_views = (self.out[self._flags_at : self._flags_at + rows],
                            self.ci[self._pairs_at : self._pairs_at + rows])

    def reset(self) -> None:
        """Cold start: eigenvectors from I, previous dq = 0, postures with q_rest=None re-captured."""
        self.ci[S.S_WARM] = 0
        n = self.n
        self.cfg[S.C_H + 4 * n : S.C_H + 5 * n] = 0.0
        for o, capture in self._posture_rows:
            if capture:
                self.cfg[o] = 0.0

    def set_rows(self, C: FloatArray, lo: FloatArray, hi: FloatArray) -> None:
        """The constraint rows lo <= C dq <= hi (k <= R of them) of the next cycles; float64
        arrays (k, n), (k,), (k,), checked by the caller."""
        k, n, R, o = C.shape[0], self.n, self.R, self.rows_at
        if k > R:
            raise ShapeError(f"rows: expected at most {R} constraint rows, got {k}")
        self.cfg[o : o + k * n] = C.ravel()
        self.cfg[o + R * n : o + R * n + k] = lo
        self.cfg[o + R * n + R : o + R * n + R + k] = hi
        self.ci[S.S_NRUSE] = k

    def sync_scene(self) -> None:
        """Copy the scene's obstacles into the state when the scene changed (a move or update)."""
        pc = self.collision
        scene = pc.scene
        if scene is None or scene.version == pc.scene_version[0]:
            return
        kinds, rows = scene.arrays()
        o = int(self.ci[S.S_CI])
        S_, M = int(self.ci[o]), int(self.ci[o + 1])
        self.ci[o + 4 + 2 * S_ : o + 4 + 2 * S_ + M] = kinds
        f = int(self.ci[S.S_CF]) + pc.scene_at
        self.cfg[f : f + 16 * M] = rows.ravel()
        pc.scene_version[0] = scene.version

    def _row_pair(self) -> Any:
        """The pair of each constraint row in use (indices into the packed pair list)."""
        return self.ci[self._pairs_at : self._pairs_at + int(self.ci[S.S_NRUSE])]

    def collision_fields(self, d: dict[str, Any]) -> None:
        """A collision cycle's fields of ClikStep into its ``__dict__`` d: the smallest distance,
        and what :meth:`held` keeps when a row was held (named when read: ClikStep.active_pairs)."""
        dmin, held = self.tail.tolist()
        d["min_distance"] = dmin
        if held:
            d["held"] = self.held()

    def native_collision(self) -> Any:
        """What the native step needs to write :meth:`collision_fields` and to see a changed scene
        (a :class:`dlsik.clik._native_step.NativeCollision`), or None without collision avoidance."""
        pc = self.collision
        if pc is None:
            return None
        from dlsik.clik._native_step import NativeCollision

        scene = pc.scene
        return NativeCollision(None if scene is None else scene.version_word(), pc.scene_version, self.dmin_at,
                               self._flags_at, self._held_views[1], pc)

    def held(self) -> tuple[Any, FloatArray, Any]:
        """What ``ClikStep.held`` keeps of the last cycle: the packed pairs, and copies of the
        held flags and the pairs of all R rows (a row not in use this cycle has flag 0)."""
        flags, pairs = self._held_views  # all R rows: those not in use have flag 0
        return self.collision, flags.copy(), pairs.copy()

    def active_groups(self) -> Any:
        """(G,) bool: the named pairs whose rows the last cycle held."""
        pc = self.collision
        out = np.zeros(pc.G, dtype=bool)
        rows = np.flatnonzero(self.row_flags())
        out[pc.group[self._row_pair()[rows]]] = True
        return out

    def row_flags(self) -> FloatArray:
        """1.0 / 0.0 per constraint row in use: held at its bound by the last cycle's main solve."""
        o = self._flags_at
        return self.out[o : o + int(self.ci[S.S_NRUSE])]

    def write_customs(self, q: FloatArray) -> None:
        """Evaluate the Custom tasks at q into their data slots."""
        n = self.n
        for task, o, m in self.customs:
            J, v = task.rows(q, n)
            if J.shape[0] != m:
                raise InputError(f"jacobian: expected {m} rows as at the start, got {J.shape[0]}")
            self.cfg[o : o + m * n] = J.ravel()
            self.cfg[o + m * n : o + m * n + m] = v
