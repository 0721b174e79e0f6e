"""The dual-Panda test tree (tests/data/dual_panda.urdf) with collision shapes added, for the
collision model's tree tests: a capsule per arm link (primitives: no mesh to read), or the
Panda's own collision meshes (``meshes``: the folder of example-robot-data's Panda meshes)."""

from __future__ import annotations

import re
from pathlib import Path

DUAL = Path(__file__).resolve().parents[1] / "data" / "dual_panda.urdf"
TIPS = ("left_panda_hand_tcp", "right_panda_hand_tcp")
# per Panda link: a capsule in the link frame (origin z offset, radius, length), roughly the arm
CAPSULES = {"link0": (0.06, 0.08, 0.12), "link1": (-0.1, 0.07, 0.2), "link2": (0.0, 0.07, 0.12),
            "link3": (-0.06, 0.06, 0.12), "link4": (0.0, 0.06, 0.1), "link5": (-0.12, 0.06, 0.2),
            "link6": (0.0, 0.05, 0.08), "link7": (0.03, 0.05, 0.06), "hand": (0.03, 0.04, 0.12)}
MESHES = {"link0": "link0.stl", "link1": "link1.stl", "link2": "link2.stl", "link3": "link3.stl",
          "link4": "link4.stl", "link5": "link5.stl", "link6": "link6.stl", "link7": "link7.stl",
          "hand": "hand.stl"}


def _insert(text: str, link: str, element: str) -> str:
    pattern = re.compile(rf'<link name="{link}"\s*/>')
    if pattern.search(text):
        return pattern.sub(f'<link name="{link}">{element}</link>', text, count=1)
    return re.sub(rf'(<link name="{link}">)', rf"\1{element}", text, count=1)


def dual_panda(meshes: Path | None = None) -> str:
    """The dual-Panda URDF text with a collision element on each arm link of both arms."""
    text = DUAL.read_text()
    for side in ("left", "right"):
        for part in CAPSULES:
            link = f"{side}_panda_{part}"
            if meshes is None:
                z, r, length = CAPSULES[part]
                element = (f'<collision><origin xyz="0 0 {z}"/><geometry><capsule radius="{r}" length="{length}"/>'
                           f"</geometry></collision>")
            else:
                element = f'<collision><geometry><mesh filename="{meshes / MESHES[part]}"/></geometry></collision>'
            text = _insert(text, link, element)
    return text
