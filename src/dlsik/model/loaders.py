"""Robot constructors from URDF files and text (the bodies of ``Robot.from_urdf*``).

One tip gives the serial chain :class:`dlsik.Robot`; several tips (a tuple of link names)
the :class:`dlsik.model.tree.TreeRobot` of the chains to them (:mod:`dlsik.model._tree`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from dlsik.errors import InputError
from dlsik.model._collision_urdf import collision_spec
from dlsik.model._tree import ChainPart, check_tip_names, merge_chains
from dlsik.model.urdf import UrdfChain, chain_from_tree, check_urdf_path
from dlsik.model._urdf_xml import read_tree
from dlsik.validation import check_pose

__all__ = ["from_chain", "from_data", "from_parts", "from_urdf", "from_urdf_string", "from_urdf_tree"]


def from_chain(cls: Any, chain: UrdfChain, source: str, kwargs: dict[str, Any], tip: str | None = None) -> Any:
    """The robot of a URDF chain; keywords as :class:`dlsik.Robot` (a ``tool`` is appended)."""
    kwargs.setdefault("name", chain.name)
    kwargs.setdefault("source", source)
    kwargs.setdefault("frames", chain.frames)
    if tip is not None:
        kwargs.setdefault("tip_name", tip)
    tool = chain.tool
    user_tool = kwargs.pop("tool", None)
    if user_tool is not None:
        tool = tool @ check_pose(user_tool, "tool")
    return cls(chain.joints, base=chain.base, tool=tool, **kwargs)


def from_parts(parts: Sequence[ChainPart], name: str, source: str, kwargs: dict[str, Any]) -> Any:
    """The :class:`~dlsik.model.tree.TreeRobot` of one chain per tip (``tool`` and
    ``wrist_offset`` are refused: a tree has a frame per tip instead)."""
    from dlsik.model.tree import TreeRobot

    for key in ("tool", "wrist_offset", "frames", "tip_name"):
        if kwargs.get(key) is not None:
            raise InputError(f"{key}: not taken with several tips (tips: {', '.join(p[0] for p in parts)}); "
                             f"a tree has a frame per tip")
        kwargs.pop(key, None)
    joints, parents, frames = merge_chains(parts)
    kwargs.setdefault("name", name)
    kwargs.setdefault("source", source)
    return TreeRobot(joints, parents=parents, frames=frames, tips=tuple(p[0] for p in parts), **kwargs)


def from_urdf_tree(cls: Any, read: Callable[[], Any], tip: Any, base: str | None, source: str,
                   kwargs: dict[str, Any]) -> Any:
    """The chain (one tip) or the tree (several) of the URDF tree ``read()`` returns (no
    collision description: see :func:`from_data` for that)."""
    tips = check_tip_names(tip) if isinstance(tip, (tuple, list)) else (tip,)  # a bad single tip: the chain's error
    tree = read()
    if len(tips) == 1:
        return from_chain(cls, chain_from_tree(tree, tips[0], base), source, kwargs, tips[0])
    return _tree_robot(tree, tips, base, source, kwargs)


def _tree_robot(tree: Any, tips: tuple[str, ...], base: str | None, source: str, kwargs: dict[str, Any]) -> Any:
    parts = []
    for t in tips:
        chain = chain_from_tree(tree, t, base)
        parts.append((t, chain.joints, chain.frames))
    return from_parts(parts, tree.name, source, kwargs)


def from_data(cls: Any, data: bytes | Path, source: str, tip: Any, base: str | None, name: str,
              kwargs: dict[str, Any], *, packages: Any = None, folder: Path | None = None) -> Any:
    """The robot of a URDF file or text, with its collision description (``srdf=`` and
    ``packages=`` keywords: see :mod:`dlsik.model._collision_urdf`; ``folder``: where relative
    mesh paths of text start). Several tips give the tree, its description over all its links."""
    srdf = kwargs.pop("srdf", None)
    packages = kwargs.pop("packages", packages)
    tips = check_tip_names(tip) if isinstance(tip, (tuple, list)) else (tip,)
    tree = read_tree(data, source)
    if len(tips) == 1:
        chain = chain_from_tree(tree, tips[0], base)
        kwargs.setdefault("collision", collision_spec(data, tree, chain, srdf=srdf, packages=packages, folder=folder))
        return from_chain(cls, chain, name, kwargs, tips[0])
    parts = [(t, c.joints, c.frames) for t, c in ((t, chain_from_tree(tree, t, base)) for t in tips)]
    frames = merge_chains(parts)[2]  # the tree's frames (k in its joint order), as TreeRobot gets them
    kwargs.setdefault("collision", collision_spec(data, tree, frames, srdf=srdf, packages=packages, folder=folder))
    return from_parts(parts, tree.name, name, kwargs)


def from_urdf(cls: Any, path: str | Path, tip: Any, base: str | None, kwargs: dict[str, Any]) -> Any:
    """``Robot.from_urdf``: a ``.xacro`` path goes through :mod:`dlsik.model.xacro`."""
    if isinstance(path, (str, Path)) and str(path).endswith(".xacro"):
        from dlsik.model import xacro

        return xacro.from_xacro(cls, path, tip, base, kwargs.pop("mappings", None), kwargs)
    p = check_urdf_path(path)
    return from_data(cls, p, str(p), tip, base, str(path), kwargs)


def from_urdf_string(cls: Any, xml: str | bytes, tip: Any, base: str | None, kwargs: dict[str, Any]) -> Any:
    """``Robot.from_urdf_string``; ``source=`` names the text in messages (default ``<string>``)."""
    from dlsik.errors import UrdfError

    source = str(kwargs.get("source") or "<string>")
    if not isinstance(xml, (str, bytes, bytearray)):
        raise UrdfError(f"xml: expected URDF text (str or bytes), got {type(xml).__name__}")
    data = xml.encode() if isinstance(xml, str) else bytes(xml)
    return from_data(cls, data, source, tip, base, source, kwargs)
