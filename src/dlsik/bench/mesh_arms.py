"""Arms with collision meshes, and their mesh distances by coal through Pinocchio.

For the collision tests and ``benchmarks/distances.py``: the Panda and the UR5 of
example-robot-data and the iiwa14 of rtb-data (its meshes sit in ``kuka_lbr_iiwa/meshes``
while the URDF names the package ``kuka_lbr_iiwa_support``). :class:`MeshDistances` gives,
per dlsik pair (link, link) or (link, obstacle), the smallest distance coal finds between
the URDF's own collision meshes (BVH models: exact triangle distances, 0 when they cross).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from dlsik.bench.data import erd_robots, rtbdata_xacro

__all__ = ["ARMS", "mesh_arm", "MeshDistances"]

# name -> (URDF below its data folder, tip, SRDF or None, packages {name: folder below the data folder})
ARMS: dict[str, tuple[str, str, str | None, dict[str, str]]] = {
    "panda": ("panda_description/urdf/panda.urdf", "panda_link8", "panda_description/srdf/panda.srdf", {}),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0", "ur_description/srdf/ur5.srdf", {}),
    "iiwa14": ("kuka_description/kuka_lbr_iiwa/urdf/lbr_iiwa_14_r820.urdf", "tool0", None,
               {"kuka_lbr_iiwa_support": "kuka_description/kuka_lbr_iiwa"}),
}


def mesh_arm(name: str, *, srdf: Path | None = None) -> tuple[Any, Path, dict[str, str]] | None:
    """(dlsik robot, URDF path, packages) of an arm of :data:`ARMS`, or None when its data is
    missing; ``srdf``: an SRDF file to load it with instead of the one :data:`ARMS` names."""
    import dlsik

    rel, tip, own, packages = ARMS[name]
    root = rtbdata_xacro() if name == "iiwa14" else erd_robots()
    if root is None or not (root / rel).is_file():
        return None
    pk = {k: str(root / v) for k, v in packages.items()}
    if srdf is None and own is not None:
        srdf = root / own
    robot = dlsik.Robot.from_urdf(root / rel, tip=tip, srdf=srdf, packages=pk)
    return robot, root / rel, pk


class MeshDistances:
    """Mesh distances of a dlsik robot's pairs by coal (``pinocchio.buildGeomFromUrdf``)."""

    def __init__(self, robot: Any, urdf: Path, packages: dict[str, str]) -> None:
        import pinocchio as pin

        self.pin = pin
        dirs = [str(urdf.parent), *(str(Path(p).parent) for p in packages.values())]
        for folder in [urdf.parent, *urdf.parents]:
            dirs.append(str(folder))
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.geom = self._geometry(urdf, dirs, packages)
        self.data = self.model.createData()
        self.gdata = pin.GeometryData(self.geom)
        self.index = [self.model.joints[self.model.getJointId(j)].idx_q for j in robot.joint_names]
        self.by_link: dict[str, list[int]] = {}
        for i, obj in enumerate(self.geom.geometryObjects):
            self.by_link.setdefault(self.model.frames[obj.parentFrame].name, []).append(i)

    def _geometry(self, urdf: Path, dirs: list[str], packages: dict[str, str]) -> Any:
        pin = self.pin
        text = urdf.read_text()
        for name, folder in packages.items():  # coal resolves package:// through its folders only
            text = text.replace(f"package://{name}/", f"{folder}/")
        return pin.buildGeomFromUrdfString(self.model, text, pin.GeometryType.COLLISION, package_dirs=dirs)

    def place(self, q: np.ndarray) -> None:
        qp = self.pin.neutral(self.model)
        qp[self.index] = q
        self.pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, qp)

    def pair(self, a: str, b: Any) -> float:
        """Smallest coal distance between link a's meshes and link b's meshes, or an obstacle b
        given as (coal geometry, coal.Transform3s). inf when a link has no mesh in coal."""
        import coal

        best = np.inf
        others = self.by_link.get(b, []) if isinstance(b, str) else [None]
        for i in self.by_link.get(a, []):
            for j in others:
                req = coal.DistanceRequest()
                res = coal.DistanceResult()
                g1, t1 = self.geom.geometryObjects[i].geometry, self.gdata.oMg[i]
                if j is None:
                    g2, t2 = b
                else:
                    g2, t2 = self.geom.geometryObjects[j].geometry, self.gdata.oMg[j]
                d = coal.distance(g1, coal.Transform3s(t1.rotation, t1.translation), g2, t2, req, res)
                best = min(best, float(d))
        return best

    def pairs(self, q: np.ndarray, pairs: Sequence[tuple[str, str]], obstacles: dict[str, Any] | None = None) -> np.ndarray:
        """Mesh distance per pair at q; a pair's second name may be an obstacle of ``obstacles``."""
        self.place(q)
        obstacles = obstacles or {}
        return np.array([self.pair(a, obstacles.get(b, b)) for a, b in pairs])
