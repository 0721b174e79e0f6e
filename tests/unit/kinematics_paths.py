"""Where the test URDFs live (example-robot-data, rtb-data) and a finite-difference Jacobian."""

from __future__ import annotations

import importlib.util
import site
import sysconfig
from pathlib import Path

import numpy as np

from dlsik.spatial import log_so3

__all__ = ["erd_robots", "rtb_irb140", "fd_jacobian"]


def _site_dirs() -> list[Path]:
    dirs = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    try:
        dirs += site.getsitepackages()
    except AttributeError:  # virtualenvs without getsitepackages
        pass
    return [Path(d) for d in dict.fromkeys(dirs)]


def erd_robots() -> Path | None:
    """``.../cmeel.prefix/share/example-robot-data/robots`` or None when not installed."""
    for d in _site_dirs():
        p = d / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if p.is_dir():
            return p
    return None


def rtb_irb140() -> Path | None:
    """rtb-data's IRB 140 URDF, located through the installed ``rtbdata`` package."""
    spec = importlib.util.find_spec("rtbdata")
    if spec is None or not spec.submodule_search_locations:
        return None
    p = Path(list(spec.submodule_search_locations)[0]) / "xacro" / "abb_irb140_description" / "urdf" / "irb140.urdf"
    return p if p.is_file() else None


def fd_jacobian(robot, q: np.ndarray, offset: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences: linear part from the point's position, angular part from
    log(R(q + h e_i) R(q - h e_i)^T) / (2 h), both in the base frame."""
    n = q.shape[0]
    J = np.empty((6, n))
    for i in range(n):
        dq = np.zeros(n)
        dq[i] = h
        Tp = robot.fk(q + dq)
        Tm = robot.fk(q - dq)
        pp = Tp[:3, 3] + Tp[:3, :3] @ offset
        pm = Tm[:3, 3] + Tm[:3, :3] @ offset
        J[:3, i] = (pp - pm) / (2 * h)
        J[3:, i] = log_so3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
    return J
