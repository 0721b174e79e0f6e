"""The immutable serial-chain robot model: limits, names, FK and geometric Jacobians.

A :class:`Robot` never changes after construction (its arrays are read-only); everything
that evolves over time lives in explicit objects elsewhere (docs/architecture.md rule 1).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any, Literal

import numpy as np

from dlsik._typing import ArrayLike, FloatArray, IntArray
from dlsik.errors import InputError, ModelInputError
from dlsik.model import _fastpath as fast
from dlsik.model import _kernels as K
from dlsik.model import _native as native
from dlsik.model._attributes import RobotAttributes
from dlsik.model._chain import normalise
from dlsik.model._constructors import RobotConstructors
from dlsik.model._frames import check_frames, default_frames, frame_fk_jacobian, sub_chain, unknown_frame
from dlsik.model.joint import MAX_ABS, Joint
from dlsik.model.wrist import spherical_wrist_offset
from dlsik.validation import check_array, check_finite, check_pose

__all__ = ["Robot"]

_F64 = np.dtype(np.float64)
_NDARRAY = np.ndarray
_POSE = (4, 4)
_empty = np.empty


Point = ArrayLike | Literal["tip", "wrist"]


def _no_native(q: Any) -> None:
    """Where :mod:`dlsik.model._native` cannot run: no result (None), the other paths take every call."""


def _frozen(a: FloatArray) -> FloatArray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


class Robot(RobotConstructors, RobotAttributes):
    """An immutable serial chain of revolute, continuous and prismatic joints.

    ``T_base_tip(q) = base @ J_0(q_0) @ ... @ J_{n-1}(q_{n-1}) @ tool`` with
    ``J_i(q) = origin_i @ motion(axis_i, q + offset_i)``.

    Args:
        joints: the actuated joints, base to tip.
        base: fixed transform (4, 4) from the base (world) frame to the chain's root.
        tool: fixed transform (4, 4) from the last joint's moving frame to the tip.
        name: a short name (``"irb2000"``).
        configurations: named joint configurations (``"home"``, ``"wrist_singular"``, ...).
        wrist_offset: the wrist centre (3,) [m] in the tip frame, for spherical-wrist arms
            (``robot.jacobian(q, point="wrist")``); ``"auto"`` (default): found from the
            geometry, the point where the axes of the last three revolute joints meet
            (:func:`dlsik.model.wrist.spherical_wrist_offset`), or None when they do not meet;
            None: no wrist centre.
        source: where the parameters come from.
        frames: named frames of the chain, name -> ``(k, T)``: the frame moves with the first
            k joints and sits at T (4, 4) in joint k-1's child frame (in the base link for
            k = 0). Default: ``"base"`` and one frame per joint, named after it.
        collision: the description :attr:`collision` is built from (a
            ``dlsik.model._collision_urdf.CollisionSpec``; the URDF loaders and the built-ins
            make it), or None: no collision geometry.
        tip_name: the tip's name in :attr:`tips` (a URDF chain: the tip link), also accepted
            as a key of a ``solve_ik`` target dict.
    """

    __slots__ = (
        "_joints", "_base", "_tool", "_name", "_configurations", "_wrist_offset", "_source",
        "_F", "_jtype", "_frame_fix", "_lower", "_upper", "_vel", "_names", "_dof", "_zero3",
        "_continuous", "_qshape", "_jshape", "_frames", "_cache", "_Fp", "_last_out", "_collision_spec", "_tips",
        "_native", "_native_fk", "_native_jac",
    )

    def __init__(
        self,
        joints: Sequence[Joint],
        *,
        base: ArrayLike | None = None,
        tool: ArrayLike | None = None,
        name: str = "robot",
        configurations: Mapping[str, ArrayLike] | None = None,
        wrist_offset: ArrayLike | Literal["auto"] | None = "auto",
        source: str = "",
        frames: Mapping[str, tuple[int, ArrayLike]] | None = None,
        collision: Any = None,
        tip_name: str = "tip",
    ) -> None:
        joints = tuple(joints)
        if not joints:
            raise ModelInputError("a robot needs at least one actuated joint, got none")
        if not all(isinstance(j, Joint) for j in joints):
            bad = next(j for j in joints if not isinstance(j, Joint))
            raise InputError(f"joints: expected a sequence of dlsik.Joint, got an item of type {type(bad).__name__}")
        names = tuple(j.name for j in joints)
        if len(set(names)) != len(names):
            raise ModelInputError(f"joint names must be unique, got {list(names)}")
        self._joints = joints
        self._dof = len(joints)
        self._names = names
        self._base = _frozen(np.eye(4) if base is None else check_pose(base, "base"))
        self._tool = _frozen(np.eye(4) if tool is None else check_pose(tool, "tool"))
        for what, pose in (("base", self._base), ("tool", self._tool)):
            if np.abs(pose[:3, 3]).max() > MAX_ABS:
                raise ModelInputError(f"{what}: translation expected within +-{MAX_ABS:g} m, got {pose[:3, 3].tolist()}")
        self._name = str(name)
        if not isinstance(tip_name, str):
            raise InputError(f"tip_name: expected a str, got {type(tip_name).__name__} {tip_name!r}")
        self._tips = (tip_name,)
        self._source = str(source)
        self._lower = _frozen([j.lower for j in joints])
        self._upper = _frozen([j.upper for j in joints])
        self._vel = _frozen([j.velocity_limit for j in joints])
        self._continuous = np.array([j.type == "continuous" for j in joints])
        self._continuous.setflags(write=False)
        self._zero3 = _frozen(np.zeros(3))
        self._qshape = (self._dof,)
        self._jshape = (6, self._dof)
        if isinstance(wrist_offset, str) and wrist_offset == "auto":
            wrist_offset = spherical_wrist_offset(joints, self._base, self._tool)
        self._wrist_offset = None if wrist_offset is None else _frozen(check_array(wrist_offset, "wrist_offset", [(3,)]))
        self._F, self._jtype, self._frame_fix = normalise(joints, self._base, self._tool)
        self._Fp = K.pack_chain(self._F, self._jtype)  # the per-call fast path's one chain argument
        self._last_out: Any = (None, None, None)  # the last out=(T, J) of fk_jacobian that passed every check
        self._native: Any = self._bootstrap_native  # fk_jacobian(q) as one built-in: q -> (T, J) or None
        self._native_fk: Any = self._bootstrap_native_fk  # fk(q): q -> T or None
        self._native_jac: Any = self._bootstrap_native_jac  # jacobian(q): q -> J or None
        self._frames = MappingProxyType(default_frames(names) if frames is None else check_frames(frames, self._dof))
        self._cache: dict[Any, Any] = {}  # per-robot kernel arrays of other layers; never pickled
        configs: dict[str, FloatArray] = {}
        for key, value in (configurations or {}).items():
            configs[str(key)] = _frozen(check_array(value, f"configurations[{key!r}]", [(self._dof,)]))
        self._configurations = MappingProxyType(configs)
        self._collision_spec = collision

    @property
    def collision(self) -> Any:
        """The collision model (:class:`dlsik.model.collision.CollisionModel`): per link its
        shapes (URDF ``<collision>``; meshes and cylinders as enclosing capsules) and margins,
        and the self-collision pairs. Built on first use (meshes are read then)."""
        model = self._cache.get("collision")
        if model is None:
            from dlsik.model.collision import build_model

            model = self._cache["collision"] = build_model(self, self._collision_spec)
        return model

    def distances(self, q: ArrayLike, scene: Any = None) -> Any:
        """Signed distances [m] of the self-collision pairs, then of every link with shapes to
        every obstacle of ``scene`` (a :class:`dlsik.Scene`): ``d.pairs`` [(name_a, name_b)],
        ``d.distance`` (P,) for q (n,), (B, P) for q (B, n). Never above the true distance."""
        fn = _ROBOT_DISTANCES
        if fn is None:
            fn = _robot_distances()
        return fn(self, q, scene)

    def with_tool(self, tool: ArrayLike) -> Robot:
        """A copy with the tool transform (4, 4) appended after the current tip."""
        tool = check_pose(tool, "tool")
        wrist = None  # the same wrist centre, in the new tip frame: R_tool^T (p - p_tool)
        if self._wrist_offset is not None:
            wrist = tool[:3, :3].T @ (self._wrist_offset - tool[:3, 3])
        return Robot(
            self._joints, base=self._base, tool=self._tool @ tool, name=self._name,
            configurations=self._configurations, wrist_offset=wrist, source=self._source, frames=self._frames,
            collision=self._collision_spec,
        )

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        """Pickle by the constructor's arguments (for multiprocessing and Dask workers); a
        collision model already built travels fitted (its meshes are not read again)."""
        spec = self._collision_spec
        if "collision" in self._cache:
            from dlsik.model.collision import fitted_spec

            spec = fitted_spec(self)
        return _rebuild, (self._joints, self._base, self._tool, self._name, dict(self._configurations),
                          self._wrist_offset, self._source, dict(self._frames), spec, self._tips[0])

    def _check_q(self, q: Any) -> FloatArray:
        """q (n,) or (B, n) as a writable C-contiguous float64 array: the one type the kernels
        are compiled for (a read-only or strided input is copied, never compiled for anew)."""
        if (type(q) is np.ndarray and q.dtype == _F64 and q.ndim == 1 and q.shape[0] == self._dof
                and q.flags.c_contiguous and q.flags.writeable):
            return q
        qa = check_array(q, "q", [(self._dof,), (None, self._dof)], finite=False)
        return qa if qa.flags.writeable else qa.copy()

    def _offset(self, point: Point | None) -> FloatArray:
        if point is None or (isinstance(point, str) and point == "tip"):
            return self._zero3
        if isinstance(point, str):
            if point != "wrist":
                raise InputError(f"point: expected 'tip', 'wrist' or a (3,) offset in the tip frame, got {point!r}")
            if self._wrist_offset is None:
                raise InputError(f"point: {self._name} has no wrist centre (wrist_offset is None)")
            return self._wrist_offset
        offset = np.array(check_array(point, "point", [(3,)]))
        offset.setflags(write=False)  # read-only like the tip's and the wrist's: one compiled signature
        return offset

    def fk_jacobian(self, q: ArrayLike, *, point: Point | None = None, frame: str | None = None,
                    out: tuple[FloatArray, FloatArray] | None = None) -> tuple[FloatArray, FloatArray]:
        """Pose (4, 4) and geometric Jacobian (6, n) of the tip, in one pass; batched for q (B, n).

        Args:
            q: joint positions (n,) or (B, n) [rad or m].
            point: where the Jacobian's linear part is taken: ``"tip"`` (default),
                ``"wrist"`` (the wrist centre) or an offset (3,) [m] in the tip frame.
            frame: a name of :attr:`frame_names` instead of the tip (``None`` or ``"tip"``: the
                tip); the Jacobian's columns of the joints after that frame are zero.
            out: ``(T, J)`` float64 C-contiguous writable arrays of the result's shapes, written
                in place and returned (for loops that reuse their arrays: the fastest call, see
                ``benchmarks/kinematics.py``; a tuple is checked in full on its first use).
        Returns:
            ``(T_base_frame, J)``: (4, 4) and (6, n), or (B, 4, 4) and (B, 6, n); fresh arrays
            unless ``out`` is given.
        """
        # fast paths (see _fastpath): one float64 configuration at the tip, straight into the
        # compiled kernel, which checks sizes, finiteness and overlap; anything else, or any
        # status but 0, takes the validating path below (and raises there)
        if out is None:
            if point is None and frame is None and type(q) is _NDARRAY and q.dtype is _F64 and q.ndim == 1:
                T = _empty(_POSE)
                J = _empty(self._jshape)
                if fast.FK_JAC(self._Fp, q, T, J) == 0:
                    return T, J
        elif point is None and frame is None:  # the loop that reuses its arrays is the one that counts
            last = self._last_out  # (out, T view, J view): one slot, so threads never mix them
            if out is last[0] and type(q) is _NDARRAY and q.dtype is _F64 and q.ndim == 1 \
                    and fast.FK_JAC(self._Fp, q, last[1], last[2]) == 0:
                return out
            if type(q) is _NDARRAY and q.dtype is _F64 and q.ndim == 1:
                self._accept_out(out, q)
                last = self._last_out
                if fast.FK_JAC(self._Fp, q, last[1], last[2]) == 0:
                    return out
        qa = self._check_q(q)
        offset = self._offset(point)
        batch = () if qa.ndim == 1 else (qa.shape[0],)
        T, J = (np.empty((*batch, 4, 4)), np.empty((*batch, *self._jshape))) if out is None else \
            fast.check_out(out, (*batch, 4, 4), (*batch, *self._jshape), qa)
        if frame is not None and frame != "tip":
            return self._frame_fk_jacobian(qa, frame, offset, T, J)
        if qa.ndim == 1:
            if not K.fk_jac(self._F, self._jtype, qa, offset, T, J):
                check_finite(qa, "q")
            return T, J
        check_finite(qa, "q")
        K.fk_jac_batch(self._F, self._jtype, qa, offset, T, J)
        return T, J

    def _bootstrap_native(self, q: Any) -> Any:
        """The first ``fk_jacobian(q)`` of this robot: make its built-in (:mod:`dlsik.model._native`;
        compiled or loaded from numba's cache once per process), keep it, call it."""
        self._native = native.native_function(self._Fp, "fk_jacobian") or _no_native
        return self._native(q)

    def _bootstrap_native_fk(self, q: Any) -> Any:
        """As :meth:`_bootstrap_native` for ``fk(q)``, once the process's first ``fk`` of one
        array has run (it may run interpreted rather than wait for a compilation, see
        ``_fastpath._bootstrap_fk``; until then the other paths take the call)."""
        if not fast._INTERPRETED_FK:
            return None
        self._native_fk = native.native_function(self._Fp, "fk") or _no_native
        return self._native_fk(q)

    def _bootstrap_native_jac(self, q: Any) -> Any:
        """As :meth:`_bootstrap_native` for ``jacobian(q)``."""
        self._native_jac = native.native_function(self._Fp, "jacobian") or _no_native
        return self._native_jac(q)

    def _accept_out(self, out: Any, q: FloatArray) -> None:
        """Check ``out`` = (T (4, 4), J (6, n)) in full once and remember it with views of its
        arrays: the usual loop passes the same tuple every call, and the views keep the shape,
        dtype and strides that were checked even if the caller reshapes T or J in place (an
        overlap with a later q is the kernel's to find)."""
        T, J = fast.check_out(out, (4, 4), self._jshape, q)
        self._last_out = (out, T.view(), J.view())

    def fk(self, q: ArrayLike, *, frame: str | None = None) -> FloatArray:
        """Pose T_base_tip (4, 4) for q (n,), or (B, 4, 4) for q (B, n).

        ``frame``: a name of :attr:`frame_names` instead of the tip (``None``/``"tip"``: the tip).
        """
        if frame is None:  # see fk_jacobian
            T = self._native_fk(q)
            if T is not None:
                return T  # type: ignore[no-any-return]
        if frame is None and type(q) is _NDARRAY and q.dtype is _F64 and q.ndim == 1:
            T = _empty(_POSE)
            if fast.FK(self._Fp, q, T) == 0:
                return T
        qa = self._check_q(q)
        F, jtype, k = self._F, self._jtype, self._dof
        if frame is not None and frame != "tip":
            F, jtype, k = self._frame_chain(frame)
            check_finite(qa, "q")  # the joints after the frame too: bad input is refused, not ignored
        if qa.ndim == 1:
            T = np.empty((4, 4))
            if not K.fk_only(F, jtype, qa[:k], T):
                check_finite(qa, "q")
            return T
        check_finite(qa, "q")
        T = np.empty((qa.shape[0], 4, 4))
        K.fk_batch(F, jtype, qa if k == self._dof else np.ascontiguousarray(qa[:, :k]), T)
        return T

    def jacobian(self, q: ArrayLike, *, point: Point | None = None, frame: str | None = None) -> FloatArray:
        """Geometric Jacobian (6, n) [linear; angular] in the base frame; (B, 6, n) for a batch.

        ``point`` and ``frame`` as in :meth:`fk_jacobian` (``point="wrist"`` gives the
        wrist-centre Jacobian; with a ``frame``, a point is an offset in that frame).
        """
        if point is None and frame is None:  # see fk_jacobian
            J = self._native_jac(q)
            if J is not None:
                return J  # type: ignore[no-any-return]
        if point is None and frame is None and type(q) is _NDARRAY and q.dtype is _F64 and q.ndim == 1:
            J = _empty(self._jshape)
            if fast.JAC(self._Fp, q, J) == 0:
                return J
        return self.fk_jacobian(q, point=point, frame=frame)[1]

    @property
    def tips(self) -> tuple[str, ...]:
        """The tips' names: a 1-tuple for a chain (a URDF chain's tip link, else ``"tip"``)."""
        return self._tips

    @property
    def frame_names(self) -> tuple[str, ...]:
        """Names ``fk``/``jacobian`` take as ``frame``, base to tip (a URDF's chain links);
        ``"tip"`` always means the tip."""
        return tuple(self._frames)

    def _frame_chain(self, frame: Any) -> tuple[FloatArray, IntArray, int]:
        """Kernel arrays of the chain truncated at ``frame`` (built once per frame, kept here)."""
        key = ("frame", frame)
        hit = self._cache.get(key) if isinstance(frame, str) else None
        if hit is None:
            if not isinstance(frame, str) or frame not in self._frames:
                raise unknown_frame(frame, self._name, tuple(self._frames))
            hit = self._cache[key] = sub_chain(self._F, self._jtype, self._frame_fix, self._base, self._frames[frame])
        return hit

    def _frame_fk_jacobian(self, qa: FloatArray, frame: str, offset: FloatArray, T: FloatArray,
                           J: FloatArray) -> tuple[FloatArray, FloatArray]:
        check_finite(qa, "q")
        return frame_fk_jacobian(*self._frame_chain(frame), qa, offset, T, J)

    def frames(self, q: ArrayLike) -> FloatArray:
        """Poses (n + 1, 4, 4) in the base frame: each joint's child frame, then the tip."""
        qa = self._check_q(q)
        if qa.ndim != 1:
            raise InputError(f"q: frames takes one configuration of shape ({self._dof},), got {qa.shape}")
        check_finite(qa, "q")
        out = np.empty((self._dof + 1, 4, 4))
        K.fk_frames(self._F, self._jtype, qa, out)
        out[:-1] = out[:-1] @ self._frame_fix
        return out

    def __repr__(self) -> str:
        return f"Robot(name={self._name!r}, dof={self._dof}, joints={list(self._names)})"


# dlsik.model.collision.robot_distances, imported on the first call of Robot.distances (so that
# `import dlsik` does not import the geometry), then read from here: an import statement in the
# method cost about 1 us per call, a sixth of a call (benchmarks/distances.py)
_ROBOT_DISTANCES: Any = None


def _robot_distances() -> Any:
    global _ROBOT_DISTANCES
    from dlsik.model.collision import robot_distances

    _ROBOT_DISTANCES = robot_distances
    return robot_distances


def _rebuild(joints: tuple[Joint, ...], base: FloatArray, tool: FloatArray, name: str,
             configurations: dict[str, FloatArray], wrist_offset: FloatArray | None, source: str,
             frames: dict[str, tuple[int, FloatArray]] | None = None, collision: Any = None,
             tip_name: str = "tip") -> Robot:
    """The :class:`Robot` that ``Robot.__reduce__`` describes."""
    return Robot(joints, base=base, tool=tool, name=name, configurations=configurations,
                 wrist_offset=wrist_offset, source=source, frames=frames, collision=collision,
                 tip_name=tip_name)


# ---------------------------------------------------------------------------- the per-call form of fk_jacobian

_POSITIONAL_END: Any = object()  # fills _fk_jacobian_call's guard parameter when the call gives no third argument
_FK_JACOBIAN = Robot.fk_jacobian  # the declared method: the validating path and what the docs show


def _fk_jacobian_call(self: Robot, q: Any, _more: Any = _POSITIONAL_END, point: Any = None, frame: Any = None,
                      out: Any = None) -> tuple[FloatArray, FloatArray]:
    """What ``Robot.fk_jacobian`` runs: its two fast paths, then the declared method.

    The same calls as the declared method's keyword-only signature (which ``inspect.signature``
    and the docs show, through ``__wrapped__``): a third positional argument fills the guard
    ``_more`` and raises TypeError. Declared without keyword-only parameters because CPython
    3.11 specialises only the call of such a function (its keyword-only options kept a warm
    ``robot.fk_jacobian(q)`` off the specialised call: 50-60 ns of about 0.95 us, Panda,
    thread CPU time, best of 40 loops of 4,000 calls).
    """
    if out is None:
        if point is None and frame is None and _more is _POSITIONAL_END:
            TJ = self._native(q)  # one C-contiguous float64 (n,) of finite values: the new (T, J), else None
            if TJ is not None:
                return TJ  # type: ignore[no-any-return]
        if point is None and frame is None and _more is _POSITIONAL_END and type(q) is _NDARRAY \
                and q.dtype is _F64 and q.ndim == 1:
            T = _empty(_POSE)
            J = _empty(self._jshape)
            if fast.FK_JAC(self._Fp, q, T, J) == 0:
                return T, J
    elif point is None and frame is None and _more is _POSITIONAL_END:
        last = self._last_out
        if out is last[0] and type(q) is _NDARRAY and q.dtype is _F64 and q.ndim == 1 \
                and fast.FK_JAC(self._Fp, q, last[1], last[2]) == 0:
            return out
    if _more is not _POSITIONAL_END:
        raise TypeError("Robot.fk_jacobian() takes 2 positional arguments (self, q) but more were given; "
                        "point, frame and out are keyword-only")
    return _FK_JACOBIAN(self, q, point=point, frame=frame, out=out)


Robot.fk_jacobian = functools.update_wrapper(_fk_jacobian_call, _FK_JACOBIAN)  # type: ignore[method-assign]
