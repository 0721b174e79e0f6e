"""The raw collision description of a URDF chain or tree: ``<collision>`` elements, mesh paths, SRDF.

Which links: the chain's links (base to tip; for a tree, the links of every tip's path) and every link hanging off one of them through
fixed joints only (a flange, a tool, a hand), each with its body k (it moves with the first k
actuated joints) and its fixed transform T in the frame convention of ``Robot.frames``. For
each, its ``<collision>`` elements are read as written (``<origin>`` and one ``<geometry>``:
``box size``, ``sphere radius``, ``cylinder radius length``, ``capsule radius length`` or
``mesh filename scale``); meshes are only located here (``package://NAME/...``: the
``packages`` mapping, else a folder NAME above the URDF or beside one of its ancestors;
``file://`` and relative paths from the URDF's folder) and read when the model is fitted.
An SRDF's ``<disable_collisions link1 link2>`` pairs are read and checked against the links.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import UrdfError
from dlsik.model._urdf_xml import UrdfTree, _iterparse
from dlsik.model.urdf import UrdfChain, transform_from_xyz_rpy

__all__ = ["RawShape", "LinkSpec", "CollisionSpec", "collision_spec", "read_links", "read_srdf"]

GEOMETRIES = ("box", "sphere", "cylinder", "capsule", "mesh")


@dataclass(frozen=True)
class RawShape:
    """One ``<collision>`` element: ``kind`` (a GEOMETRIES name, or ``"shape"`` for a ready
    dlsik.geometry shape), ``origin`` (4, 4) in the link frame, ``values`` (sizes [m]; a mesh's
    scale), ``path`` (a mesh's file, None if it could not be located: ``problem`` says why),
    ``shape`` (the ready shape, link frame) and ``where`` (file and line, for messages)."""

    kind: str
    origin: FloatArray
    values: tuple[float, ...] = ()
    path: str | None = None
    problem: str = ""
    shape: Any = None
    where: str = ""


@dataclass(frozen=True)
class LinkSpec:
    """A link with its frame ``(k, T)`` (as ``Robot.frames``) and its raw shapes."""

    name: str
    frame: tuple[int, FloatArray]
    shapes: tuple[RawShape, ...]


@dataclass(frozen=True)
class CollisionSpec:
    """What a robot's collision model is built from.

    ``links``: ready link specs (the built-ins), or empty when ``urdf`` is given: then the
    ``<collision>`` elements of the links of ``frames`` are read from ``urdf`` (a file path or
    the URDF's bytes) when the model is first needed (``Robot.from_urdf`` stays as fast as
    before for users who never ask). ``disabled``: SRDF pairs (checked when the robot is made).
    """

    links: tuple[LinkSpec, ...] = ()
    frames: tuple[tuple[str, tuple[int, FloatArray]], ...] = ()
    urdf: str | bytes | None = None
    packages: tuple[tuple[str, str], ...] = ()
    disabled: frozenset[frozenset[str]] = frozenset()
    source: str = ""
    folder: str | None = None  # where relative mesh paths start for URDF text (a xacro file's folder)

    def resolved(self) -> tuple[LinkSpec, ...]:
        """The link specs, reading the URDF's ``<collision>`` elements if needed."""
        if self.urdf is None:
            return self.links
        data: bytes | Path = Path(self.urdf) if isinstance(self.urdf, str) else self.urdf
        folder = Path(self.folder) if self.folder is not None else None
        return read_links(data, dict(self.frames), self.source, dict(self.packages), folder)


def _fixed_descendants(tree: UrdfTree, chain: UrdfChain | Mapping[str, tuple[int, FloatArray]]
                       ) -> dict[str, tuple[int, FloatArray]]:
    """The chain's (or a tree's) frames plus every link reached from them through fixed joints only."""
    from dlsik.model.urdf import _origin

    frames = dict(chain) if isinstance(chain, Mapping) else dict(chain.frames)
    children: dict[str, list[int]] = {}
    js = tree.joints
    for i in range(len(js)):
        if js.types[i] == "fixed":
            children.setdefault(js.parents[i], []).append(i)
    todo = list(frames)
    while todo:
        link = todo.pop()
        for i in children.get(link, ()):
            child = js.children[i]
            if child in frames:
                continue
            k, T = frames[link]
            frames[child] = (k, T @ _origin(tree.joint(i), tree.source))
            todo.append(child)
    return frames


def _floats(text: str | None, count: int, what: str, default: tuple[float, ...] | None = None) -> tuple[float, ...]:
    if text is None:
        if default is None:
            raise UrdfError(f"urdf: {what}: expected {count} number(s), got none")
        return default
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        values = ()
    if len(values) != count or not all(math.isfinite(v) and abs(v) <= 1e6 for v in values):
        raise UrdfError(f"urdf: {what}: expected {count} finite number(s) within +-1e6, got {text!r}")
    return values


def _locate(filename: str, base_dir: Path | None, packages: Mapping[str, str]) -> tuple[str | None, str]:
    """(path, problem) of a mesh filename."""
    if filename.startswith("package://"):
        name, _, rest = filename[len("package://"):].partition("/")
        if name in packages:
            return str(Path(packages[name]) / rest), ""
        for folder in ([] if base_dir is None else [base_dir, *base_dir.parents]):
            if folder.name == name:
                return str(folder / rest), ""
            if (folder / name).is_dir():
                return str(folder / name / rest), ""
        return None, (f"cannot locate package {name!r} of {filename!r} (no folder {name!r} above the URDF); "
                      f"pass packages={{{name!r}: PATH}}")
    if filename.startswith("file://"):
        return filename[len("file://"):], ""
    if base_dir is None:
        return (filename, "") if Path(filename).is_absolute() else (None, f"relative mesh path {filename!r} in URDF text")
    return str(base_dir / filename), ""


def _raw_shape(elem: Any, what: str, base_dir: Path | None, packages: Mapping[str, str]) -> RawShape:
    origin_el = elem.find("origin")
    origin = np.eye(4)
    if origin_el is not None:
        xyz = _floats(origin_el.get("xyz"), 3, f"{what} origin xyz", (0.0, 0.0, 0.0))
        rpy = _floats(origin_el.get("rpy"), 3, f"{what} origin rpy", (0.0, 0.0, 0.0))
        origin = transform_from_xyz_rpy(xyz, rpy)
    geometry = elem.find("geometry")
    found = [] if geometry is None else [g for g in geometry if g.tag in GEOMETRIES]
    if len(found) != 1:
        raise UrdfError(f"urdf: {what}: expected one <geometry> with one of {', '.join(GEOMETRIES)}, "
                        f"got {[g.tag for g in geometry] if geometry is not None else 'no <geometry>'}")
    g = found[0]
    kind = g.tag
    if kind == "box":
        values = _floats(g.get("size"), 3, f"{what} box size")
    elif kind == "sphere":
        values = _floats(g.get("radius"), 1, f"{what} sphere radius")
    elif kind in ("cylinder", "capsule"):
        values = _floats(g.get("radius"), 1, f"{what} {kind} radius") + _floats(g.get("length"), 1, f"{what} {kind} length")
    else:
        filename = g.get("filename") or ""
        if not filename:
            raise UrdfError(f"urdf: {what}: <mesh> has no filename")
        scale = _floats(g.get("scale"), 3, f"{what} mesh scale", (1.0, 1.0, 1.0))
        path, problem = _locate(filename, base_dir, packages)
        return RawShape("mesh", origin, scale, path, problem, None, what)
    if any(v < 0 for v in values):
        raise UrdfError(f"urdf: {what}: {kind} sizes must be >= 0, got {list(values)}")
    return RawShape(kind, origin, values, None, "", None, what)


def collision_spec(data: bytes | Path, tree: UrdfTree, chain: UrdfChain | Mapping[str, tuple[int, FloatArray]], *, srdf: str | Path | None = None,
                   packages: Mapping[str, Any] | None = None, folder: Path | None = None) -> CollisionSpec:
    """The collision description of ``chain`` (or of a kinematic tree's frames ``{link: (k, T)}``)
    in the URDF ``data`` (its checked ``tree``); the ``<collision>`` elements are read later
    (:meth:`CollisionSpec.resolved`), the SRDF now."""
    if packages is not None and not isinstance(packages, Mapping):
        raise UrdfError(f"packages: expected a mapping name -> folder, got {type(packages).__name__}")
    frames = _fixed_descendants(tree, chain)
    disabled = read_srdf(srdf, tuple(tree.links)) if srdf is not None else frozenset()
    urdf = str(data.resolve()) if isinstance(data, Path) else bytes(data)
    return CollisionSpec((), tuple(frames.items()), urdf, tuple((str(k), str(v)) for k, v in (packages or {}).items()),
                         disabled, tree.source, None if folder is None else str(folder))


def read_links(data: bytes | Path, frames: dict[str, tuple[int, FloatArray]], source: str,
               packages: dict[str, str], folder: Path | None = None) -> tuple[LinkSpec, ...]:
    """The ``<collision>`` elements of the links ``frames`` names, in the URDF ``data``
    (relative mesh paths start from the file's folder, or ``folder`` for text)."""
    base_dir = data.parent if isinstance(data, Path) else folder
    shapes: dict[str, list[RawShape]] = {name: [] for name in frames}
    from lxml import etree

    try:
        for _, elem in _iterparse(data):
            if elem.tag != "link" or elem.getparent() is not elem.getroottree().getroot():
                continue
            name = elem.get("name")
            if name in shapes:
                for c in elem.iterfind("collision"):
                    what = f"link {name!r} <collision> (line {c.sourceline}) in {source}"
                    shapes[name].append(_raw_shape(c, what, base_dir, packages))
            elem.clear()
    except (etree.XMLSyntaxError, OSError) as exc:  # the file changed or went since the robot was made
        raise UrdfError(f"urdf: cannot read the collision elements of {source}: {exc}") from exc
    return tuple(LinkSpec(name, frames[name], tuple(shapes[name])) for name in frames)


def read_srdf(path: str | Path, links: tuple[str, ...]) -> frozenset[frozenset[str]]:
    """The ``<disable_collisions link1 link2>`` pairs of an SRDF; every link must be a URDF link."""
    from lxml import etree

    p = Path(path) if isinstance(path, (str, Path)) else None
    if p is None or not p.is_file():
        raise UrdfError(f"srdf: SRDF file not found: {path!r}")
    try:
        root = etree.parse(str(p), etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)).getroot()
    except etree.XMLSyntaxError as exc:
        raise UrdfError(f"srdf: malformed XML in {str(p)!r}: {exc}") from exc
    known = set(links)
    pairs = set()
    for el in root.iter("disable_collisions"):
        a, b = el.get("link1"), el.get("link2")
        for link in (a, b):
            if link not in known:
                listed = ", ".join(links[:40]) + (", ..." if len(links) > 40 else "")
                raise UrdfError(f"srdf: <disable_collisions> (line {el.sourceline}) in {str(p)!r}: unknown link "
                                f"{link!r}; links of the URDF: {listed}")
        pairs.add(frozenset((a, b)))
    return frozenset(pairs)
