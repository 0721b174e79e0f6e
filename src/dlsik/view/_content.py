"""What one viewer shows: the robot (with its URDF meshes when it has them) and its runs."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.clik import Recording
from dlsik.errors import DlsikError, InputError, UnknownNameError
from dlsik.model import Robot
from dlsik.validation import check_array
from dlsik.view._check import check_eps_band, check_recording, load_recording
from dlsik.view._collision import obstacle_part, robot_shapes
from dlsik.view._meshes import tree_visuals, urdf_visuals
from dlsik.view._scene import DEFAULT_EPS_BAND, ik_scene, pose_scene, recording_scene, robot_scene

__all__ = ["default_pose", "default_robot", "folder_runs", "robot_part", "single_run", "tree_targets"]

CLEAR_OF_SINGULAR = 1e-3
"""A pose shown by default has sigma_min(J) >= this share of sigma_max(J) (clear of a singularity)."""

def robot_part(robot: Robot, urdf: str | Path | None, base: str | None, obstacles: Any = None) -> dict[str, Any]:
    """The robot's page data; meshes from ``urdf`` (default: ``robot.source`` when it is a URDF file);
    its collision shapes, and the obstacles of ``obstacles`` (a Scene), as placed now."""
    if not isinstance(robot, Robot):
        raise InputError(f"robot: expected a dlsik.Robot, got {type(robot).__name__}")
    if urdf is None and robot.source.lower().endswith(".urdf") and Path(robot.source).is_file():
        urdf = robot.source
    visuals: list[dict[str, Any]] = []
    missing: list[str] = []
    if urdf is not None:
        if not Path(urdf).is_file():
            raise InputError(f"urdf: URDF file not found: {str(urdf)!r}")
        visuals, missing = (urdf_visuals(urdf, robot.joint_names, base) if len(robot.tips) == 1 else
                            tree_visuals(urdf, robot.joint_names, robot.tips, base))
    part = robot_scene(robot, visuals)
    part["missing"] = missing
    try:
        part["collision"] = robot_shapes(robot)
    except DlsikError:  # no collision model (a robot built without one): nothing to draw
        part["collision"] = []
    part["obstacles"] = obstacle_part(obstacles)
    return part


def _clear(robot: Robot, q: FloatArray) -> bool:
    s = np.linalg.svd(robot.jacobian(np.asarray(q, dtype=np.float64)), compute_uv=False)
    return bool(s[-1] >= CLEAR_OF_SINGULAR * s[0] > 0.0)


def _nudged(robot: Robot, mid: FloatArray) -> list[FloatArray]:
    """The middle of the ranges turned by t * (+w, -w, +w, ...), w_i = min(range_i / 4, 0.5 rad), t = 1/2, 1."""
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    w = np.minimum(0.25 * (hi - lo), 0.5) * np.where(np.arange(robot.dof) % 2 == 0, 1.0, -1.0)
    return [np.clip(mid + t * w, lo, hi) for t in (0.5, 1.0)]


def default_pose(robot: Robot, tries: int = 64) -> FloatArray:
    """The configuration shown when none is given: the first named configuration that is clear
    of a singularity (sigma_min >= ``CLEAR_OF_SINGULAR`` sigma_max), else the middle of the
    joint ranges if it is, else that middle turned a little joint by joint, else the first
    such of ``tries`` seeded random configurations within the limits (the middle when none is)."""
    mid = robot.mid_configuration()
    for q in [*robot.configurations.values(), mid, *_nudged(robot, mid),
              *robot.random_configurations(tries, seed=0)]:
        if _clear(robot, q):
            return np.asarray(q, dtype=np.float64)
    return mid


def band(eps_band: float | None, rec: Recording | None = None) -> float:
    """The band eps to show: the one given, else the recording's own (if it has one), else the default."""
    if eps_band is not None:
        return eps_band
    own = check_eps_band(getattr(rec, "eps_band", None))
    return DEFAULT_EPS_BAND if own is None else own


def single_run(robot: Robot, *, recording: Recording | str | Path | None, ik: Any, targets: Any, q: Any,
               eps_band: float | None, obstacles: Any = None) -> list[dict[str, Any]]:
    """The one run shown: a recording, an IK result (with its targets), or configurations q."""
    given = [name for name, value in (("recording", recording), ("ik", ik)) if value is not None]
    if len(given) > 1:
        raise InputError(f"give one of recording or ik, got both ({', '.join(given)})")
    if targets is not None:
        targets = (tree_targets(robot, ik, targets) if len(robot.tips) > 1 else
                   check_array(targets, "targets", [(4, 4), (None, 4, 4)]).reshape(-1, 4, 4))
    if recording is not None:
        rec = load_recording(recording)
        check_recording(robot, rec)
        label = str(recording) if not isinstance(recording, Recording) else (rec.robot_name or "recording")
        return [{"name": Path(label).stem, "scene": recording_scene(robot, rec, name=label,
                                                                     eps_band=band(eps_band, rec),
                                                                     obstacles=obstacles)}]
    if ik is not None:
        if not hasattr(ik, "q") or not hasattr(ik, "success"):
            raise InputError(f"ik: expected a dlsik.IKResult or BatchIKResult, got {type(ik).__name__}")
        count = np.atleast_2d(ik.q).shape[0]
        if targets is not None and targets.shape[0] != count:
            raise InputError(f"targets: expected {count} poses (one per IK answer), got {targets.shape[0]}")
        return [{"name": "ik", "scene": ik_scene(robot, ik, targets, name="ik", eps_band=band(eps_band),
                                                 obstacles=obstacles)}]
    if q is None:
        q = default_pose(robot)
    qa = check_array(q, "q", [(robot.dof,), (None, robot.dof)]).reshape(-1, robot.dof)
    return [{"name": "pose", "scene": pose_scene(robot, qa, name="pose", eps_band=band(eps_band), targets=targets,
                                                 obstacles=obstacles)}]


def tree_targets(robot: Robot, ik: Any, targets: Any) -> np.ndarray:
    """A tree's IK targets as (B, k', 4, 4), in the order of the targeted tips ``ik.tips``
    (all of ``robot.tips`` without ``ik``): from a dict tip -> (4, 4) or (B, 4, 4), or an array
    (k', 4, 4) or (B, k', 4, 4) already in that order."""
    tips = tuple(getattr(ik, "tips", None) or robot.tips)
    if isinstance(targets, Mapping):
        unknown = [t for t in targets if t not in tips]
        missing = [t for t in tips if t not in targets]
        if unknown or missing:
            bad = unknown[0] if unknown else missing[0]
            raise UnknownNameError(f"targets: expected one entry per targeted tip ({', '.join(tips)}), "
                                   f"{'got' if unknown else 'missing'} {bad!r}; tips of {robot.name}: "
                                   f"{', '.join(robot.tips)}")
        poses = [check_array(targets[t], f"targets[{t!r}]", [(4, 4), (None, 4, 4)]).reshape(-1, 4, 4)
                 for t in tips]
        if len({p.shape[0] for p in poses}) != 1:
            raise InputError(f"targets: expected the same number of poses for every tip, got "
                             f"{ {t: p.shape[0] for t, p in zip(tips, poses)} }")
        return np.stack(poses, axis=1)
    k = len(tips)
    return check_array(targets, "targets", [(k, 4, 4), (None, k, 4, 4)]).reshape(-1, k, 4, 4)


def folder_runs(robot: Robot, folder: str | Path, *, eps_band: float | None,
                inline: bool, obstacles: Any = None) -> tuple[list[dict[str, Any]], Callable[[int], dict[str, Any]]]:
    """The runs of a folder of recordings (``*.npz``, sorted by name), each checked against ``robot``.

    With ``inline`` every scene is in the page (for an export); otherwise the page fetches
    ``/run/<i>.json`` and ``run(i)`` computes it then.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"folder: expected a folder of recordings (*.npz), got {str(folder)!r}")
    paths = sorted(folder.glob("*.npz"))
    if not paths:
        raise InputError(f"folder: no recordings (*.npz) in {str(folder)!r}")
    recordings: list[Recording] = []
    for path in paths:
        rec = Recording.load(path)
        check_recording(robot, rec, name=f"recording {path.name}")
        recordings.append(rec)

    def run(index: int) -> dict[str, Any]:
        if not 0 <= index < len(paths):
            raise IndexError(index)
        rec = recordings[index]
        return recording_scene(robot, rec, name=paths[index].stem, eps_band=band(eps_band, rec), obstacles=obstacles)

    runs = [{"name": p.stem, **({"scene": run(i)} if inline else {"url": f"run/{i}.json"})}
            for i, p in enumerate(paths)]
    return runs, run


def default_robot(folder: str | Path, names: Sequence[str]) -> str | None:
    """The robot name the first recording of ``folder`` was made on, when it is a built-in one."""
    paths = sorted(Path(folder).glob("*.npz"))
    if not paths:
        return None
    name = Recording.load(paths[0]).robot_name
    return name if name in names else None
