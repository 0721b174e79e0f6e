"""Named frames of a chain (links of a URDF, joints of a DH table) in the kernels' form.

A frame is ``(k, T)``: it moves with the first k actuated joints and sits at the fixed
transform T (4, 4) from joint k-1's child frame (from the base link for k = 0). Its pose and
Jacobian come from the same kernels as the tip's, on the truncated chain
``F' = (F[0], ..., F[k-1], fix[k-1] @ T)`` (``fix`` turns the normalised frame back into
the child frame, see :mod:`dlsik.model._chain`), with the Jacobian's columns k..n-1 zero
(joints after the frame do not move it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.errors import InputError, UnknownNameError
from dlsik.validation import check_pose

__all__ = ["default_frames", "check_frames", "frame_fk_jacobian", "sub_chain", "unknown_frame"]

Frame = tuple[int, FloatArray]


def default_frames(joint_names: Sequence[str]) -> dict[str, Frame]:
    """``"base"`` and each joint's child frame, named after the joint."""
    frames: dict[str, Frame] = {"base": (0, np.eye(4))}
    for i, name in enumerate(joint_names):
        frames[name] = (i + 1, np.eye(4))
    return frames


def check_frames(frames: Mapping[str, Any], dof: int) -> dict[str, Frame]:
    """Validated frames: names are str, ``0 <= k <= dof``, T a (4, 4) rigid transform."""
    if not isinstance(frames, Mapping):
        raise InputError(f"frames: expected a mapping name -> (k, T), got {type(frames).__name__}")
    out: dict[str, Frame] = {}
    for name, value in frames.items():
        if not isinstance(name, str):
            raise InputError(f"frames: expected str names, got {type(name).__name__} {name!r}")
        try:
            k, T = value
        except (TypeError, ValueError):
            raise InputError(f"frames[{name!r}]: expected a pair (k, T), got {value!r}") from None
        if not isinstance(k, (int, np.integer)) or not 0 <= int(k) <= dof:
            raise InputError(f"frames[{name!r}]: expected k an integer in [0, {dof}], got {k!r}")
        pose = np.array(check_pose(T, f"frames[{name!r}]"))
        pose.setflags(write=False)
        out[name] = (int(k), pose)
    return out


def sub_chain(F: FloatArray, jtype: IntArray, fix: FloatArray, base: FloatArray, frame: Frame) -> tuple[FloatArray, IntArray, int]:
    """Kernel arrays ``(F' (k+1, 4, 4), jtype' (k,), k)`` of the chain that ends at ``frame``."""
    k, T = frame
    Fs = np.empty((k + 1, 4, 4))
    Fs[:k] = F[:k]
    Fs[k] = (fix[k - 1] if k > 0 else base) @ T
    js = np.ascontiguousarray(jtype[:k])
    Fs.setflags(write=False)
    js.setflags(write=False)
    return Fs, js, k


def unknown_frame(name: Any, robot_name: str, names: Sequence[str]) -> InputError:
    """The error for a frame that is not one of ``names``."""
    if not isinstance(name, str):
        return InputError(f"frame: expected a frame name (str), got {type(name).__name__} {name!r}")
    return UnknownNameError(f"frame: unknown frame {name!r} of {robot_name}; frames: tip, {', '.join(names)}")


def frame_fk_jacobian(F: FloatArray, jtype: IntArray, k: int, qa: FloatArray, offset: FloatArray, T: FloatArray,
                      J: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Pose and Jacobian (columns k.. zero) of the chain truncated at a frame, q finite (n,) or (B, n)."""
    from dlsik.model import _kernels as K

    J[..., k:] = 0.0
    if qa.ndim == 1:
        Jk = np.empty((6, k))
        K.fk_jac(F, jtype, np.ascontiguousarray(qa[:k]), offset, T, Jk)
    else:
        Jk = np.empty((qa.shape[0], 6, k))
        K.fk_jac_batch(F, jtype, np.ascontiguousarray(qa[:, :k]), offset, T, Jk)
    J[..., :k] = Jk
    return T, J
