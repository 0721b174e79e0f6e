"""MJCF (MuJoCo XML) models: the chain between two bodies, read from MuJoCo's compiled model.

Optional extra ``dlsik[mjcf]`` (the ``mujoco`` package). MuJoCo compiles the file (includes,
defaults, degrees to radians, ``<frame>``s) and dlsik reads the result, so what it builds is
what MuJoCo simulates. MuJoCo's kinematics (``mj_kinematics``): a body sits at
``(body_pos, body_quat)`` (quaternion w, x, y, z) in its parent's frame; then each of its joints
in order, a hinge as ``Trans(p) Rot(axis, qpos - qpos0) Trans(-p)`` (``p = jnt_pos``, both in
the body frame as moved by the earlier joints), a slide as ``Trans(axis (qpos - qpos0))``.
In :class:`dlsik.Joint` form a hinge is ``origin = pending @ Trans(p)``, ``offset = -qpos0``,
and ``Trans(-p)`` starts the next fixed transform. A hinge without a range is
``continuous``; MJCF has no velocity limits (inf). Ball and free joints on the chain are
refused. The tip names a body or a site; the base a body (default: the world body).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import ModelInputError
from dlsik.model.joint import Joint

__all__ = ["from_mjcf", "mjcf_chain"]

_HINGE, _SLIDE = 3, 2
_KIND = {0: "free", 1: "ball", 2: "slide", 3: "hinge"}


def _pose(pos: Any, quat: Any) -> FloatArray:
    """(4, 4) transform of a position (3,) and a unit quaternion (w, x, y, z)."""
    w, x, y, z = (float(v) for v in quat)
    T = np.eye(4)
    T[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    T[:3, 3] = pos
    return T


def _trans(p: Any) -> FloatArray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _load(path: str | Path) -> Any:
    if not isinstance(path, (str, Path)):
        raise ModelInputError(f"path: expected an MJCF file path (str or Path), got {type(path).__name__}")
    try:
        import mujoco
    except ImportError:
        raise ModelInputError(f"mjcf: {path} needs the 'mujoco' package: pip install 'dlsik[mjcf]'") from None
    if not Path(path).is_file():
        raise ModelInputError(f"path: MJCF file not found: {str(path)!r}")
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:  # MuJoCo's compiler errors
        raise ModelInputError(f"mjcf: MuJoCo cannot compile {path}: {exc}") from None


def _names(model: Any, kind: str, count: int) -> list[str]:
    return [getattr(model, kind)(i).name for i in range(count)]


def _body_path(model: Any, bodies: list[str], tip_body: int, base_body: int, tip: str, base: str, path: Any) -> list[int]:
    chain = []
    b = tip_body
    while b != base_body:
        if b == 0:
            raise ModelInputError(f"tip: body {tip!r} is not below base {base!r} in {path}")
        chain.append(b)
        b = int(model.body_parentid[b])
    return chain[::-1]


def _joint(model: Any, j: int, name: str, origin: FloatArray) -> Joint:
    kind = "prismatic" if model.jnt_type[j] == _SLIDE else "revolute"
    lower, upper = -math.inf, math.inf
    if bool(model.jnt_limited[j]):
        lower, upper = (float(v) for v in model.jnt_range[j])
    elif kind == "revolute":
        kind = "continuous"
    return Joint(name=name, type=kind, origin=origin, axis=np.array(model.jnt_axis[j], dtype=float),  # type: ignore[arg-type]
                 lower=lower, upper=upper, offset=-float(model.qpos0[model.jnt_qposadr[j]]))


def mjcf_chain(path: str | Path, tip: str, base: str | None = None) -> tuple[str, list[Joint], FloatArray, dict[str, tuple[int, FloatArray]]]:
    """``(model name, joints, tool (4, 4), frames)`` of the chain from body ``base`` to ``tip``."""
    model = _load(path)
    bodies = _names(model, "body", model.nbody)
    sites = _names(model, "site", model.nsite)
    base = bodies[0] if base is None else base
    if base not in bodies:
        raise ModelInputError(f"base: unknown body {base!r} in {path}; bodies: {', '.join(bodies)}")
    if tip in bodies:
        tip_body, tip_T = bodies.index(tip), np.eye(4)
    elif tip in sites:
        s = sites.index(tip)
        tip_body, tip_T = int(model.site_bodyid[s]), _pose(model.site_pos[s], model.site_quat[s])
    else:
        raise ModelInputError(f"tip: unknown body or site {tip!r} in {path}; bodies: {', '.join(bodies)}; "
                              f"sites: {', '.join(sites) or '(none)'}")
    joints: list[Joint] = []
    pending = np.eye(4)
    frames: dict[str, tuple[int, FloatArray]] = {base: (0, np.eye(4))}
    for b in _body_path(model, bodies, tip_body, bodies.index(base), tip, base, path):
        pending = pending @ _pose(model.body_pos[b], model.body_quat[b])
        for j in range(int(model.body_jntadr[b]), int(model.body_jntadr[b]) + int(model.body_jntnum[b])):
            name = model.joint(j).name or f"joint{j}"
            if model.jnt_type[j] not in (_HINGE, _SLIDE):
                raise ModelInputError(f"mjcf: joint {name!r} of body {bodies[b]!r} in {path} is a "
                                      f"{_KIND[int(model.jnt_type[j])]} joint; a chain takes hinge and slide joints")
            hinge = model.jnt_type[j] == _HINGE
            joints.append(_joint(model, j, name, pending @ _trans(model.jnt_pos[j]) if hinge else pending))
            pending = _trans(-np.asarray(model.jnt_pos[j])) if hinge else np.eye(4)
        frames[bodies[b]] = (len(joints), pending)
    if not joints:
        raise ModelInputError(f"mjcf: no hinge or slide joint between base {base!r} and tip {tip!r} in {path}")
    if tip not in frames:
        frames[tip] = (len(joints), pending @ tip_T)
    name = bytes(model.names).split(b"\0", 1)[0].decode(errors="replace") or Path(path).stem  # <mujoco model=>
    return name, joints, pending @ tip_T, frames


def from_mjcf(cls: Any, path: str | Path, tip: str, base: str | None, kwargs: dict[str, Any]) -> Any:
    """``Robot.from_mjcf``; keywords as :class:`dlsik.Robot` (a ``tool`` is appended)."""
    from dlsik.validation import check_pose

    if isinstance(tip, (tuple, list)):
        from dlsik.model._tree import check_tip_names
        from dlsik.model.loaders import from_parts

        tips = check_tip_names(tip)
        if len(tips) > 1:
            chains = [mjcf_chain(path, t, base) for t in tips]
            return from_parts([(t, c[1], c[3]) for t, c in zip(tips, chains)], chains[0][0], str(path), kwargs)
        tip = tips[0]
    name, joints, tool, frames = mjcf_chain(path, tip, base)
    kwargs.setdefault("tip_name", tip)
    kwargs.setdefault("name", name)
    kwargs.setdefault("source", str(path))
    kwargs.setdefault("frames", frames)
    user_tool = kwargs.pop("tool", None)
    if user_tool is not None:
        tool = tool @ check_pose(user_tool, "tool")
    return cls(joints, tool=tool, **kwargs)
