"""The visual geometry of a URDF chain's links, placed on the viewer's joint frames.

Each link of the chain (and each link hung below it by fixed joints) is rigidly attached to
one of the frames the scene records: the base (index 0) or the child frame of actuated joint i
(index i + 1), at a fixed offset made of the fixed joints' origins in between. A link's
``<visual>`` elements (mesh, box, cylinder, sphere; ``<origin>`` in the link frame) become
entries ``{"frame", "offset" (column-major 16), "shape", ...}`` for the page.

Mesh files: ``package://PKG/REST`` is looked up by walking up from the URDF's folder to a
folder named PKG (or one holding PKG/REST); plain and ``file://`` paths are taken relative to
the URDF. STL (binary, sent base64), COLLADA (.dae) and Wavefront (.obj) text are drawn by the
page's loaders. A link whose mesh cannot be found is listed in ``missing``; the page then keeps
the simple link geometry for the whole arm.
"""

from __future__ import annotations

import base64
import math
from pathlib import Path
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import UrdfError
from dlsik.model.urdf import MAX_ABS, transform_from_xyz_rpy

__all__ = ["chain_links", "resolve_mesh", "tree_visuals", "urdf_visuals"]

_FORMATS = {".stl": "stl", ".dae": "dae", ".obj": "obj"}
MAX_MESH_BYTES = 64 * 2**20
"""Meshes are embedded in the page; all of a robot's together may not exceed this [bytes]."""


def resolve_mesh(filename: str, urdf_dir: Path) -> Path | None:
    """The file a URDF mesh ``filename`` names, or None when it cannot be found."""
    if filename.startswith("package://"):
        pkg, _, rest = filename[len("package://"):].partition("/")
        for folder in (urdf_dir, *urdf_dir.parents):
            for candidate in ((folder / rest) if folder.name == pkg else None, folder / pkg / rest):
                if candidate is not None and candidate.is_file():
                    return candidate
        return None
    path = Path(filename.removeprefix("file://"))
    path = path if path.is_absolute() else urdf_dir / path
    return path if path.is_file() else None


class _Joint:
    """The parts of a URDF ``<joint>`` the viewer reads."""

    __slots__ = ("name", "type", "parent", "child", "origin")

    def __init__(self, elem: Any) -> None:
        self.name = elem.get("name")
        self.type = elem.get("type")
        self.parent = elem.find("parent").get("link")
        self.child = elem.find("child").get("link")
        self.origin = elem.find("origin")


class _Model:
    """The link tree and the visuals of a URDF, read with lxml (no entities, no network).

    The robot was already built from the same file by :meth:`dlsik.Robot.from_urdf`, which
    validates the tree; here only what drawing needs is kept.
    """

    def __init__(self, text: bytes, source: str) -> None:
        from lxml import etree

        parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
        try:
            root = etree.fromstring(text, parser)
            joints = [_Joint(e) for e in root.iterfind("joint")]
        except (etree.XMLSyntaxError, AttributeError) as exc:
            raise UrdfError(f"urdf: cannot read the visuals of {source}: {exc}") from exc
        self.link_map = {e.get("name"): e.findall("visual") for e in root.iterfind("link")}
        self.joint_map = {j.name: j for j in joints}
        self.parent_map = {j.child: (j.name, j.parent) for j in joints}
        self.child_map: dict[str, list[tuple[str, str]]] = {}
        for j in joints:
            self.child_map.setdefault(j.parent, []).append((j.name, j.child))


def _where(element: Any) -> str:
    """Where ``element`` is, for messages: its tag, its link or joint, and its line."""
    owner = element
    while owner is not None and owner.tag not in ("link", "joint"):
        owner = owner.getparent()
    inside = "" if owner is None else f" of {owner.tag} {str(owner.get('name'))!r}"
    return f"urdf: <{element.tag}>{inside} (line {element.sourceline})"


def _floats(element: Any, attr: str, count: int, default: list[float] | None = None, *,
            low: float = -MAX_ABS) -> list[float] | None:
    """``count`` finite numbers in [low, MAX_ABS] from ``element``'s attribute ``attr``, or ``default``."""
    text = element.get(attr)
    if text is None:
        return default
    parts = str(text).split()
    try:
        values = [float(v) for v in parts]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) and low <= v <= MAX_ABS for v in values):
        what = "one number" if count == 1 else f"{count} numbers"
        raise UrdfError(f"{_where(element)}: {attr}: expected {what}, finite and within [{low:g}, {MAX_ABS:g}], "
                        f"got {str(text)[:100]!r}")
    return values


def _length(element: Any, attr: str) -> float:
    """A size [m] (radius, length): one finite number >= 0; 0 when absent."""
    value = _floats(element, attr, 1, [0.0], low=0.0)
    return value[0] if value else 0.0


def _origin(element: Any) -> FloatArray:
    o = element.origin if isinstance(element, _Joint) else element.find("origin")
    if o is None:
        return transform_from_xyz_rpy(None, None)
    return transform_from_xyz_rpy(_floats(o, "xyz", 3), _floats(o, "rpy", 3))


def _anchors(model: Any, links: tuple[str, ...], actuated: tuple[str, ...]) -> dict[str, tuple[int, FloatArray]]:
    """Each drawn link -> (frame index, offset (4, 4) from that frame to the link frame)."""
    anchors: dict[str, tuple[int, FloatArray]] = {links[0]: (0, np.eye(4))}
    frame, offset = 0, np.eye(4)
    for link in links[1:]:
        joint = model.joint_map[model.parent_map[link][0]]
        if joint.type == "fixed":
            offset = offset @ _origin(joint)
        else:
            frame, offset = actuated.index(joint.name) + 1, np.eye(4)
        anchors[link] = (frame, offset)
    pending = list(links)
    while pending:  # links hung below the chain by fixed joints (flanges, tools, covers)
        parent = pending.pop()
        for joint_name, child in model.child_map.get(parent, []):
            joint = model.joint_map[joint_name]
            if joint.type == "fixed" and child not in anchors:
                frame, offset = anchors[parent]
                anchors[child] = (frame, offset @ _origin(joint))
                pending.append(child)
    return anchors


def _shape(geometry: Any, urdf_dir: Path, budget: list[int]) -> dict[str, Any] | None:
    """The page's description of one URDF geometry; None for a mesh that is not found."""
    kind = geometry.tag
    if kind == "box":
        return {"shape": "box", "size": _floats(geometry, "size", 3, [0.0, 0.0, 0.0], low=0.0)}
    if kind == "cylinder":
        return {"shape": "cylinder", "radius": _length(geometry, "radius"), "length": _length(geometry, "length")}
    if kind == "sphere":
        return {"shape": "sphere", "radius": _length(geometry, "radius")}
    if kind != "mesh" or not geometry.get("filename"):
        return None
    path = resolve_mesh(str(geometry.get("filename")), urdf_dir)
    if path is None or path.suffix.lower() not in _FORMATS:
        return None
    budget[0] += path.stat().st_size  # counted before reading: an over-large file is never read
    if budget[0] > MAX_MESH_BYTES:
        return None
    raw = path.read_bytes()
    fmt = _FORMATS[path.suffix.lower()]
    data = base64.b64encode(raw).decode("ascii") if fmt == "stl" else raw.decode("utf-8", errors="replace")
    scale = _floats(geometry, "scale", 3, [1.0, 1.0, 1.0])
    return {"shape": "mesh", "format": fmt, "data": data, "scale": scale}


def chain_links(model: Any, joint_names: tuple[str, ...], base: str | None, *,
                actuated_in: tuple[str, ...] | None = None) -> tuple[str, ...] | None:
    """Links from ``base`` (default: the root) to the child of the last of ``joint_names``.

    None when the URDF's chain there does not have exactly these actuated joints (the robot
    was not built from this file, or from another part of it). With ``actuated_in`` (a tree's
    joints), the path's actuated joints must instead be among those, in their order.
    """
    if not joint_names or joint_names[-1] not in model.joint_map:
        return None
    roots = [name for name in model.link_map if name not in model.parent_map]
    base = base if base is not None else (roots[0] if len(roots) == 1 else None)
    link = model.joint_map[joint_names[-1]].child
    links = [link]
    while link != base:
        if link not in model.parent_map:
            return None
        link = model.parent_map[link][1]
        links.append(link)
    links.reverse()
    actuated = tuple(model.parent_map[k][0] for k in links[1:]
                     if model.joint_map[model.parent_map[k][0]].type != "fixed")
    if actuated_in is not None:
        index = [actuated_in.index(j) if j in actuated_in else -1 for j in actuated]
        return tuple(links) if -1 not in index and index == sorted(index) else None
    return tuple(links) if actuated == tuple(joint_names) else None


def urdf_visuals(path: str | Path, joint_names: tuple[str, ...],
                 base: str | None = None) -> tuple[list[dict[str, Any]], list[str]]:
    """``(visuals, missing)`` of the chain of ``joint_names`` from link ``base`` in the URDF at ``path``.

    ``joint_names`` are the chain's actuated joints (:attr:`dlsik.Robot.joint_names`) and
    ``base`` its base link (default: the URDF's root), as given to :meth:`dlsik.Robot.from_urdf`.
    ``missing`` names the links whose mesh could not be found or read (all of them, ``["*"]``,
    when the file's chain does not have these joints).
    """
    path = Path(path)
    model = _Model(path.read_bytes(), str(path))
    links = chain_links(model, tuple(joint_names), base)
    if links is None:
        return [], ["*"]
    return _collect(model, _anchors(model, links, tuple(joint_names)), path)


def tree_visuals(path: str | Path, joint_names: tuple[str, ...], tips: tuple[str, ...],
                 base: str | None = None) -> tuple[list[dict[str, Any]], list[str]]:
    """``(visuals, missing)`` of a kinematic tree: the links on the path from ``base`` to every
    one of ``tips`` (link names) in the URDF at ``path``, each on its joint's frame (joint i of
    ``joint_names``, the tree's order, is frame i + 1). ``["*"]`` when a path's actuated joints
    are not the tree's (the robot was not built from this file, or from another part of it)."""
    path = Path(path)
    model = _Model(path.read_bytes(), str(path))
    anchors: dict[str, tuple[int, FloatArray]] = {}
    joint_names = tuple(joint_names)
    for tip in tips:
        if tip not in model.parent_map:
            return [], ["*"]
        links = chain_links(model, (model.parent_map[tip][0],), base, actuated_in=joint_names)
        if links is None:
            return [], ["*"]
        for link, anchor in _anchors(model, links, joint_names).items():
            anchors.setdefault(link, anchor)
    return _collect(model, anchors, path)


def _collect(model: Any, anchors: dict[str, tuple[int, FloatArray]],
             path: Path) -> tuple[list[dict[str, Any]], list[str]]:
    """The visuals of the anchored links and the links whose mesh is missing."""
    visuals: list[dict[str, Any]] = []
    missing: list[str] = []
    budget = [0]
    for link, (frame, offset) in anchors.items():
        for visual in model.link_map[link]:
            geometry = visual.find("geometry")
            shapes = [] if geometry is None else [c for c in geometry if isinstance(c.tag, str)]
            if not shapes:
                continue
            shape = _shape(shapes[0], path.parent, budget)
            if shape is None:
                missing.append(link)
                continue
            T = offset @ _origin(visual)
            shape.update(frame=frame, link=link, offset=np.round(T.T.reshape(16), 9).tolist())
            visuals.append(shape)
    return visuals, sorted(set(missing))
