"""Robot constructors from URDF files and text (the bodies of ``Robot.from_urdf*``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dlsik.model._collision_urdf import collision_spec
from dlsik.model._urdf_xml import read_tree
from dlsik.model.urdf import UrdfChain, chain_from_tree, check_urdf_path
from dlsik.errors import UrdfError
from dlsik.validation import check_pose

__all__ = ["from_chain", "from_urdf", "from_urdf_string"]


def from_chain(cls: Any, chain: UrdfChain, source: str, kwargs: dict[str, Any]) -> Any:
    """The robot of a URDF chain; keywords as :class:`dlsik.Robot` (a ``tool`` is appended)."""
    kwargs.setdefault("name", chain.name)
    kwargs.setdefault("source", source)
    kwargs.setdefault("frames", chain.frames)
    tool = chain.tool
    user_tool = kwargs.pop("tool", None)
    if user_tool is not None:
        tool = tool @ check_pose(user_tool, "tool")
    return cls(chain.joints, base=chain.base, tool=tool, **kwargs)


def from_urdf(cls: Any, path: str | Path, tip: str, base: str | None, kwargs: dict[str, Any]) -> Any:
    """``Robot.from_urdf``: a ``.xacro`` path goes through :mod:`dlsik.model.xacro`."""
    if isinstance(path, (str, Path)) and str(path).endswith(".xacro"):
        from dlsik.model import xacro

        return xacro.from_xacro(cls, path, tip, base, None, kwargs)
    p = check_urdf_path(path)
    return _from_data(cls, p, str(p), tip, base, str(path), kwargs)


def _from_data(cls: Any, data: bytes | Path, source: str, tip: str, base: str | None, name: str,
               kwargs: dict[str, Any]) -> Any:
    """The robot of a URDF file or text, with its collision description (``srdf=`` and
    ``packages=`` keywords: see :mod:`dlsik.model._collision_urdf`)."""
    srdf = kwargs.pop("srdf", None)
    packages = kwargs.pop("packages", None)
    tree = read_tree(data, source)
    chain = chain_from_tree(tree, tip, base)
    kwargs.setdefault("collision", collision_spec(data, tree, chain, srdf=srdf, packages=packages))
    return from_chain(cls, chain, name, kwargs)


def from_urdf_string(cls: Any, xml: str | bytes, tip: str, base: str | None, kwargs: dict[str, Any]) -> Any:
    """``Robot.from_urdf_string``; ``source=`` names the text in messages (default ``<string>``)."""
    source = str(kwargs.get("source") or "<string>")
    if not isinstance(xml, (str, bytes, bytearray)):
        raise UrdfError(f"xml: expected URDF text (str or bytes), got {type(xml).__name__}")
    data = xml.encode() if isinstance(xml, str) else bytes(xml)
    return _from_data(cls, data, source, tip, base, source, kwargs)
