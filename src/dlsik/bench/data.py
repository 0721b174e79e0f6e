"""Where the URDF data packages that tests and benchmarks read are installed.

``example-robot-data`` ships URDFs only (no Python module) under
``site-packages/cmeel.prefix/share/example-robot-data/robots/``; ``rtb-data`` ships a Python
package ``rtbdata`` with URDFs under ``rtbdata/xacro/``. Both are looked up in the interpreter's
site directories; nothing is downloaded.
"""

from __future__ import annotations

import importlib.util
import site
import sysconfig
from pathlib import Path

__all__ = ["site_dirs", "erd_robots", "rtbdata_xacro", "rtb_irb140"]


def site_dirs() -> list[Path]:
    """The interpreter's site-packages folders (purelib, platlib, then site's own), without repeats."""
    dirs = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    try:
        dirs += site.getsitepackages()
    except AttributeError:  # virtualenvs without getsitepackages
        pass
    return [Path(d) for d in dict.fromkeys(dirs)]


def erd_robots() -> Path | None:
    """``.../cmeel.prefix/share/example-robot-data/robots``, or None when not installed."""
    for d in site_dirs():
        p = d / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if p.is_dir():
            return p
    return None


def rtbdata_xacro() -> Path | None:
    """``rtbdata/xacro`` of the installed ``rtb-data`` package, or None when not installed."""
    spec = importlib.util.find_spec("rtbdata")
    if spec is None or not spec.submodule_search_locations:
        return None
    p = Path(list(spec.submodule_search_locations)[0]) / "xacro"
    return p if p.is_dir() else None


def rtb_irb140() -> Path | None:
    """rtb-data's ABB IRB 140 URDF, or None when rtb-data is not installed."""
    root = rtbdata_xacro()
    if root is None:
        return None
    p = root / "abb_irb140_description" / "urdf" / "irb140.urdf"
    return p if p.is_file() else None
