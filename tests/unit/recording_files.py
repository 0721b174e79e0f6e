"""Recordings to save and files to load for the recording tests and the file fuzz: one good
recording built by hand (no tracking run, nothing compiled) and ways to take its file apart."""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from dlsik.clik.recording import LimitReport, Recording

N, n = 7, 3


def small_recording(samples: int = N, joints: int = n) -> Recording:
    """A consistent recording of ``samples`` samples of a ``joints``-joint arm, every field set."""
    rng = np.random.default_rng(5)
    report = LimitReport(np.zeros(joints, dtype=np.int64), np.zeros(joints), samples)
    return Recording(
        t=np.arange(samples) * 1e-3, q=rng.normal(size=(samples, joints)), dq=rng.normal(size=(samples, joints)),
        position_error=rng.normal(size=(samples, 3)), orientation_error=rng.normal(size=(samples, 3)),
        rotation_error=rng.random(samples), singular_values=rng.random((samples, min(6, joints))),
        sigma_min_est=rng.random(samples), sigma_est=rng.random((samples, 2)), lam2=rng.random(samples),
        speed_scale=np.ones(samples), position_limits=report, speed_limits=report, dt=1e-3, gain=(50.0, 20.0),
        velocity_limits=np.full(joints, 2.0), orientation_mode="quaternion", robot_name="arm",
        joint_names=tuple(f"j{i}" for i in range(joints)), pose_des=np.tile(np.eye(4), (samples, 1, 1)),
        task_scale=np.ones(samples), saturated=np.zeros((samples, joints), dtype=bool),
        lam2_levels=rng.random((samples, 2)), level_scale=np.ones((samples, 2)),
        limit_conflict=np.zeros((samples, joints), dtype=bool),
        obstacle_names=("ball", "table"), obstacle_kinds=np.tile([0, 3], (samples, 1)),
        obstacle_rows=_obstacle_rows(samples),
    )


def _obstacle_rows(samples: int) -> np.ndarray:
    """A ball moving along x and a table plane z >= 0, per sample, in the kernels' layout."""
    from dlsik.geometry import Plane, Sphere

    rows = np.zeros((samples, 2, 16))
    rows[:, 0] = Sphere([0.4, 0.0, 0.3], 0.05).encode()[1]
    rows[:, 0, [0, 3]] += 0.01 * np.arange(samples)[:, None]  # the centre is stored as both ends a and b
    rows[:, 1] = Plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]).encode()[1]
    return rows


def members(path: Path) -> dict[str, bytes]:
    """The raw members (``NAME.npy`` -> bytes) of an ``.npz`` file."""
    with zipfile.ZipFile(path) as z:
        return {info.filename: z.read(info) for info in z.infolist()}


def write_members(path: Path, parts: dict[str, bytes], compression: int = zipfile.ZIP_DEFLATED) -> Path:
    """An ``.npz`` file made of the raw ``parts`` as they are (headers not checked by anyone)."""
    with zipfile.ZipFile(path, "w", compression) as z:
        for name, data in parts.items():
            z.writestr(name, data)
    return path


def npy_bytes(array: np.ndarray) -> bytes:
    """``array`` as the bytes of a ``.npy`` file (object arrays pickled, as numpy.save does)."""
    buf = io.BytesIO()
    np.save(buf, array, allow_pickle=True)
    return buf.getvalue()


def edited(good: Path, out: Path, change: Callable[[dict[str, np.ndarray], dict], None]) -> Path:
    """A copy of the recording file ``good`` with ``change(arrays, meta)`` applied to its arrays and header."""
    with np.load(good) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays.pop("__meta__")))
    change(arrays, meta)
    parts = {f"{k}.npy": npy_bytes(v) for k, v in arrays.items()}
    parts["__meta__.npy"] = npy_bytes(np.array(json.dumps(meta)))
    return write_members(out, parts)
