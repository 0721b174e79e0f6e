"""The arms of the IK benchmark and the one URDF file every solver reads for each.

Panda and UR5 come from ``example-robot-data``, the IRB 140 from ``rtb-data`` (the URDF there
is about 4x the real arm's size), and the 5-joint SO-100 (``so_arm_description``) from
``example-robot-data`` stands for arms with fewer than 6 joints: its reachable poses form a
5-dimensional set, so it is run twice, with full-pose targets (FK of a configuration, hence
reachable) and with position-only goals (weights 1, 1, 1, 0, 0, 0).

Every solver gets the same cleaned copy of each URDF: ``<visual>``, ``<collision>``,
``<inertial>``, ``<transmission>``, ``<gazebo>`` (mesh paths that some parsers try to resolve)
and ``<safety_controller>`` (which pytracik misreads as joint limits) removed, and only the
links and joints of the base -> tip chain kept; the chain's kinematics are untouched.
"""

from __future__ import annotations

import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dlsik.bench.data import erd_robots, rtbdata_xacro

__all__ = ["Arm", "ARMS", "find_urdf", "clean_urdf", "user_arm", "urdf_root"]

_DROPPED = ("visual", "collision", "inertial", "transmission", "gazebo", "safety_controller")


_POSE_WEIGHTS = (1.0, 1.0, 1.0, 0.1, 0.1, 0.1)  # dlsik's default weights of a pose target


@dataclass(frozen=True)
class Arm:
    """One benchmark case: a chain ``base`` -> ``tip`` of a URDF and the goal's weights."""

    label: str
    package: str  # "example-robot-data", "rtb-data", or "file" (a URDF the user gives)
    relative: str  # path of the URDF inside the package's data (for "file": the path itself)
    base: str
    tip: str
    position_only: bool = False

    @property
    def weights(self) -> tuple[float, ...]:
        return (1.0, 1.0, 1.0, 0.0, 0.0, 0.0) if self.position_only else (1.0,) * 6

    def dlsik_weights(self, dof: int) -> np.ndarray | None:
        """The ``weights=`` dlsik solves this goal with: position-only ones, dlsik's pose
        weights given explicitly for an arm of fewer than 6 joints (whose default is the position
        alone), or None (the default, a pose)."""
        if self.position_only:
            return np.array(self.weights)
        return np.array(_POSE_WEIGHTS) if dof < 6 else None


ARMS: tuple[Arm, ...] = (
    Arm("panda", "example-robot-data", "panda_description/urdf/panda.urdf", "panda_link0", "panda_link8"),
    Arm("ur5", "example-robot-data", "ur_description/urdf/ur5_robot.urdf", "base_link", "tool0"),
    Arm("irb140", "rtb-data", "abb_irb140_description/urdf/irb140.urdf", "base_link", "tool0"),
    Arm("so100 pose", "example-robot-data", "so_arm_description/urdf/so100.urdf", "base", "gripper"),
    Arm("so100 position", "example-robot-data", "so_arm_description/urdf/so100.urdf", "base", "gripper",
        position_only=True),
)


def urdf_root(path: Path) -> str:
    """The root link of the URDF file ``path``: the one link that is no joint's child."""
    root = ET.parse(path).getroot()
    children = {c.get("link") for c in root.iter("child")}
    roots = [el.get("name") for el in root.findall("link") if el.get("name") not in children]
    if len(roots) != 1:
        raise ValueError(f"{path}: expected exactly one root link, got {roots}")
    return str(roots[0])


def user_arm(path: str | Path, tip: str, base: str | None = None, *, position_only: bool = False) -> Arm:
    """An :class:`Arm` for a URDF file the user gives (``dlsik bench --urdf``); ``base``
    defaults to the URDF's root link."""
    path = Path(path)
    return Arm(path.stem, "file", str(path), urdf_root(path) if base is None else base, tip, position_only)


def find_urdf(arm: Arm) -> Path | None:
    """The installed URDF of ``arm``, or None when its data package is not installed."""
    if arm.package == "file":
        return Path(arm.relative) if Path(arm.relative).is_file() else None
    root = erd_robots() if arm.package == "example-robot-data" else rtbdata_xacro()
    if root is None:
        return None
    path = root / arm.relative
    return path if path.is_file() else None


def clean_urdf(source: Path, folder: Path | None = None, *, base: str | None = None, tip: str | None = None) -> Path:
    """A kinematics-only copy of ``source``: the chain ``base`` -> ``tip`` and nothing else.

    Drops visual/collision/inertial/transmission/gazebo/safety_controller elements and, when
    ``base`` and ``tip`` are given, every link and joint off the chain between them (grippers,
    fingers): the same chain for every solver, without name clashes or extra joints.
    """
    tree = ET.parse(source)
    root = tree.getroot()
    for parent in root.iter():
        for child in list(parent):
            if child.tag in _DROPPED:
                parent.remove(child)
    if base is not None and tip is not None:
        _keep_chain(root, base, tip)
    folder = Path(tempfile.mkdtemp(prefix="dlsik-bench-")) if folder is None else folder
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / source.name
    tree.write(out, encoding="unicode")
    return out


def _keep_chain(root: ET.Element, base: str, tip: str) -> None:
    parent_joint = {}
    for j in root.findall("joint"):
        child = j.find("child")
        if child is not None:
            parent_joint[child.get("link")] = j
    links = [tip]
    joints = []
    while links[-1] != base:
        j = parent_joint.get(links[-1])
        if j is None:
            raise ValueError(f"{tip!r} is not below {base!r}")
        joints.append(j)
        links.append(j.find("parent").get("link"))  # type: ignore[union-attr]
    keep_links, keep_joints = set(links), {id(j) for j in joints}
    for el in list(root):
        off_link = el.tag == "link" and el.get("name") not in keep_links
        off_joint = el.tag == "joint" and id(el) not in keep_joints
        if off_link or off_joint:
            root.remove(el)
