"""Streaming read of a URDF's kinematic tree: links, joints and their raw attributes.

A URDF is read element by element (``lxml.etree.iterparse``): each top-level ``<link>`` and
``<joint>`` is reduced to a few strings and the XML element is freed at once, so a file with
hundreds of thousands of links (meshes, inertias and all) costs little more than its names.
Numbers are not converted here; :mod:`dlsik.model.urdf` converts and checks only those of the
joints on the requested chain.

The tree is checked as a whole, because a file that is not a tree has no well-defined chain:
every link and joint has a name, names are unique, each joint's parent and child are links of
the file and differ, no link has two parent joints, and the joints form no cycle. Each error
names the file, the element and its line. Entities are not expanded and nothing is fetched
from the network (no XXE, no entity expansion bombs).
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

from dlsik.errors import UrdfError

__all__ = ["RawJoint", "UrdfTree", "read_tree"]

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_SINGLE = ("parent", "child", "origin", "axis", "limit", "mimic")  # at most one of each in a joint


@dataclass(frozen=True)
class RawJoint:
    """One ``<joint>`` as written: attribute strings, None where absent."""

    name: str
    type: str
    parent: str
    child: str
    line: int
    xyz: str | None = None
    rpy: str | None = None
    axis: str | None = None
    has_limit: bool = False
    lower: str | None = None
    upper: str | None = None
    velocity: str | None = None
    mimic: str | None = None


@dataclass(frozen=True)
class UrdfTree:
    """The checked tree: ``links`` (name -> line), ``joints`` (name -> RawJoint),
    ``parent_of`` (child link -> its joint's name), ``name`` of the robot, ``source``."""

    name: str
    source: str
    links: dict[str, int]
    joints: dict[str, RawJoint]
    parent_of: dict[str, str]

    def roots(self) -> list[str]:
        """Links without a parent joint, in file order."""
        return [link for link in self.links if link not in self.parent_of]


def _sub_elements(elem: object, what: str, source: str) -> dict[str, object]:
    """The ``<parent>``, ``<child>``, ... children of a joint; a second one is an error."""
    found: dict[str, object] = {}
    for sub in elem:  # type: ignore[attr-defined]
        tag = sub.tag
        if tag in _SINGLE:
            if tag in found:
                raise UrdfError(f"urdf: {what} in {source} has more than one <{tag}>; expected at most one")
            found[tag] = sub
    return found


def _raw_joint(elem: object, source: str) -> RawJoint:
    line = int(elem.sourceline or 0)  # type: ignore[attr-defined]
    name = elem.get("name")  # type: ignore[attr-defined]
    if not name:
        raise UrdfError(f"urdf: <joint> at line {line} of {source} has no name attribute")
    what = f"joint {name!r} (line {line})"
    kind = elem.get("type")  # type: ignore[attr-defined]
    if kind not in JOINT_TYPES:
        raise UrdfError(f"urdf: {what} in {source}: unknown type {kind!r}; expected one of: {', '.join(JOINT_TYPES)}")
    sub = _sub_elements(elem, what, source)
    ends = []
    for tag in ("parent", "child"):
        link = sub[tag].get("link") if tag in sub else None  # type: ignore[attr-defined]
        if not link:
            raise UrdfError(f"urdf: {what} in {source} has no <{tag} link=\"...\"/>")
        ends.append(link)
    origin, axis, limit, mimic = (sub.get(t) for t in ("origin", "axis", "limit", "mimic"))
    get = lambda e, key: None if e is None else e.get(key)  # noqa: E731
    return RawJoint(
        name=name, type=kind, parent=ends[0], child=ends[1], line=line,
        xyz=get(origin, "xyz"), rpy=get(origin, "rpy"), axis=get(axis, "xyz"),
        has_limit=limit is not None, lower=get(limit, "lower"), upper=get(limit, "upper"),
        velocity=get(limit, "velocity"), mimic=None if mimic is None else (get(mimic, "joint") or "?"),
    )


def _iterparse(data: bytes | Path, source: str):  # type: ignore[no-untyped-def]
    from lxml import etree

    stream = io.BytesIO(data) if isinstance(data, bytes) else str(data)
    return etree.iterparse(
        stream, events=("start", "end"), tag=("robot", "link", "joint"),
        resolve_entities=False, no_network=True, load_dtd=False, huge_tree=True, remove_comments=True,
    )


def _read(data: bytes | Path, source: str) -> tuple[str, dict[str, int], dict[str, RawJoint]]:
    """Robot name, links (name -> line) and joints (name -> RawJoint) of the top level."""
    from lxml import etree

    name = None
    root = None
    links: dict[str, int] = {}
    joints: dict[str, RawJoint] = {}
    try:
        for event, elem in _iterparse(data, source):
            if root is None:
                root = elem.getroottree().getroot()
                if root.tag != "robot":
                    raise UrdfError(f"urdf: expected a <robot> root element in {source}, got <{root.tag}>")
                name = root.get("name") or "robot"
            if event == "start" or elem.getparent() is not root:
                continue  # <joint> inside <transmission>, <link> inside <gazebo>, ...
            if elem.tag == "link":
                _add_link(elem, links, source)
            elif elem.tag == "joint":
                joint = _raw_joint(elem, source)
                if joint.name in joints:
                    raise UrdfError(f"urdf: duplicate joint name {joint.name!r} in {source} "
                                    f"(lines {joints[joint.name].line} and {joint.line})")
                joints[joint.name] = joint
            elem.clear()
            while elem.getprevious() is not None:  # free what was read, siblings of every kind
                del root[0]
    except etree.XMLSyntaxError as exc:
        raise UrdfError(f"urdf: malformed XML in {source}: {exc}") from exc
    except OSError as exc:
        raise UrdfError(f"path: cannot read URDF file {source!r}: {exc}") from exc
    if root is None:
        raise UrdfError(f"urdf: expected a <robot> root element in {source}, got none")
    if not links:
        raise UrdfError(f"urdf: {source} has no <link>")
    return str(name), links, joints


def _add_link(elem: object, links: dict[str, int], source: str) -> None:
    line = int(elem.sourceline or 0)  # type: ignore[attr-defined]
    name = elem.get("name")  # type: ignore[attr-defined]
    if not name:
        raise UrdfError(f"urdf: <link> at line {line} of {source} has no name attribute")
    if name in links:
        raise UrdfError(f"urdf: duplicate link name {name!r} in {source} (lines {links[name]} and {line})")
    links[name] = line


def _parents(links: dict[str, int], joints: dict[str, RawJoint], source: str) -> dict[str, str]:
    """child link -> joint name, after checking both ends of every joint."""
    parent_of: dict[str, str] = {}
    for j in joints.values():
        what = f"joint {j.name!r} (line {j.line}) in {source}"
        for role, link in (("parent", j.parent), ("child", j.child)):
            if link not in links:
                raise UrdfError(f"urdf: {what}: {role} link {link!r} is not a <link> of the file")
        if j.parent == j.child:
            raise UrdfError(f"urdf: {what}: child link {j.child!r} is also its parent (a self-loop)")
        if j.child in parent_of:
            other = joints[parent_of[j.child]]
            raise UrdfError(
                f"urdf: link {j.child!r} in {source} has several parent joints: {other.name!r} (line {other.line}) "
                f"and {j.name!r} (line {j.line}); a URDF must be a tree"
            )
        parent_of[j.child] = j.name
    return parent_of


def _check_acyclic(links: dict[str, int], joints: dict[str, RawJoint], parent_of: dict[str, str], source: str) -> None:
    """Follow parent joints up from every link; each link is visited once (O(links))."""
    done: set[str] = set()
    for start in links:
        path: list[str] = []
        on_path: set[str] = set()
        link = start
        while link not in done and link in parent_of:
            if link in on_path:
                cycle = path[path.index(link):]
                names = ", ".join(repr(parent_of[x]) for x in cycle)
                raise UrdfError(f"urdf: the joints {names} in {source} form a cycle through links "
                                f"{', '.join(map(repr, cycle))}; a URDF must be a tree")
            path.append(link)
            on_path.add(link)
            link = joints[parent_of[link]].parent
        done.update(path)
        done.add(link)


def read_tree(data: bytes | Path, source: str) -> UrdfTree:
    """Read and check the tree of URDF text (``bytes``) or a file (``Path``).

    Raises:
        UrdfError: malformed XML, no ``<robot>`` root, a nameless or duplicate link or joint,
            an unknown joint type, a missing or unknown parent/child, a self-loop, a link with
            several parents, or a cycle; the message names ``source`` and the element.
    """
    name, links, joints = _read(data, source)
    parent_of = _parents(links, joints, source)
    _check_acyclic(links, joints, parent_of, source)
    return UrdfTree(name=name, source=source, links=links, joints=joints, parent_of=parent_of)
