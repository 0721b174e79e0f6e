"""The immutable kinematic tree: several tips sharing joints (docs/trees.md).

A :class:`TreeRobot` is a :class:`dlsik.Robot` whose joints form a tree (a parent array)
with k tips. Limits, names, configurations and ``q`` (n,) are as for a chain, in the tree's
joint order (depth-first from the base, see :mod:`dlsik.model._tree`). ``fk`` / ``jacobian``
/ ``fk_jacobian`` give every tip at once (stacked: poses (k, 4, 4), Jacobian (6k, n)) or any
named frame (``frame=``), all from one kernel family (:mod:`dlsik.model._tree_kernels`).
The code paths written for one chain (``robot.chain``, ``with_tool``) refuse a tree with a
:class:`dlsik.ModelInputError`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from dlsik._typing import ArrayLike, FloatArray, IntArray
from dlsik.errors import InputError, ModelInputError
from dlsik.model import _fastpath as fast
from dlsik.model import _tree_kernels as TK
from dlsik.model._fastpath import check_out
from dlsik.model._frames import unknown_frame
from dlsik.model._tree import check_parents, normalise_tree
from dlsik.model.joint import Joint
from dlsik.model.robot import Point, Robot, _frozen, _no_native
from dlsik.validation import check_array, check_finite

__all__ = ["TreeRobot", "require_chain"]

_F64 = np.dtype(np.float64)
_NDARRAY = np.ndarray
_empty = np.empty


def require_chain(robot: Any, what: str) -> None:
    """Raise ModelInputError when ``robot`` is a tree with several tips and ``what`` takes one chain."""
    if isinstance(robot, TreeRobot):
        raise ModelInputError(f"robot: several tips: not yet supported by {what} ({robot.name} has the tips "
                              f"{', '.join(robot.tips)}; {what} takes a serial chain, one tip)")


class TreeRobot(Robot):
    """An immutable kinematic tree of revolute, continuous and prismatic joints with k tips.

    ``W_i(q) = W_parent(i) @ origin_i @ motion(axis_i, q_i + offset_i)`` (W_-1 = base); a
    frame ``(k, T)`` sits at ``W_{k-1} @ T`` (``base @ T`` for k = 0).

    Args:
        joints: the actuated joints, each after its parent.
        parents: parents[i] is the index of joint i's parent joint, -1 for a joint on the base;
            ``-1 <= parents[i] < i``.
        frames: named frames, name -> ``(k, T)``: on joint k-1's child frame (the base for
            k = 0) at the fixed transform T (4, 4).
        tips: names of ``frames`` that are the tips, in the order of the stacked results.
        base: fixed transform (4, 4) from the base (world) frame to the tree's root.
        name: a short name.
        configurations: named joint configurations, in the tree's joint order.
        source: where the parameters come from.
        collision: the collision description (as for :class:`dlsik.Robot`; the URDF loaders
            make it): ``collision`` and ``distances`` cover every link of the tree.
    """

    __slots__ = ("_tree", "_parents", "_bodies", "_tip_bodies", "_tshape", "_wshape", "_native_tree")

    def __init__(
        self,
        joints: Sequence[Joint],
        *,
        parents: Sequence[int],
        frames: Mapping[str, tuple[int, ArrayLike]],
        tips: Sequence[str],
        base: ArrayLike | None = None,
        name: str = "robot",
        configurations: Mapping[str, ArrayLike] | None = None,
        source: str = "",
        collision: Any = None,
    ) -> None:
        super().__init__(joints, base=base, name=name, configurations=configurations, source=source,
                         frames=frames, tip_name="tip", wrist_offset=None, collision=collision)
        self._parents = check_parents(parents, self._dof)
        if isinstance(tips, str) or not isinstance(tips, Sequence) or not tips:
            raise InputError(f"tips: expected a non-empty sequence of frame names, got {tips!r}")
        tips = tuple(tips)
        for t in tips:
            if not isinstance(t, str) or t not in self._frames:
                raise unknown_frame(t, self._name, tuple(self._frames))
        if len(set(tips)) != len(tips):
            raise InputError(f"tips: expected distinct names, got {list(tips)}")
        self._tips = tips
        self._tree, self._tip_bodies, self._jtype, self._frame_fix = normalise_tree(
            joints, self._parents, self._base, self._frames, tips)
        self._bodies = {name: _frozen_index(b) for b, name in enumerate(self._frames)}
        self._F = None  # type: ignore[assignment]  # no chain: robot.chain refuses (see chain)
        self._Fp = np.zeros((0, 4, 4))  # the chain fast path's guard: a status 2 if ever called
        self._tool = _frozen(np.eye(4))
        self._jshape = (6 * len(tips), self._dof)
        self._tshape = (len(tips), 4, 4)
        self._wshape = (self._dof, 3, 4)
        self._native_tree: Any = self._bootstrap_native_tree  # fk_jacobian(q) as one built-in: (T, J) or None

    def _bootstrap_native_tree(self, q: Any) -> Any:
        """The first ``fk_jacobian(q)`` of the tips: make this tree's built-in
        (:func:`dlsik.model._native.native_tree_function`; compiled or loaded once per process),
        keep it, call it."""
        from dlsik.model._native import native_tree_function

        self._native_tree = native_tree_function(self._tree, self._tip_bodies, self._dof) or _no_native
        return self._native_tree(q)

    @property
    def tips(self) -> tuple[str, ...]:
        """The tips' frame names, in the order of the stacked poses and Jacobian rows."""
        return self._tips

    @property
    def parents(self) -> tuple[int, ...]:
        """parents[i]: the index of joint i's parent joint (-1: the base)."""
        return self._parents

    @property
    def tree(self) -> FloatArray:
        """The packed tree P (n + m, 4, 4) the kernels take (:mod:`dlsik.model._tree_kernels`)."""
        return self._tree

    @property
    def tip_bodies(self) -> IntArray:
        """The tips' body indices (k,) in :attr:`tree`, in :attr:`tips` order."""
        return self._tip_bodies

    def body_index(self, frame: str) -> int:
        """The kernels' body index of a frame (for ``body_pose`` / ``body_jacobian``)."""
        return int(self._body(frame)[0])

    @property
    def chain(self) -> tuple[FloatArray, IntArray]:
        require_chain(self, "robot.chain (the serial-chain kernels)")
        raise AssertionError("unreachable")  # pragma: no cover

    def with_tool(self, tool: ArrayLike) -> Robot:
        require_chain(self, "with_tool (add a frame with Robot.from_urdf or TreeRobot(frames=...))")
        raise AssertionError("unreachable")  # pragma: no cover

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        spec = self._collision_spec
        if "collision" in self._cache:
            from dlsik.model.collision import fitted_spec

            spec = fitted_spec(self)
        return _rebuild_tree, (self._joints, self._parents, dict(self._frames), self._tips, self._base,
                               self._name, dict(self._configurations), self._source, spec)

    def _body(self, frame: Any) -> IntArray:
        hit = self._bodies.get(frame) if isinstance(frame, str) else None
        if hit is None:
            if frame == "tip":
                raise InputError(f"frame: {self._name} has several tips; name one of: {', '.join(self._tips)}")
            raise unknown_frame(frame, self._name, tuple(self._frames))
        return hit

    def _offset_of(self, point: Point | None) -> FloatArray:
        if point is None or (isinstance(point, str) and point == "tip"):
            return self._zero3
        if isinstance(point, str):
            raise InputError(f"point: a tree takes 'tip' or a (3,) offset in the frame, got {point!r}")
        offset = np.array(check_array(point, "point", [(3,)]))
        offset.setflags(write=False)  # read-only like the origin's: one compiled signature
        return offset

    def fk_jacobian(self, q: ArrayLike, *, point: Point | None = None, frame: str | None = None,
                    out: tuple[FloatArray, FloatArray] | None = None) -> tuple[FloatArray, FloatArray]:
        """Poses and geometric Jacobians of the tips, stacked, or of one ``frame``; batched.

        Args:
            q: joint positions (n,) or (B, n) in :attr:`joint_names` order [rad or m].
            point: ``"tip"``/None (each body's origin) or an offset (3,) [m] in the body frame.
            frame: a name of :attr:`frame_names` (a link of the tree or a tip); None: every tip.
            out: ``(T, J)`` arrays of the result's shapes, written in place and returned.
        Returns:
            Without ``frame``: T (k, 4, 4) and J (6k, n) (tip t: rows 6t .. 6t + 5), or
            (B, k, 4, 4) and (B, 6k, n). With ``frame``: (4, 4) and (6, n), or (B, 4, 4) and
            (B, 6, n). A joint off a body's path has a zero column.
        """
        if out is None and point is None and frame is None:
            TJ = self._native_tree(q)  # one C-contiguous float64 (n,) of finite values: the new (T, J), else None
            if TJ is not None:
                return TJ  # type: ignore[no-any-return]
        if out is None and point is None and type(q) is _NDARRAY and q.dtype is _F64 and q.ndim == 1:
            # the fast path (model/_fastpath.py): straight into the compiled kernel, which checks
            # sizes, finiteness and overlap; any status but 0 takes the validating path below
            bodies = self._tip_bodies if frame is None else self._bodies.get(frame)
            if bodies is not None:
                T = _empty(self._tshape if frame is None else (1, 4, 4))
                J = _empty(self._jshape if frame is None else (6, self._dof))
                if fast.TREE_FK_JAC(self._tree, bodies, q, _empty(self._wshape), T, J) == 0:
                    return (T, J) if frame is None else (T[0], J)
        qa = self._check_q(q)
        offset = self._offset_of(point)
        bodies = self._tip_bodies if frame is None else self._body(frame)
        batch = () if qa.ndim == 1 else (qa.shape[0],)
        t_shape = (*batch, *self._tshape) if frame is None else (*batch, 4, 4)
        j_shape = (*batch, *self._jshape) if frame is None else (*batch, 6, self._dof)
        T, J = (np.empty(t_shape), np.empty(j_shape)) if out is None else check_out(out, t_shape, j_shape, qa)
        Tk = T.reshape((*batch, -1, 4, 4))
        check_finite(qa, "q")
        if qa.ndim == 1:
            TK.bodies_fk_jac(self._tree, bodies, qa, offset, np.empty(self._wshape), Tk, J)
        else:
            TK.bodies_fk_jac_batch(self._tree, bodies, qa, offset, Tk, J)
        return (T, J) if out is None else out

    def fk(self, q: ArrayLike, *, frame: str | None = None) -> FloatArray:
        """Poses of the tips (k, 4, 4) (or (B, k, 4, 4)), or of ``frame``: (4, 4) (or (B, 4, 4))."""
        if type(q) is _NDARRAY and q.dtype is _F64 and q.ndim == 1:  # see fk_jacobian
            bodies = self._tip_bodies if frame is None else self._bodies.get(frame)
            if bodies is not None:
                T = _empty(self._tshape if frame is None else (1, 4, 4))
                if fast.TREE_FK(self._tree, bodies, q, _empty(self._wshape), T) == 0:
                    return T if frame is None else T[0]
        qa = self._check_q(q)
        bodies = self._tip_bodies if frame is None else self._body(frame)
        batch = () if qa.ndim == 1 else (qa.shape[0],)
        T = np.empty((*batch, *self._tshape) if frame is None else (*batch, 4, 4))
        Tk = T.reshape((*batch, -1, 4, 4))
        check_finite(qa, "q")
        if qa.ndim == 1:
            TK.bodies_fk(self._tree, bodies, qa, np.empty(self._wshape), Tk)
        else:
            TK.bodies_fk_batch(self._tree, bodies, qa, Tk)
        return T

    def jacobian(self, q: ArrayLike, *, point: Point | None = None, frame: str | None = None) -> FloatArray:
        """The stacked tips' Jacobian (6k, n), or ``frame``'s (6, n); batched (see :meth:`fk_jacobian`)."""
        return self.fk_jacobian(q, point=point, frame=frame)[1]

    def frames(self, q: ArrayLike) -> FloatArray:
        """Poses (n + k, 4, 4) in the base frame: each joint's child frame, then each tip."""
        qa = self._check_q(q)
        if qa.ndim != 1:
            raise InputError(f"q: frames takes one configuration of shape ({self._dof},), got {qa.shape}")
        check_finite(qa, "q")
        W = np.empty(self._wshape)
        TK.bodies_fk(self._tree, self._tip_bodies, qa, W, np.empty(self._tshape))
        out = np.zeros((self._dof + len(self._tips), 4, 4))
        out[:self._dof, :3] = W
        out[:self._dof, 3, 3] = 1.0
        out[:self._dof] = out[:self._dof] @ self._frame_fix
        out[self._dof:] = self.fk(qa)
        return out

    def __repr__(self) -> str:
        return f"TreeRobot(name={self._name!r}, dof={self._dof}, tips={list(self._tips)}, joints={list(self._names)})"


def _frozen_index(b: int) -> IntArray:
    a = np.array([b], dtype=np.int64)
    a.setflags(write=False)  # read-only like the tips' array: one compiled signature
    return a


def _rebuild_tree(joints: tuple[Joint, ...], parents: tuple[int, ...], frames: dict[str, Any], tips: tuple[str, ...],
                  base: FloatArray, name: str, configurations: dict[str, FloatArray], source: str,
                  collision: Any = None) -> TreeRobot:
    """The :class:`TreeRobot` that ``TreeRobot.__reduce__`` describes."""
    return TreeRobot(joints, parents=parents, frames=frames, tips=tips, base=base, name=name,
                     configurations=configurations, source=source, collision=collision)

