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
from array import array
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from sys import intern
from typing import Any

from dlsik.errors import UrdfError

__all__ = ["Joints", "Links", "RawJoint", "UrdfTree", "read_tree"]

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


class Joints:
    """The first pass's record of every top-level ``<joint>``, in parallel lists (index i):
    name, type, parent and child link names (interned: shared with the links'), line, and the
    joint's XML for a closer look at the few joints of the chain (empty when the joint holds
    nothing but its ``<parent>`` and ``<child>``)."""

    __slots__ = ("seen", "names", "types", "parents", "children", "lines", "xml")

    def __init__(self) -> None:
        self.seen: set[str] = set()
        self.names: list[str] = []
        self.types: list[str] = []
        self.parents: list[str] = []
        self.children: list[str] = []
        self.lines = array("l")
        self.xml: list[bytes] = []

    def __len__(self) -> int:
        return len(self.names)


class Links:
    """Every top-level ``<link>``: names in file order, a set of them, and their lines."""

    __slots__ = ("names", "seen", "lines")

    def __init__(self) -> None:
        self.names: list[str] = []
        self.seen: set[str] = set()
        self.lines = array("l")

    def __contains__(self, name: object) -> bool:
        return name in self.seen

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)


@dataclass(frozen=True)
class UrdfTree:
    """The checked tree: ``links`` (:class:`Links`), ``joints`` (:class:`Joints`), ``parent_of``
    (child link -> index of its joint), ``name`` of the robot, ``source``."""

    name: str
    source: str
    links: Links
    joints: Joints
    parent_of: dict[str, int]

    def roots(self) -> list[str]:
        """Links without a parent joint, in file order."""
        return [link for link in self.links if link not in self.parent_of]

    def parent_link(self, link: str) -> str | None:
        """The parent link of ``link``, None for a root."""
        i = self.parent_of.get(link)
        return None if i is None else self.joints.parents[i]

    def joint(self, i: int) -> RawJoint:
        """Joint number ``i`` with its attributes (read from its XML only now)."""
        from lxml import etree

        js = self.joints
        name, line = js.names[i], js.lines[i]
        what = f"joint {name!r} (line {line})"
        try:
            elem = etree.fromstring(js.xml[i], etree.XMLParser(resolve_entities=False, no_network=True,
                                                               load_dtd=False)) if js.xml[i] else None
        except etree.XMLSyntaxError as exc:  # e.g. an entity reference, which is not expanded
            raise UrdfError(f"urdf: {what} in {self.source}: cannot read its attributes: {str(exc.msg).split(', line ')[0]}; entity "
                            "references (&name;) are not expanded: write the values themselves") from None
        sub = _sub_elements(elem, what, self.source) if elem is not None else {}
        origin, axis, limit, mimic = (sub.get(t) for t in ("origin", "axis", "limit", "mimic"))
        get = lambda x, key: None if x is None else x.get(key)
        return RawJoint(
            name=name, type=js.types[i], parent=js.parents[i], child=js.children[i], line=line,
            xyz=get(origin, "xyz"), rpy=get(origin, "rpy"), axis=get(axis, "xyz"),
            has_limit=limit is not None, lower=get(limit, "lower"), upper=get(limit, "upper"),
            velocity=get(limit, "velocity"), mimic=None if mimic is None else (get(mimic, "joint") or "?"),
        )


def _sub_elements(elem: Any, what: str, source: str) -> dict[str, Any]:
    """The ``<parent>``, ``<child>``, ... children of a joint; a second one is an error."""
    found: dict[str, Any] = {}
    for sub in elem:
        tag = sub.tag
        if tag in _SINGLE:
            if tag in found:
                raise UrdfError(f"urdf: {what} in {source} has more than one <{tag}>; expected at most one")
            found[tag] = sub
    return found


_TYPES = {t: t for t in JOINT_TYPES}  # one string object per type


def _add_joint(elem: Any, js: Joints, source: str, tostring: Any) -> None:
    """Record a top-level ``<joint>``: a few C calls, no Python object per attribute."""
    line = elem.sourceline or 0
    name = elem.get("name")
    if not name:
        raise UrdfError(f"urdf: <joint> at line {line} of {source} has no name attribute")
    kind = _TYPES.get(elem.get("type"))  # type: ignore[arg-type]
    if kind is None:
        raise UrdfError(f"urdf: joint {name!r} (line {line}) in {source}: unknown type {elem.get('type')!r}; "
                        f"expected one of: {', '.join(JOINT_TYPES)}")
    parent = child = None
    more = False  # anything besides <parent> and <child>: keep the XML for a closer look
    for sub in elem:  # one pass over the children is cheaper than two find() calls
        tag = sub.tag
        if tag == "parent" or tag == "child":
            if (parent if tag == "parent" else child) is not None:
                raise UrdfError(f"urdf: joint {name!r} (line {line}) in {source} has more than one <{tag}>; "
                                "expected at most one")
            link = sub.get("link") or ""
            if tag == "parent":
                parent = link
            else:
                child = link
        else:
            more = True
    if not parent or not child:
        tag = "parent" if not parent else "child"
        raise UrdfError(f"urdf: joint {name!r} (line {line}) in {source} has no <{tag} link=\"...\"/>")
    if name in js.seen:
        raise UrdfError(f"urdf: duplicate joint name {name!r} in {source} (lines {js.lines[js.names.index(name)]} and {line})")
    js.seen.add(name)
    js.names.append(name)
    js.types.append(kind)
    js.parents.append(intern(parent))
    js.children.append(intern(child))
    js.lines.append(line)
    js.xml.append(tostring(elem) if more else b"")


def _iterparse(data: bytes | Path) -> Any:
    from lxml import etree

    stream = io.BytesIO(data) if isinstance(data, bytes) else str(data)
    return etree.iterparse(
        stream, events=("end",), tag=("link", "joint"),
        resolve_entities=False, no_network=True, load_dtd=False, huge_tree=True, remove_comments=True,
    )


def _read(data: bytes | Path, source: str) -> tuple[str, Links, Joints]:
    """Robot name, links (name -> line) and joints of the top level."""
    from lxml import etree

    root = None
    links = Links()
    joints = Joints()
    count = 0
    try:
        for _, elem in _iterparse(data):
            if root is None:
                root = elem.getroottree().getroot()
                if root.tag != "robot":
                    raise UrdfError(f"urdf: expected a <robot> root element in {source}, got <{root.tag}>")
            if elem.getparent() is not root:
                continue  # <joint> inside <transmission>, <link> inside <gazebo>, ...
            if elem.tag == "link":
                _add_link(elem, links, source)
            else:
                _add_joint(elem, joints, source, etree.tostring)
            count += 1
            if count % 1024 == 0:  # free what was read (not what the parser read ahead of us)
                del root[:root.index(elem)]
    except etree.XMLSyntaxError as exc:
        raise UrdfError(f"urdf: malformed XML in {source}: {exc}") from exc
    except OSError as exc:
        raise UrdfError(f"path: cannot read URDF file {source!r}: {exc}") from exc
    if root is None:
        raise UrdfError(f"urdf: expected a <robot> root element with <link>s in {source}, got none")
    return str(root.get("name") or "robot"), links, joints


def _add_link(elem: Any, links: Links, source: str) -> None:
    name = elem.get("name")
    if not name:
        raise UrdfError(f"urdf: <link> at line {elem.sourceline or 0} of {source} has no name attribute")
    if name in links.seen:
        first = links.lines[links.names.index(name)]
        raise UrdfError(f"urdf: duplicate link name {name!r} in {source} (lines {first} and {elem.sourceline})")
    name = intern(name)
    links.seen.add(name)
    links.names.append(name)
    links.lines.append(elem.sourceline or 0)


def _parents(links: Links, js: Joints, source: str) -> dict[str, int]:
    """child link -> joint index, after checking both ends of every joint."""
    parent_of: dict[str, int] = {}
    seen = links.seen
    for i, (parent, child) in enumerate(zip(js.parents, js.children)):
        if parent not in seen or child not in seen or parent is child or child in parent_of:
            _bad_ends(i, links, js, parent_of, source)
        parent_of[child] = i
    return parent_of


def _bad_ends(i: int, links: Links, js: Joints, parent_of: dict[str, int], source: str) -> None:
    name, parent, child, line = js.names[i], js.parents[i], js.children[i], js.lines[i]
    what = f"joint {name!r} (line {line}) in {source}"
    for role, link in (("parent", parent), ("child", child)):
        if link not in links:
            raise UrdfError(f"urdf: {what}: {role} link {link!r} is not a <link> of the file")
    if parent == child:
        raise UrdfError(f"urdf: {what}: child link {child!r} is also its parent (a self-loop)")
    other = parent_of[child]
    raise UrdfError(f"urdf: link {child!r} in {source} has several parent joints: {js.names[other]!r} (line "
                    f"{js.lines[other]}) and {name!r} (line {line}); a URDF must be a tree")


def _check_acyclic(js: Joints, parent_of: dict[str, int], source: str) -> None:
    """Follow parent joints up from every joint; each is visited once (O(joints))."""
    up = [parent_of.get(p, -1) for p in js.parents]  # the joint above each joint, -1 at a root
    state = bytearray(len(up))  # 0 new, 1 on the current path, 2 checked
    for start in range(len(up)):
        path = []
        i = start
        while i >= 0 and state[i] != 2:
            if state[i] == 1:
                cycle = path[path.index(i):]
                names = ", ".join(repr(js.names[k]) for k in cycle)
                links = ", ".join(repr(js.children[k]) for k in cycle)
                raise UrdfError(f"urdf: the joints {names} in {source} form a cycle through links {links}; "
                                "a URDF must be a tree")
            state[i] = 1
            path.append(i)
            i = up[i]
        for k in path:
            state[k] = 2


def read_tree(data: bytes | Path, source: str) -> UrdfTree:
    """Read and check the tree of URDF text (``bytes``) or a file (``Path``).

    Raises:
        UrdfError: malformed XML, no ``<robot>`` root, a nameless or duplicate link or joint,
            an unknown joint type, a missing or unknown parent/child, a self-loop, a link with
            several parents, or a cycle; the message names ``source`` and the element.
    """
    name, links, joints = _read(data, source)
    parent_of = _parents(links, joints, source)
    _check_acyclic(joints, parent_of, source)
    return UrdfTree(name=name, source=source, links=links, joints=joints, parent_of=parent_of)
