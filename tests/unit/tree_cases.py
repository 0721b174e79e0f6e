"""The test trees: the shipped dual-arm URDF and real trees of example-robot-data (Baxter, TALOS's
upper body, the Allegro hand), each with its base and tips."""

from __future__ import annotations

from pathlib import Path

import pytest

import dlsik
from kinematics_paths import erd_robots

__all__ = ["DUAL", "DUAL_TIPS", "ERD_TREES", "tree_path", "load_tree"]

DUAL = Path(__file__).resolve().parents[1] / "data" / "dual_panda.urdf"
DUAL_TIPS = ("left_panda_hand_tcp", "right_panda_hand_tcp")

# (id, file under example-robot-data/robots, base, tips)
ERD_TREES = [
    ("baxter", "baxter_description/urdf/baxter.urdf", None, ("left_gripper", "right_gripper")),
    ("talos-upper", "talos_data/robots/talos_reduced.urdf", "base_link",
     ("wrist_left_ft_tool_link", "wrist_right_ft_tool_link", "rgbd_link")),
    ("allegro", "allegro_hand_description/urdf/allegro_right_hand.urdf", None,
     ("link_3.0_tip", "link_7.0_tip", "link_11.0_tip", "link_15.0_tip")),
]


def tree_path(rel: str) -> Path:
    erd = erd_robots()
    if erd is None:
        pytest.skip("example-robot-data is not installed")
    p = erd / rel
    if not p.is_file():
        pytest.skip(f"{rel} is not in this example-robot-data")
    return p


def load_tree(case: str) -> tuple[Path, dlsik.Robot]:
    """(URDF path, tree robot) of a case id: ``"dual"`` or one of ERD_TREES."""
    if case == "dual":
        return DUAL, dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS)
    _, rel, base, tips = next(c for c in ERD_TREES if c[0] == case)
    path = tree_path(rel)
    return path, dlsik.Robot.from_urdf(path, tip=tips, base=base)
