"""The serial chain between two links of a URDF, in :class:`dlsik.Joint` form.

The file is read by :mod:`dlsik.model._urdf_xml` (streaming, checked as a tree); only the
joints on the chain from ``base`` to ``tip`` are converted to numbers and checked here.
Everything kinematics does not need (meshes, inertias, ``<gazebo>``, ``<transmission>``,
branches off the chain such as grippers and their mimic joints) is skipped. Fixed joints are
folded into the origin of the next actuated joint, or into the tool transform after the last.

URDF conventions (ROS wiki, ``urdf/XML/joint``): a joint's ``<origin xyz rpy>`` is the fixed
transform from the parent link frame to the joint frame, with the fixed-axis roll-pitch-yaw
rotation ``R = Rz(yaw) Ry(pitch) Rx(roll)``; the joint then moves about (revolute, continuous)
or along (prismatic) ``<axis xyz>`` (default ``1 0 0``) in the joint frame, which is the child
link frame.

Values on the chain: every number finite with ``|value| <= MAX_ABS`` (1e6, in m or rad: far
beyond any robot, far below overflow); an axis at least ``MIN_AXIS`` (1e-6) long before it is
normalised (shorter ones are zero up to rounding); limits ``lower <= upper``; a velocity limit > 0, except
``velocity="0"`` (or none), which real files use for "not given": it loads as unknown (inf)
with a :class:`UrdfWarning` naming the joint. A revolute or prismatic joint without position
limits (no ``<limit>``, or no ``lower``/``upper``) loads as unbounded, with a warning: a
revolute one then behaves as ``continuous`` (unbounded, wrapped to (-pi, pi] by the IK).
"""

from __future__ import annotations

import difflib
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import DlsikWarning, UrdfError
from dlsik.model._urdf_xml import RawJoint, UrdfTree, read_tree
from dlsik.model.joint import MAX_ABS, Joint  # MAX_ABS: largest |number| of an origin, axis or limit

__all__ = [
    "MAX_ABS", "MIN_AXIS", "UrdfChain", "UrdfWarning", "chain_from_tree", "chain_from_urdf", "chain_from_urdf_string",
    "transform_from_xyz_rpy",
]

MIN_AXIS = 1e-6  # shortest axis vector accepted (it is then normalised)
_ACTUATED = ("revolute", "continuous", "prismatic")
_MAX_LISTED = 40  # links listed in an "unknown link" message


class UrdfWarning(DlsikWarning):
    """A URDF value dlsik reads in a documented but possibly unintended way."""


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
        frames: for each link of ``links``: ``(k, T)``, the number k of actuated joints
            before it and the fixed transform T (4, 4) from joint k-1's child frame (the base
            link for k = 0) to the link.
    """

    name: str
    joints: tuple[Joint, ...]
    base: FloatArray = field(default_factory=lambda: np.eye(4))
    tool: FloatArray = field(default_factory=lambda: np.eye(4))
    links: tuple[str, ...] = ()
    frames: dict[str, tuple[int, FloatArray]] = field(default_factory=dict)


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


def _what(j: RawJoint, source: str) -> str:
    return f"urdf: joint {j.name!r} (line {j.line}) in {source}"


def _numbers(text: str | None, count: int, attr: str, j: RawJoint, source: str,
             bound: float = MAX_ABS) -> list[float] | None:
    """``count`` finite numbers with |x| <= bound from an attribute, or None when absent."""
    if text is None:
        return None
    parts = text.split()
    try:
        values = [float(v) for v in parts]
    except ValueError:
        values = []
    if len(parts) != count or len(values) != count:
        raise UrdfError(f"{_what(j, source)}: {attr} expected {count} number(s), got {text!r}")
    for v in values:
        if not math.isfinite(v) or abs(v) > bound:
            within = "" if bound == math.inf else f" within +-{bound:g}"
            raise UrdfError(f"{_what(j, source)}: {attr} expected finite values{within}, got {text!r}")
    return values


def _origin(j: RawJoint, source: str) -> FloatArray:
    return transform_from_xyz_rpy(_numbers(j.xyz, 3, "origin xyz", j, source), _numbers(j.rpy, 3, "origin rpy", j, source))


def _axis(j: RawJoint, source: str) -> FloatArray:
    """The unit axis; its length before normalising must lie in [MIN_AXIS, sqrt(3) MAX_ABS]."""
    axis = _numbers(j.axis, 3, "axis xyz", j, source)
    if axis is None:
        return np.array([1.0, 0.0, 0.0])  # URDF's default
    a = np.array(axis)
    norm = float(np.linalg.norm(a))
    if not norm >= MIN_AXIS:
        raise UrdfError(f"{_what(j, source)}: axis xyz expected a vector of length >= {MIN_AXIS:g}, got {j.axis!r}")
    return a / norm


def _limits(j: RawJoint, source: str) -> tuple[float, float, float]:
    """(lower, upper, velocity) with the rules of the module docstring."""
    velocity = math.inf
    if j.has_limit:
        v = _velocity(j, source)
        velocity = math.inf if v == 0.0 else v
    if j.type == "continuous":
        return -math.inf, math.inf, velocity
    lower = _numbers(j.lower, 1, "limit lower", j, source)
    upper = _numbers(j.upper, 1, "limit upper", j, source)
    if lower is None and upper is None:
        note = "continuous (unbounded, wrapped to (-pi, pi])" if j.type == "revolute" else "unbounded"
        warnings.warn(f"{_what(j, source)}: {j.type} joint without position limits (<limit lower upper>); "
                      f"treated as {note}", UrdfWarning, stacklevel=5)
    lo = -math.inf if lower is None else lower[0]
    hi = math.inf if upper is None else upper[0]
    if lo > hi:
        raise UrdfError(f"{_what(j, source)}: limit expected lower <= upper, got lower={lo:g}, upper={hi:g}")
    return lo, hi, velocity


def _velocity(j: RawJoint, source: str) -> float:
    if j.velocity is None:
        v = 0.0
    else:
        try:
            v = float(j.velocity)
        except ValueError:
            raise UrdfError(f"{_what(j, source)}: limit velocity expected a number, got {j.velocity!r}") from None
        if not (math.isfinite(v) and v >= 0.0):
            raise UrdfError(f"{_what(j, source)}: limit velocity expected a finite number >= 0 "
                            f"(0: unknown), got {j.velocity!r}")
    if v == 0.0:
        warnings.warn(f"{_what(j, source)}: velocity limit not given (0 or missing); treated as unknown (inf)",
                      UrdfWarning, stacklevel=6)
    return v


def _check_link(tree: UrdfTree, link: Any, what: str) -> str:
    """``link``, or the one link whose name is ``link`` after a prefix ending in ``/`` (a xacro's
    ``$(arg robot_name)/``), with a warning; else an error with the closest names."""
    if not isinstance(link, str):
        raise UrdfError(f"{what}: expected a link name (str), got {type(link).__name__}")
    if link in tree.links:
        return link
    names = list(tree.links)
    prefixed = [n for n in names if n.endswith("/" + link.lstrip("/"))] if link else []
    if len(prefixed) == 1:
        warnings.warn(f"{what}: link {link!r} is not in {tree.source}; taking {prefixed[0]!r} (the same name "
                      "after a prefix, e.g. a xacro's robot_name)", UrdfWarning, stacklevel=4)
        return prefixed[0]
    close = prefixed[:3] or difflib.get_close_matches(link, names, n=3, cutoff=0.7)
    hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    listed = ", ".join(names[:_MAX_LISTED]) + (f", ... ({len(names)} in all)" if len(names) > _MAX_LISTED else "")
    raise UrdfError(f"{what}: unknown link {link!r} in {tree.source}{hint}; links: {listed}")


def _root(tree: UrdfTree) -> str:
    roots = tree.roots()
    if len(roots) != 1:
        shown = roots[:_MAX_LISTED] + (["..."] if len(roots) > _MAX_LISTED else [])
        raise UrdfError(f"urdf: expected exactly one root link in {tree.source}, got {shown or 'none'} "
                        f"(a link without a parent joint: is a joint missing?)")
    return roots[0]


def _path(tree: UrdfTree, base: str, tip: str) -> list[RawJoint]:
    """URDF joints from base to tip (parents first); the tree is acyclic, so this ends."""
    joints: list[RawJoint] = []
    link = tip
    while link != base:
        if link not in tree.parent_of:
            raise UrdfError(f"tip: link {tip!r} is not below base {base!r} in {tree.source}; "
                            f"links below {base!r}: {_below(tree, base)}")
        joint = tree.joint(tree.parent_of[link])
        joints.append(joint)
        link = joint.parent
    joints.reverse()
    return joints


def _below(tree: UrdfTree, base: str) -> str:
    """The links below ``base`` (its descendants), listed as in an "unknown link" message."""
    children: dict[str, list[str]] = {}
    for parent, child in zip(tree.joints.parents, tree.joints.children):
        children.setdefault(parent, []).append(child)
    names, stack = [], list(reversed(children.get(base, [])))
    while stack:
        link = stack.pop()
        names.append(link)
        stack.extend(reversed(children.get(link, [])))
    if not names:
        return "(none)"
    return ", ".join(names[:_MAX_LISTED]) + (f", ... ({len(names)} in all)" if len(names) > _MAX_LISTED else "")


def _actuated(j: RawJoint, origin: FloatArray, base: str, tip: str, source: str) -> Joint:
    if j.type not in _ACTUATED:
        raise UrdfError(f"urdf: joint {j.name!r} between {base!r} and {tip!r} in {source} is {j.type}; "
                        f"a chain takes only fixed, {', '.join(_ACTUATED)} joints")
    if j.mimic is not None:
        raise UrdfError(f"urdf: joint {j.name!r} between {base!r} and {tip!r} in {source} mimics "
                        f"{j.mimic!r}; mimic joints inside the chain are not supported")
    axis = _axis(j, source)
    lower, upper, velocity = _limits(j, source)
    try:
        return Joint(name=j.name, type=j.type, origin=origin, axis=axis,  # type: ignore[arg-type]
                     lower=lower, upper=upper, velocity_limit=velocity)
    except ValueError as exc:  # a joint the model layer refuses: say which file and line
        raise UrdfError(f"{_what(j, source)}: {exc}") from exc


def chain_from_tree(tree: UrdfTree, tip: str, base: str | None = None) -> UrdfChain:
    """The chain from ``base`` (default: the root link) to ``tip`` of a checked tree."""
    tip = _check_link(tree, tip, "tip")
    if base is None:
        base = _root(tree)
    else:
        base = _check_link(tree, base, "base")
    urdf_joints = _path(tree, base, tip)
    joints: list[Joint] = []
    pending = np.eye(4)
    frames: dict[str, tuple[int, FloatArray]] = {base: (0, np.eye(4))}
    for j in urdf_joints:
        T = pending @ _origin(j, tree.source)
        if j.type == "fixed":
            pending = T
        else:
            joints.append(_actuated(j, T, base, tip, tree.source))
            pending = np.eye(4)
        frames[j.child] = (len(joints), pending)
    if not joints:
        raise UrdfError(f"urdf: no actuated joint between base {base!r} and tip {tip!r} in {tree.source}")
    links = (base, *(j.child for j in urdf_joints))
    return UrdfChain(name=tree.name, joints=tuple(joints), base=np.eye(4), tool=pending, links=links, frames=frames)


def chain_from_urdf_string(text: str | bytes, tip: str, base: str | None = None, *, source: str = "<string>") -> UrdfChain:
    """:func:`chain_from_urdf` for URDF text (e.g. the ROS ``robot_description`` parameter)."""
    if not isinstance(text, (str, bytes, bytearray)):
        raise UrdfError(f"xml: expected URDF text (str or bytes), got {type(text).__name__}")
    data = text.encode() if isinstance(text, str) else bytes(text)
    return chain_from_tree(read_tree(data, source), tip, base)


def check_urdf_path(path: Any) -> Path:
    """``path`` as an existing file; URDF text passed by mistake gets its own message."""
    if not isinstance(path, (str, Path)):
        raise UrdfError(f"path: expected a file path (str or Path), got {type(path).__name__}")
    if isinstance(path, str) and path.lstrip().startswith("<"):
        raise UrdfError(f"path: expected a file path, got URDF text ({path.lstrip()[:30]!r}...); "
                        "use Robot.from_urdf_string(xml, tip=...) for text")
    p = Path(path)
    try:
        found = p.is_file()
    except OSError as exc:  # e.g. a name too long for the file system
        raise UrdfError(f"path: not a usable file path: {str(p)[:80]!r}: {exc.strerror}") from None
    if not found:
        raise UrdfError(f"path: URDF file not found: {str(p)!r}")
    return p


def chain_from_urdf(path: str | Path, tip: str, base: str | None = None) -> UrdfChain:
    """The chain from link ``base`` (default: the URDF's root link) to link ``tip``.

    Raises:
        UrdfError: the file is missing or unreadable, the XML is malformed or not a tree (see
            :func:`dlsik.model._urdf_xml.read_tree`), ``tip`` or ``base`` is not a link (the
            message lists the links), ``tip`` is not below ``base``, a value on the chain is
            out of range, or a floating, planar or mimic joint lies inside the chain.
    """
    p = check_urdf_path(path)
    return chain_from_tree(read_tree(p, str(p)), tip, base)
