"""``.xacro`` robot descriptions, expanded to URDF text by the ``xacro`` package.

``$(find pkg)`` names a ROS package's folder. It resolves, in order, through ``packages``
(a mapping given by the caller), the ROS 2 package index (``ament_index_python``) when it is
installed, and the folders above the xacro file, nearest first: one named ``pkg``, holding a
``package.xml`` whose ``<name>`` is ``pkg``, or holding a folder ``pkg`` (a workspace). A package that none of these finds is an
:class:`dlsik.UrdfError` that says how to pass it.
"""

from __future__ import annotations

import re
import threading
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from dlsik.errors import UrdfError
from dlsik.model.urdf import check_urdf_path

__all__ = ["expand_xacro", "from_xacro"]

_LOCK = threading.Lock()  # xacro keeps its state in module globals
_NAME = re.compile(rb"<name>\s*([^<\s]+)\s*</name>")


def _package_xml_name(folder: Path) -> str | None:
    try:
        match = _NAME.search((folder / "package.xml").read_bytes())
    except OSError:
        return None
    return match.group(1).decode() if match else None


def _finder(path: Path, packages: Mapping[str, str | Path]) -> Callable[[str], str]:
    def find(pkg: str) -> str:
        if pkg in packages:
            return str(Path(packages[pkg]).resolve())
        try:
            from ament_index_python.packages import get_package_share_directory

            return str(get_package_share_directory(pkg))
        except Exception:  # not installed, or not a package of the index
            pass
        for folder in path.resolve().parents:
            if folder.name == pkg or _package_xml_name(folder) == pkg:
                return str(folder)
            if (folder / pkg).is_dir():  # a sibling package of a workspace's src/
                return str(folder / pkg)
        raise UrdfError(f"xacro: cannot find ROS package {pkg!r} of $(find {pkg}) in {path}; "
                        f"pass packages={{{pkg!r}: '/path/to/{pkg}'}}")

    return find


@contextmanager
def _patched_find(find: Callable[[str], str]) -> Iterator[None]:
    import xacro.substitution_args as sa

    table = getattr(sa, "_eval_dict", {})  # $(eval find('pkg')) takes the same route
    with _LOCK:
        saved = sa._eval_find, table.get("find")
        sa._eval_find = find
        table["find"] = find
        try:
            yield
        finally:
            sa._eval_find = saved[0]
            table["find"] = saved[1]


def expand_xacro(path: str | Path, *, mappings: Mapping[str, str] | None = None,
                 packages: Mapping[str, str | Path] | None = None) -> str:
    """The URDF text of the xacro file ``path`` with arguments ``mappings`` (``name:=value``).

    Raises:
        UrdfError: the file is missing, ``xacro`` is not installed, a package cannot be found,
            or xacro reports an error (its message is kept).
    """
    p = check_urdf_path(path)
    try:
        import xacro
    except ImportError:
        raise UrdfError(f"xacro: {p} needs the 'xacro' package: pip install xacro") from None
    args = {str(k): str(v) for k, v in (mappings or {}).items()}
    try:
        with _patched_find(_finder(p, packages or {})):
            doc = xacro.process_file(str(p), mappings=args)
        return str(doc.toxml())
    except UrdfError:
        raise
    except Exception as exc:  # xacro raises XacroException, NameError, IOError, ...
        cause = exc.__cause__ or exc.__context__
        if isinstance(cause, UrdfError):
            raise cause from None
        raise UrdfError(f"xacro: cannot expand {p}: {type(exc).__name__}: {exc}") from exc


def from_xacro(cls: Any, path: str | Path, tip: Any, base: str | None, mappings: Mapping[str, str] | None,
               kwargs: dict[str, Any]) -> Any:
    """``Robot.from_xacro``: expand, then build as :meth:`dlsik.Robot.from_urdf_string`."""
    from dlsik.model._urdf_xml import read_tree
    from dlsik.model.loaders import from_urdf_tree

    packages = kwargs.pop("packages", None)
    text = expand_xacro(path, mappings=mappings, packages=packages)
    return from_urdf_tree(cls, lambda: read_tree(text.encode(), str(path)), tip, base, str(path), kwargs)
