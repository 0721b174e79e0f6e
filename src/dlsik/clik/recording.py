"""The record of a tracking run: what :func:`dlsik.track` returns and plots and metrics read."""

from __future__ import annotations

import json
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._recording_check import LAYOUT, OPTIONAL, check_layout, check_scalars, check_values
from dlsik.clik._recording_file import FORMAT, MAX_RECORDING_BYTES, read_recording
from dlsik.errors import InputError
from dlsik.geometry.scene import Scene
from dlsik.geometry.shapes import shape_from_row
from dlsik.spatial import _nb_rotation_angle

__all__ = ["MAX_RECORDING_BYTES", "LimitReport", "Recording", "limit_report", "npz_path"]


@dataclass(frozen=True)
class LimitReport:
    """How often and how far a run exceeded a per-joint limit.

    Attributes:
        samples: number of samples (n,) in which each joint was beyond its limit.
        max_excess: the largest amount (n,) by which each joint passed its limit (0 if never)
            [rad or rad/s].
        total: number of samples in the run.
    """

    samples: IntArray
    max_excess: FloatArray
    total: int

    @property
    def exceeded(self) -> bool:
        """True when some joint passed its limit at some sample."""
        return bool(np.any(self.samples > 0))

    @property
    def fraction(self) -> FloatArray:
        """Share of the samples (n,) in which each joint was beyond its limit."""
        return self.samples / max(self.total, 1)


def limit_report(excess: FloatArray) -> LimitReport:
    """:class:`LimitReport` from the excess (N, n) over a limit (positive where exceeded)."""
    over = excess > 0.0
    return LimitReport(over.sum(axis=0).astype(np.int64), np.where(over, excess, 0.0).max(axis=0, initial=0.0),
                       int(excess.shape[0]))


@nb.njit(cache=True)
def _rotation_angles(T: FloatArray, T_des: FloatArray, out: FloatArray) -> None:
    for k in range(T.shape[0]):
        out[k] = _nb_rotation_angle(T[k, :3, :3], T_des[k, :3, :3])


def rotation_angles(T: FloatArray, T_des: FloatArray) -> FloatArray:
    """Angles (N,) [rad] of R_des R^T for poses T, T_des (N, 4, 4)."""
    out = np.empty(T.shape[0])
    _rotation_angles(np.ascontiguousarray(T), np.ascontiguousarray(T_des), out)
    return out


@dataclass(frozen=True)
class Recording:
    """Samples k = 0..N-1 of a tracking run, taken at t_k before the step q_k -> q_{k+1}.

    Attributes:
        t: times (N,) [s].
        q: joint positions (N, n); dq: the joint speeds applied (N, n) [rad/s].
        position_error_vector: e_p = p_d - p (N, 3) [m], a series of vectors (stored as
            ``position_error``, its first name, kept); ``position_error_norm``: |e_p| (N,) [m];
            orientation_error: e_o (N, 3) as fed back
            (quaternion: |e_o| = sin(theta/2)); rotation_error: the angle theta (N,) [rad] of
            R_d R^T.
        singular_values: exact singular values of J(q_k) (N, min(6, n)), largest first (for the
            record; the inverse never sees them); sigma_min: their last column (N,).
        sigma_min_est: the inverse's estimate (N,); sigma_est: its estimates of the smallest
            singular values (N, k), smallest first (k = 1 when it gives only one).
        lam2: damping factor lambda^2 (N,).
        speed_scale: factor (N,) applied to dq to respect the speed limits (1 when not enforced).
        position_limits, speed_limits: how often and how far q and dq passed the joint limits.
        dt: sample time [s]; gain: (k_p, k_o) [1/s]; velocity_limits: (n,) [rad/s].
        orientation_mode: the orientation error fed back (``"quaternion"`` or ``"angle-axis"``).
        robot_name, joint_names: the robot the run was made on (for a viewer or a reader to check).
        pose_des: the desired poses (N, 4, 4) of the tip at t_k, or None when not recorded.
        task_scale: the share (N,) of the main task met within the bounds (1.0: met; docs/servo.md).
        saturated: (N, n) bool, joints held at a speed bound by the servo step.
        lam2_levels: (N, L) damping lambda^2 of each priority level, main task first.
        level_scale: (N, L) the scale applied to each level (1.0: met in full).
        limit_conflict: (N, n) bool, joints whose bounds conflicted (start outside the limits,
            driven back at the speed limit; or a brake beyond the acceleration limit).
        min_distance: with collision avoidance, the smallest signed distance (N,) [m] of the
            checked pairs at q_k; None without.
        collision_pairs: the checked pairs' names (G,) ``(link, link)`` or ``(link, obstacle)``;
        collision_active: (N, G) bool, the pairs whose damper constraint was held at sample k.
        frames: a tree's run (or one with Frame tasks): the frame tasks' names (F,), the main
            task's tips first (docs/trees.md); () for a chain's one tip. ``position_error``,
            ``orientation_error``, ``rotation_error`` and ``pose_des`` are then the first's.
        frame_error: (N, F, 6) each frame task's error [e_p; e_o] as fed back; None without.
        frame_rotation_error: (N, F) each frame task's rotation angle [rad]; None without.
        obstacle_names: with collision avoidance on a scene, its obstacles' names (M,); ().
        obstacle_kinds, obstacle_rows: the scene as it was at each sample, (N, M) shape codes and
            (N, M, 16) placed shapes in the base frame (the kernels' layout; obstacles moved
            between samples move here); None without a scene. :meth:`scene_at` rebuilds one.

    ``save(path)`` writes every field to one ``.npz`` file; ``Recording.load(path)`` reads it back
    (both add ``.npz`` to a path without it). Both check the fields (shapes that agree, real
    numbers, a positive ``dt``, ...); a loaded file is checked before its arrays are read.
    """

    t: FloatArray
    q: FloatArray
    dq: FloatArray
    position_error: FloatArray
    orientation_error: FloatArray
    rotation_error: FloatArray
    singular_values: FloatArray
    sigma_min_est: FloatArray
    sigma_est: FloatArray
    lam2: FloatArray
    speed_scale: FloatArray
    position_limits: LimitReport
    speed_limits: LimitReport
    dt: float
    gain: tuple[float, float]
    velocity_limits: FloatArray
    orientation_mode: str = "quaternion"
    robot_name: str = ""
    joint_names: tuple[str, ...] = ()
    pose_des: FloatArray | None = None
    task_scale: FloatArray | None = None
    saturated: Any = None
    lam2_levels: FloatArray | None = None
    level_scale: FloatArray | None = None
    limit_conflict: Any = None
    min_distance: FloatArray | None = None
    collision_pairs: tuple[tuple[str, str], ...] = ()
    collision_active: Any = None
    frames: tuple[str, ...] = ()
    frame_error: FloatArray | None = None
    frame_rotation_error: FloatArray | None = None
    obstacle_names: tuple[str, ...] = ()
    obstacle_kinds: Any = None
    obstacle_rows: FloatArray | None = None

    @property
    def sigma_min(self) -> FloatArray:
        """The exact smallest singular value of J(q_k) (N,)."""
        return self.singular_values[:, -1]

    @property
    def position_error_vector(self) -> FloatArray:
        """e_p = p_d - p (N, 3) [m] at each sample: the same array as ``position_error``."""
        return self.position_error

    @property
    def position_error_norm(self) -> FloatArray:
        """|e_p| (N,) [m] at each sample (an :class:`~dlsik.IKResult`'s is one number)."""
        return np.linalg.norm(self.position_error, axis=1)

    @property
    def joint_speed_ratio(self) -> FloatArray:
        """|dq_i| / qd_max_i (N, n); above 1 where a speed limit is exceeded."""
        return np.abs(self.dq) / self.velocity_limits

    @property
    def lam(self) -> FloatArray:
        """Damping factor lambda (N,)."""
        return np.sqrt(np.maximum(self.lam2, 0.0))

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def scene_at(self, k: int) -> Scene | None:
        """The obstacles as they stood at sample ``k`` (a new :class:`dlsik.Scene`), or None for
        a run without a scene."""
        if self.obstacle_rows is None or self.obstacle_kinds is None:
            return None
        N = len(self)
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not -N <= int(k) < N:
            raise InputError(f"k: expected a sample index in 0..{N - 1} (or -{N}..-1), got {k!r}")
        kinds, rows = self.obstacle_kinds[int(k)], self.obstacle_rows[int(k)]
        return Scene({name: shape_from_row(int(kinds[i]), rows[i]) for i, name in enumerate(self.obstacle_names)})

    def scenes_change(self) -> bool:
        """Whether the obstacles moved or changed during the run (False without a scene)."""
        if self.obstacle_rows is None or self.obstacle_kinds is None or len(self) < 2:
            return False
        return bool(np.any(self.obstacle_rows != self.obstacle_rows[:1])
                    or np.any(self.obstacle_kinds != self.obstacle_kinds[:1]))

    def save(self, path: str | Path) -> Path:
        """Write the recording to ``path`` (``.npz``, compressed; the suffix is added if missing).

        Arrays are stored as they are; the scalars, names and gains go into a JSON header
        (``__meta__``) with the format version. The recording is checked first, as
        :meth:`load` checks it: every array a numpy array of real numbers (booleans for the
        masks) whose shapes agree (N samples, n joints), ``dt`` > 0 and finite, ``gain`` two
        finite numbers >= 0, finite times, n joint names or none. Returns the path written.

        Raises:
            InputError: a field that does not fit (its name in the message; ShapeError for shapes).
        """
        path = npz_path(path)
        arrays, meta = self._parts()
        sizes = check_layout({k: (a.shape, a.dtype) for k, a in arrays.items()}, "recording")
        check_scalars(meta, sizes, "recording")
        check_values(arrays, sizes, "recording")
        meta = {"format": FORMAT, **meta, "dt": float(meta["dt"]), "gain": [float(g) for g in meta["gain"]],
                **{r: {"total": int(meta[r]["total"])} for r in ("position_limits", "speed_limits")}}
        np.savez_compressed(path, __meta__=np.array(json.dumps(meta, allow_nan=False)), **arrays)
        return path

    def _parts(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """The arrays to store (limit reports split in two) and the JSON header's values."""
        arrays: dict[str, np.ndarray] = {}
        meta: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _LATER_FIELDS and (value is None or (isinstance(value, tuple) and not value)):
                continue  # a run without trees or obstacles is written as before they had fields
            if isinstance(value, LimitReport):
                arrays[f"{f.name}.samples"] = _as_array(value.samples, f"{f.name}.samples")
                arrays[f"{f.name}.max_excess"] = _as_array(value.max_excess, f"{f.name}.max_excess")
                meta[f.name] = {"total": value.total}
            elif f.name in LAYOUT:
                if value is None and f.name in OPTIONAL:
                    meta[f.name] = None
                else:
                    arrays[f.name] = _as_array(value, f.name)
            elif f.name in ("position_limits", "speed_limits"):
                raise InputError(f"recording: {f.name}: expected a LimitReport, got {type(value).__name__}")
            else:
                meta[f.name] = list(value) if isinstance(value, tuple) else value
        return arrays, meta

    @classmethod
    def load(cls, path: str | Path, *, max_bytes: int = MAX_RECORDING_BYTES) -> Recording:
        """Read a recording written by :meth:`save`; ``path`` as given to it (``x`` reads ``x.npz``).

        The file is untrusted: the archive's members, their ``.npy`` headers (read without the
        data, never unpickled), their names, dtypes and shapes and the JSON header are checked
        against each other and against the file's size before any array is read; the arrays
        are then read and checked as :meth:`save` checks them.

        Args:
            path: the file; when ``path`` does not end in ``.npz``, ``path.npz`` (what
                ``save(path)`` wrote) if it exists, else ``path`` itself.
            max_bytes: the largest recording read [bytes in memory, as float64]; 4 GiB by default.
        Raises:
            InputError: the file is missing or is not a recording (or one of an unknown format
                version), a field does not fit, or it is larger than ``max_bytes``.
        """
        given = Path(path)
        path = npz_path(given)
        if not path.is_file() and given.is_file():
            path = given
        if not path.is_file():
            tried = f"{str(given)!r}" + (f" or {str(path)!r}" if path != given else "")
            raise InputError(f"path: cannot read a recording from {tried}: no such file")
        arrays, meta = read_recording(path, max_bytes)
        values: dict[str, Any] = {}
        for f in fields(cls):
            if f.name in ("position_limits", "speed_limits"):
                values[f.name] = LimitReport(arrays[f"{f.name}.samples"], arrays[f"{f.name}.max_excess"],
                                             int(meta[f.name]["total"]))
            elif f.name in arrays:
                values[f.name] = arrays[f.name]
            elif f.name in meta:
                value = meta[f.name]
                if f.name == "collision_pairs" and isinstance(value, list):
                    value = [tuple(v) if isinstance(v, list) else v for v in value]
                values[f.name] = tuple(value) if isinstance(value, list) else value
        return cls(**values)


_LATER_FIELDS = ("frames", "frame_error", "frame_rotation_error", "obstacle_names", "obstacle_kinds", "obstacle_rows")


def npz_path(path: str | Path) -> Path:
    """``path`` with ``.npz`` added unless it ends in ``.npz``: where :meth:`Recording.save` writes."""
    path = Path(path)
    return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")


def _as_array(value: Any, name: str) -> np.ndarray:
    if not isinstance(value, np.ndarray):
        raise InputError(f"recording: {name}: expected a numpy array, got {type(value).__name__}")
    return value

