"""The serial chain between two links of a URDF file, in :class:`dlsik.Joint` form.

Parsing uses the ROS parser ``urdf_parser_py`` (PyPI ``urdfdom-py``); everything it does not
need (meshes, materials, ``<gazebo>``, ``<transmission>``, ``<safety_controller>``, branches
off the chain such as grippers and their mimic joints) is ignored. Fixed joints are folded
into the origin of the next actuated joint, or into the tool transform after the last one.

URDF conventions (ROS wiki, ``urdf/XML/joint``): a joint's ``<origin xyz rpy>`` is the fixed
transform from the parent link frame to the joint frame, with the fixed-axis roll-pitch-yaw
rotation ``R = Rz(yaw) Ry(pitch) Rx(roll)``; the joint then moves about (revolute, continuous)
or along (prismatic) ``<axis xyz>`` (default ``1 0 0``) in the joint frame, which is the child
link frame.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import UrdfError
from dlsik.model.joint import Joint

__all__ = ["UrdfChain", "chain_from_urdf", "chain_from_urdf_string", "transform_from_xyz_rpy"]

_ACTUATED = ("revolute", "continuous", "prismatic")
_MAX_LISTED = 40  # links listed in an "unknown link" message
_IGNORED_TAGS = frozenset({"transmission", "gazebo"})


@dataclass(frozen=True)
class UrdfChain:
    """The chain from ``base`` to ``tip`` of a URDF.

    Attributes:
        name: the ``<robot name>``.
        joints: the actuated joints, base to tip (fixed joints folded into their origins).
        base: (4, 4) transform from the ``base`` link to the chain's root (the identity: fixed
            joints before the first actuated joint are folded into its origin).
        tool: (4, 4) transform from the last actuated joint's child link to the ``tip`` link.
        links: the link names along the chain, base to tip.
    """

    name: str
    joints: tuple[Joint, ...]
    base: FloatArray = field(default_factory=lambda: np.eye(4))
    tool: FloatArray = field(default_factory=lambda: np.eye(4))
    links: tuple[str, ...] = ()


def transform_from_xyz_rpy(xyz: Any, rpy: Any) -> FloatArray:
    """(4, 4) transform of a URDF ``<origin>``: translation xyz [m], R = Rz(y) Ry(p) Rx(r) [rad]."""
    x, y, z = (0.0, 0.0, 0.0) if xyz is None else (float(v) for v in xyz)
    r, p, w = (0.0, 0.0, 0.0) if rpy is None else (float(v) for v in rpy)
    cr, sr = math.cos(r), math.sin(r)
    cp, sp = math.cos(p), math.sin(p)
    cw, sw = math.cos(w), math.sin(w)
    return np.array(
        [
            [cw * cp, cw * sp * sr - sw * cr, cw * sp * cr + sw * sr, x],
            [sw * cp, sw * sp * sr + cw * cr, sw * sp * cr - cw * sr, y],
            [-sp, cp * sr, cp * cr, z],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


@contextlib.contextmanager
def _quiet_parser() -> Iterator[None]:
    """Silence urdf_parser_py's stderr warnings about tags it does not know (gazebo, ...)."""
    import urdf_parser_py.xml_reflection as xmlr
    import urdf_parser_py.xml_reflection.core as core

    saved = (core.on_error, getattr(xmlr, "on_error", None))
    quiet = lambda message: None  # noqa: E731
    core.on_error = quiet
    xmlr.on_error = quiet
    try:
        yield
    finally:
        core.on_error = saved[0]
        if saved[1] is not None:
            xmlr.on_error = saved[1]


def _parse(text: bytes, source: str) -> Any:
    """The urdf_parser_py model of ``text``, without the elements kinematics never reads."""
    from lxml import etree
    from urdf_parser_py.urdf import URDF

    try:
        root = etree.fromstring(text)
    except etree.XMLSyntaxError as exc:
        raise UrdfError(f"urdf: malformed XML in {source}: {exc}") from exc
    # old-style PR2 <transmission type=...> and <gazebo> blocks make the parser raise or warn
    for child in list(root):
        if isinstance(child.tag, str) and child.tag in _IGNORED_TAGS:
            root.remove(child)
    try:
        with _quiet_parser():
            return URDF.from_xml_string(etree.tostring(root))
    except Exception as exc:  # the parser raises assorted types (ParseError, AssertionError, ...)
        raise UrdfError(f"urdf: cannot parse {source} as a URDF robot: {type(exc).__name__}: {exc}") from exc


def _check_link(model: Any, link: str, what: str, source: str) -> None:
    if not isinstance(link, str):
        raise UrdfError(f"{what}: expected a link name (str), got {type(link).__name__}")
    if link not in model.link_map:
        names = list(model.link_map)
        listed = ", ".join(names[:_MAX_LISTED]) + (f", ... ({len(names)} in all)" if len(names) > _MAX_LISTED else "")
        raise UrdfError(f"{what}: unknown link {link!r} in {source}; links: {listed}")


def _root(model: Any, source: str) -> str:
    roots = [name for name in model.link_map if name not in model.parent_map]
    if len(roots) != 1:
        raise UrdfError(f"urdf: expected exactly one root link in {source}, got {roots or 'none'}")
    return roots[0]


def _path(model: Any, base: str, tip: str, source: str) -> list[Any]:
    """URDF joints from base to tip (parents first)."""
    joints: list[Any] = []
    link = tip
    while link != base:
        if link not in model.parent_map:
            raise UrdfError(f"tip: link {tip!r} is not below base {base!r} in {source}")
        joint_name, link = model.parent_map[link]
        joints.append(model.joint_map[joint_name])
    joints.reverse()
    return joints


def _limits(j: Any) -> tuple[float, float, float]:
    lim = j.limit
    if j.type == "continuous" or lim is None:
        lower, upper = -math.inf, math.inf
    else:
        lower = -math.inf if lim.lower is None else float(lim.lower)
        upper = math.inf if lim.upper is None else float(lim.upper)
    velocity = math.inf
    if lim is not None and lim.velocity is not None and float(lim.velocity) > 0:
        velocity = float(lim.velocity)
    return lower, upper, velocity


def _build(model: Any, tip: str, base: str | None, source: str) -> UrdfChain:
    _check_link(model, tip, "tip", source)
    if base is None:
        base = _root(model, source)
    else:
        _check_link(model, base, "base", source)
    urdf_joints = _path(model, base, tip, source)
    joints: list[Joint] = []
    pending = np.eye(4)
    for j in urdf_joints:
        origin = j.origin
        T = transform_from_xyz_rpy(None if origin is None else origin.xyz, None if origin is None else origin.rpy)
        if j.type == "fixed":
            pending = pending @ T
            continue
        if j.type not in _ACTUATED:
            raise UrdfError(
                f"urdf: joint {j.name!r} between {base!r} and {tip!r} in {source} is {j.type}; "
                f"a chain takes only fixed, {', '.join(_ACTUATED)} joints"
            )
        if j.mimic is not None:
            raise UrdfError(
                f"urdf: joint {j.name!r} between {base!r} and {tip!r} in {source} mimics "
                f"{j.mimic.joint!r}; mimic joints inside the chain are not supported"
            )
        lower, upper, velocity = _limits(j)
        try:
            joints.append(
                Joint(
                    name=j.name, type=j.type, origin=pending @ T,
                    axis=np.array([1.0, 0.0, 0.0]) if j.axis is None else np.array(j.axis, dtype=float),
                    lower=lower, upper=upper, velocity_limit=velocity,
                )
            )
        except Exception as exc:
            raise UrdfError(f"urdf: joint {j.name!r} in {source}: {exc}") from exc
        pending = np.eye(4)
    if not joints:
        raise UrdfError(f"urdf: no actuated joint between base {base!r} and tip {tip!r} in {source}")
    links = [base] + [j.child for j in urdf_joints]
    return UrdfChain(name=str(model.name), joints=tuple(joints), base=np.eye(4), tool=pending, links=tuple(links))


def chain_from_urdf_string(text: str | bytes, tip: str, base: str | None = None, *, source: str = "<string>") -> UrdfChain:
    """:func:`chain_from_urdf` for URDF text instead of a file."""
    data = text.encode() if isinstance(text, str) else bytes(text)
    return _build(_parse(data, source), tip, base, source)


def chain_from_urdf(path: str | Path, tip: str, base: str | None = None) -> UrdfChain:
    """The chain from link ``base`` (default: the URDF's root link) to link ``tip``.

    Raises:
        UrdfError: the file is missing or unreadable, the XML is malformed, ``tip`` or
            ``base`` is not a link (the message lists the links), ``tip`` is not below
            ``base``, or a floating, planar or mimic joint lies inside the chain.
    """
    if not isinstance(path, (str, Path)):
        raise UrdfError(f"path: expected a file path (str or Path), got {type(path).__name__}")
    p = Path(path)
    if not p.is_file():
        raise UrdfError(f"path: URDF file not found: {str(p)!r}")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise UrdfError(f"path: cannot read URDF file {str(p)!r}: {exc}") from exc
    return _build(_parse(data, str(p)), tip, base, str(p))
