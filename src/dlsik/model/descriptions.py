"""Robots of the ``robot_descriptions`` package, by module name (optional extra ``dlsik[descriptions]``).

``robot_descriptions`` clones each description's git repository into its cache
(``ROBOT_DESCRIPTIONS_CACHE``, default ``~/.cache/robot_descriptions``) the first time the
module is imported, so the first use needs the network. dlsik then loads the module's
``URDF_PATH``, else its ``XACRO_PATH`` with ``XACRO_ARGS`` (:mod:`dlsik.model.xacro`), else
its ``MJCF_PATH`` (:mod:`dlsik.model.mjcf`). A clone that fails (no network, a proxy, a
missing ``git``) is a :class:`dlsik.ModelError` that names the description and the repository.
"""

from __future__ import annotations

import difflib
import importlib
from typing import Any

from dlsik.errors import InputError, ModelError, UnknownNameError

__all__ = ["description_names", "from_description"]


def _package() -> Any:
    try:
        import robot_descriptions
    except ImportError:
        raise ModelError("descriptions: needs the 'robot_descriptions' package: "
                         "pip install 'dlsik[descriptions]'") from None
    return robot_descriptions


def description_names() -> list[str]:
    """Module names of the descriptions ``robot_descriptions`` knows (``"ur10e_description"``, ...)."""
    return sorted(_package().DESCRIPTIONS)


def _module(name: Any) -> Any:
    if not isinstance(name, str):
        raise InputError(f"name: expected a description module name (str), got {type(name).__name__} {name!r}")
    known = _package().DESCRIPTIONS
    if name not in known:
        close = difflib.get_close_matches(name, list(known), n=5, cutoff=0.5)
        hint = f"close: {', '.join(close)}" if close else "see robot_descriptions.DESCRIPTIONS"
        raise UnknownNameError(f"name: unknown robot description {name!r} ({len(known)} known; {hint})")
    try:
        return importlib.import_module(f"robot_descriptions.{name}")
    except Exception as exc:  # git's errors (GitCommandError), OSError, ...
        repo = getattr(known[name], "repository", "its repository")
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise ModelError(f"descriptions: cannot fetch {name!r}: robot_descriptions clones {repo} on first use "
                         f"and the clone failed (no network?): {type(exc).__name__}: {first}") from exc


def from_description(cls: Any, name: str, tip: Any, base: str | None, kwargs: dict[str, Any]) -> Any:
    """``Robot.from_description``: the description's URDF, xacro or MJCF, chain base to tip."""
    module = _module(name)
    kwargs.setdefault("name", name.removesuffix("_description"))
    if getattr(module, "URDF_PATH", None):
        return cls.from_urdf(module.URDF_PATH, tip=tip, base=base, **kwargs)
    if getattr(module, "XACRO_PATH", None):
        return cls.from_xacro(module.XACRO_PATH, tip=tip, base=base, mappings=getattr(module, "XACRO_ARGS", None), **kwargs)
    if getattr(module, "MJCF_PATH", None):
        return cls.from_mjcf(module.MJCF_PATH, tip=tip, base=base, **kwargs)
    raise ModelError(f"descriptions: {name!r} has no URDF, xacro or MJCF path")
