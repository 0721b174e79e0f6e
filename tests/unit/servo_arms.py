"""Arms and helpers shared by the servo tests: the iiwa14 of rtb-data and a far target."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

import dlsik

__all__ = ["iiwa14", "PANDA_Q0", "IIWA_Q0", "IIWA_LINE", "shifted"]

# a well-conditioned Panda configuration inside all limits (sigma_min about 0.16)
PANDA_Q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])


def iiwa14() -> dlsik.Robot | None:
    """The KUKA LBR iiwa 14 R820 of rtb-data (base_link -> tool0), or None when not installed."""
    spec = importlib.util.find_spec("rtbdata")
    if spec is None or not spec.submodule_search_locations:
        return None
    path = (Path(list(spec.submodule_search_locations)[0]) / "xacro" / "kuka_description" / "kuka_lbr_iiwa"
            / "urdf" / "lbr_iiwa_14_r820.urdf")
    return dlsik.Robot.from_urdf(path, tip="tool0", base="base_link") if path.is_file() else None


def shifted(T: np.ndarray, dp: np.ndarray) -> np.ndarray:
    """T with its position moved by dp (3,) [m]."""
    out = T.copy()
    out[:3, 3] += dp
    return out


# An iiwa14 start (sigma_min 0.128) and a 9 cm line direction on which the plain step drifts
# into a singularity (sigma_min 0.018, 2 mm error); found by a seeded random search over
# starts inside 80 % of the joint ranges (numpy default_rng(3), trial 175).
IIWA_Q0 = np.array([-0.29291392842893815, 1.4430305922005169, 2.157362312867671, -1.4738227662677013,
                    1.2718129865354193, 0.3997528262023433, 0.00619158451787261])
IIWA_LINE = np.array([-0.9645306457732514, 0.2439268083883948, 0.10089769825761992])
