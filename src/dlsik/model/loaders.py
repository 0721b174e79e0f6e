"""Robot constructors from URDF files and text (the bodies of ``Robot.from_urdf*``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dlsik.model.urdf import UrdfChain, chain_from_urdf, chain_from_urdf_string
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

        return xacro.from_xacro(cls, path, tip, base, kwargs.pop("mappings", None), kwargs)
    return from_chain(cls, chain_from_urdf(path, tip=tip, base=base), str(path), kwargs)


def from_urdf_string(cls: Any, xml: str | bytes, tip: str, base: str | None, kwargs: dict[str, Any]) -> Any:
    """``Robot.from_urdf_string``; ``source=`` names the text in messages (default ``<string>``)."""
    source = str(kwargs.get("source") or "<string>")
    return from_chain(cls, chain_from_urdf_string(xml, tip=tip, base=base, source=source), source, kwargs)
